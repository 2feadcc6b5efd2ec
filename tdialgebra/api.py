"""The public Python API of the toolkit: one namespace for what every ``tqtdi`` command does.

``import tdialgebra as td`` (or ``from tdialgebra import api``) gives these names; each is imported on first
use (PEP 562, :mod:`orbits.base.lazy`), so importing the package costs nothing. The orbit names of :mod:`orbits`
(integrate, presets, Chebyshev orbit, light times, metrics, campaigns) are here too.

This module is a layer of its own, above :mod:`tdialgebra.io` and below :mod:`tdialgebra.cli`
(ARCHITECTURE.md): the table names modules of every library layer and none of the application. The
imports under ``TYPE_CHECKING`` below are the same table written as imports, so import-linter, the layer
test and type checkers see every edge, while nothing is imported at run time until a name is used
(``tests/test_api.py`` checks that both agree).

A Delta t series, in a few lines (synthetic TianQin-like flexing arms; an orbit file works the same):

>>> import tdialgebra as td
>>> arms = td.SinusoidalArms.tianqin_like()
>>> series = td.delta_t_series("X16-1", arms, cadence=600.0, years=2 / 365.25)
>>> series.t.size, f"{series.statistics()['max_abs']:.1e}"
(288, '9.1e-13')
>>> td.closure_report("->213 <-2'1'3'")["highest"]
'L3'

Stable names: a name leaves this table only after a release in which it warned (``DeprecationWarning``, the
``DEPRECATED`` table).
"""

from typing import TYPE_CHECKING

import orbits
from orbits.base.lazy import attach

#: The tdialgebra names: ``{name: "module"}`` or ``"module:attribute"``.
TDIALGEBRA_EXPORTS = {
    # loops and combinations: the algebra (paper Secs. III-IV)
    "Loop": "tdialgebra.algebra.loops",
    "Combination": "tdialgebra.algebra.operators",
    "LEVELS": "tdialgebra.algebra.closure",
    "closure_levels": "tdialgebra.algebra.closure",
    "closure_levels_symbolic": "tdialgebra.algebra.closure",
    "highest_level": "tdialgebra.algebra.closure",
    "leading_residual": "tdialgebra.algebra.closure",
    "closure_report": "tdialgebra.algebra.report",
    "is_trivial": "tdialgebra.algebra.report",
    "count_loops": "tdialgebra.algebra.enumerate",
    # a lost link or arm (issue 26): the links left
    "available_links": "tdialgebra.algebra.available",
    "symmetric_case": "tdialgebra.algebra.available",
    "surviving_first_generation": "tdialgebra.algebra.first_generation",
    # second-generation A, E, T (PyTDI's ortho) and linear combinations on orbits and data
    "ORTHOGONAL2": "tdialgebra.algebra.orthogonal",
    "effective_delta_t": "tdialgebra.algebra.orthogonal",
    "linear_delta_t_series": "tdialgebra.workflows.linear",
    "tdi_job": "tdialgebra.workflows.timedomain",
    "refuse_lost": "tdialgebra.workflows.linear",
    "best_surviving": "tdialgebra.workflows.catalogs",
    "enumerate_loops": "tdialgebra.algebra.enumerate",
    "list_loops": "tdialgebra.algebra.enumerate",
    "second_generation_named": "tdialgebra.algebra.splice",
    "splice_all": "tdialgebra.algebra.splice",
    "splice_family": "tdialgebra.algebra.splice",
    "paper_loops": "tdialgebra.algebra.paper",
    # the catalog and its PyTDI form
    "build_catalogs": "tdialgebra.io.catalog",
    "catalog_entries": "tdialgebra.io.catalog",
    "find_entry": "tdialgebra.io.catalog",
    "load_catalog": "tdialgebra.io.catalog",
    "resolve_entry": "tdialgebra.io.catalog",
    "entry_to_pytdi": "tdialgebra.io.pytdi",
    "export_pytdi": "tdialgebra.io.pytdi:export_catalog",
    "identify_loop": "tdialgebra.io.pytdi:identify",
    "pytdi_string": "tdialgebra.io.pytdi:loop_to_string",
    "parse_pytdi_string": "tdialgebra.io.pytdi:parse_string",
    "pytdi_combination": "tdialgebra.io.pytdi",
    # Delta t on an orbit (paper Eq. 14) and light-time providers
    "CompiledLoop": "tdialgebra.evaluation.compile",
    "LinearArms": "tdialgebra.evaluation.compile",
    "PolynomialArms": "tdialgebra.evaluation.compile",
    "ResampledArms": "tdialgebra.evaluation.compile",
    "SinusoidalArms": "tdialgebra.evaluation.compile",
    "compile_loop": "tdialgebra.evaluation.compile",
    "delta_t": "tdialgebra.evaluation.compile",
    "sample_times": "tdialgebra.evaluation.compile",
    "statistics": "tdialgebra.evaluation.compile",
    "LightTimeProvider": "tdialgebra.evaluation.provider",
    "load_provider": "tdialgebra.io.orbitfile",
    "provider_from_orbit": "tdialgebra.io.orbitfile",
    "DeltaTSeries": "tdialgebra.workflows.deltat",
    "as_provider": "tdialgebra.workflows.deltat",
    "check_pytdi": "tdialgebra.workflows.deltat",
    "combination_entry": "tdialgebra.workflows.deltat",
    "delta_t_series": "tdialgebra.workflows.deltat",
    "delta_t_table": "tdialgebra.workflows.deltat",
    "load_orbit_geometry": "tdialgebra.workflows.sensitivity",
    "noise_table": "tdialgebra.workflows.deltat",
    "open_measurements": "tdialgebra.workflows.timedomain",
    "orbit_geometry": "tdialgebra.workflows.sensitivity",
    # noise (paper Sec. III, Eqs. 27-28) and sensitivity
    "PAPER_MODEL": "tdialgebra.evaluation.noise",
    "NoiseModel": "tdialgebra.evaluation.noise",
    "effective_bands": "tdialgebra.evaluation.noise",
    "ineffective_bands": "tdialgebra.evaluation.noise",
    "required_dt": "tdialgebra.evaluation.noise",
    "required_dt_minimum": "tdialgebra.evaluation.noise",
    "residual_laser_psd": "tdialgebra.evaluation.noise",
    "secondary_psd": "tdialgebra.evaluation.noise",
    "Geometry": "tdialgebra.evaluation.sensitivity",
    "frequency_grid": "tdialgebra.evaluation.sensitivity",
    "huang2020_sensitivity": "tdialgebra.evaluation.sensitivity",
    "link_response": "tdialgebra.evaluation.sensitivity",
    "noise_matrix": "tdialgebra.evaluation.sensitivity",
    "response_matrix": "tdialgebra.evaluation.sensitivity",
    "sensitivity_of": "tdialgebra.evaluation.sensitivity",
    "sky_directions": "tdialgebra.evaluation.sensitivity",
    "direction_amplitudes": "tdialgebra.evaluation.sensitivity",
    "direction_response": "tdialgebra.evaluation.sensitivity",
    "noise_psd": "tdialgebra.evaluation.sensitivity",
    "source_frame": "tdialgebra.evaluation.sensitivity",
    "nominal_geometry": "tdialgebra.workflows.sensitivity",
    "sensitivity_entries": "tdialgebra.workflows.sensitivity",
    "sensitivity_entry": "tdialgebra.workflows.sensitivity",
    "paper_second_generation": "tdialgebra.workflows.sensitivity",
    "sensitivity_table": "tdialgebra.workflows.sensitivity",
    "sensitivity_rows": "tdialgebra.workflows.sensitivity",
    "sensitivity_ranking": "tdialgebra.workflows.sensitivity",
    "sky_sensitivity": "tdialgebra.workflows.sensitivity",
    "paper_ranking": "tdialgebra.workflows.sensitivity",
    # the time domain: simulate, apply a combination, files
    "SimulationConfig": "tdialgebra.evaluation.timedomain.simulate",
    "light_time_grid": "tdialgebra.evaluation.timedomain.simulate",
    "simulate": "tdialgebra.evaluation.timedomain.simulate",
    "Processor": "tdialgebra.evaluation.timedomain.process",
    "apply_combination": "tdialgebra.evaluation.timedomain.process",
    "timeshift": "tdialgebra.evaluation.timedomain.lagrange",
    "asd": "tdialgebra.evaluation.timedomain.spectra",
    "MeasurementFile": "tdialgebra.io.hdf5",
    "read_tdi": "tdialgebra.io.hdf5",
    "ScheduleMask": "tdialgebra.io.hdf5",
    "write_measurements": "tdialgebra.io.hdf5",
    "write_tdi": "tdialgebra.io.hdf5",
    "write_table": "tdialgebra.io.tables",
    "simulation_config": "tdialgebra.workflows.timedomain",
    "simulate_to_file": "tdialgebra.workflows.timedomain",
    # the full instrument simulation (six lasers, clocks, sidebands, ranging; LISA Instrument 2.3's layout)
    "instrument_config": "tdialgebra.workflows.instrument",
    "simulate_instrument": "tdialgebra.workflows.instrument",
    "estimate_instrument": "tdialgebra.workflows.instrument",
    "TdiJob": "tdialgebra.workflows.timedomain",
    "apply_to_file": "tdialgebra.workflows.timedomain",
    "select_entries": "tdialgebra.workflows.catalogs",
    "catalog_max_dt": "tdialgebra.workflows.catalogs",
    "rank_catalog": "tdialgebra.workflows.catalogs",
    "read_dt_table": "tdialgebra.io.tables",
    # the LISA formats: lisaorbits, LISA Instrument; SPK
    "load_lisaorbits": "tdialgebra.io.lisaorbits",
    "write_lisaorbits": "tdialgebra.io.lisaorbits",
    "process_instrument": "tdialgebra.io.lisainstrument:process",
    "read_instrument": "tdialgebra.io.lisainstrument:read_measurements",
    "write_spk": "tdialgebra.io.spk",
    # gravitational-wave signals: sources, the six link responses on the flexing orbit, LISA GW Response files
    "GalacticBinary": "tdialgebra.evaluation.gw.sources",
    "StrainTable": "tdialgebra.evaluation.gw.sources",
    "lisagwresponse_parameters": "tdialgebra.evaluation.gw.sources",
    "sky_basis": "tdialgebra.evaluation.gw.sources",
    "LinkSignal": "tdialgebra.evaluation.gw.response",
    "link_responses": "tdialgebra.evaluation.gw.response",
    "load_sources": "tdialgebra.io.gwsources",
    "verification_binaries": "tdialgebra.io.gwsources",
    "verification_binary": "tdialgebra.io.gwsources",
    "OrbitPositions": "tdialgebra.io.positions",
    "load_positions": "tdialgebra.io.positions",
    "read_gw_file": "tdialgebra.io.gwfile",
    "write_gw_file": "tdialgebra.io.gwfile",
    "gw_response_to_file": "tdialgebra.workflows.gw",
    # the SNR of quasi-monochromatic sources along the orbit, per combination and for A, E, T together
    "Track": "tdialgebra.evaluation.snr",
    "accumulate_snr": "tdialgebra.evaluation.snr:accumulate",
    "observing_windows": "tdialgebra.evaluation.schedule",
    "observed_samples": "tdialgebra.evaluation.schedule",
    "schedule_weights": "tdialgebra.evaluation.schedule",
    "snr_time_domain": "tdialgebra.evaluation.snr",
    "snr_track": "tdialgebra.evaluation.snr",
    "snr_entries": "tdialgebra.workflows.gw",
    "load_track": "tdialgebra.workflows.gw",
    "snr_table": "tdialgebra.workflows.gw",
    "data_snr": "tdialgebra.workflows.gw",
    "snr_of_samples": "tdialgebra.evaluation.snr",
    "snr_rows": "tdialgebra.workflows.gw",
}

#: The package version (pyproject.toml's; ``tqtdi --version`` and ``tdialgebra.__version__`` read it here).
__version__ = "0.1.0"

#: Every public name: the orbit names of :data:`orbits.EXPORTS` and :data:`TDIALGEBRA_EXPORTS`.
EXPORTS = {**orbits.EXPORTS, **TDIALGEBRA_EXPORTS}

#: Old names that still work, with a DeprecationWarning: ``{old: (new, version)}``.
DEPRECATED = {}

__getattr__, __dir__, __all__ = attach(globals(), EXPORTS, DEPRECATED)

if TYPE_CHECKING:  # the table as imports, for import-linter, the layer test and type checkers (not run)
    from tdialgebra.algebra.available import available_links, symmetric_case
    from tdialgebra.algebra.closure import (
        LEVELS,
        closure_levels,
        closure_levels_symbolic,
        highest_level,
        leading_residual,
    )
    from tdialgebra.algebra.enumerate import count_loops, enumerate_loops, list_loops
    from tdialgebra.algebra.first_generation import surviving_first_generation
    from tdialgebra.algebra.loops import Loop
    from tdialgebra.algebra.operators import Combination
    from tdialgebra.algebra.orthogonal import ORTHOGONAL2, effective_delta_t
    from tdialgebra.algebra.paper import paper_loops
    from tdialgebra.algebra.report import closure_report, is_trivial
    from tdialgebra.algebra.splice import second_generation_named, splice_all, splice_family
    from tdialgebra.evaluation.compile import (
        CompiledLoop,
        LinearArms,
        PolynomialArms,
        ResampledArms,
        SinusoidalArms,
        compile_loop,
        delta_t,
        sample_times,
        statistics,
    )
    from tdialgebra.evaluation.gw.response import LinkSignal, link_responses
    from tdialgebra.evaluation.gw.sources import GalacticBinary, StrainTable, lisagwresponse_parameters, sky_basis
    from tdialgebra.evaluation.noise import (
        PAPER_MODEL,
        NoiseModel,
        effective_bands,
        ineffective_bands,
        required_dt,
        required_dt_minimum,
        residual_laser_psd,
        secondary_psd,
    )
    from tdialgebra.evaluation.provider import LightTimeProvider
    from tdialgebra.evaluation.schedule import observed_samples, observing_windows, schedule_weights
    from tdialgebra.evaluation.sensitivity import (
        Geometry,
        direction_amplitudes,
        direction_response,
        frequency_grid,
        huang2020_sensitivity,
        link_response,
        noise_matrix,
        noise_psd,
        response_matrix,
        sensitivity_of,
        sky_directions,
        source_frame,
    )
    from tdialgebra.evaluation.snr import Track, snr_of_samples, snr_time_domain, snr_track
    from tdialgebra.evaluation.snr import accumulate as accumulate_snr
    from tdialgebra.evaluation.timedomain.lagrange import timeshift
    from tdialgebra.evaluation.timedomain.process import Processor, apply_combination
    from tdialgebra.evaluation.timedomain.simulate import SimulationConfig, light_time_grid, simulate
    from tdialgebra.evaluation.timedomain.spectra import asd
    from tdialgebra.io.catalog import build_catalogs, catalog_entries, find_entry, load_catalog, resolve_entry
    from tdialgebra.io.gwfile import read_gw_file, write_gw_file
    from tdialgebra.io.gwsources import load_sources, verification_binaries, verification_binary
    from tdialgebra.io.hdf5 import MeasurementFile, ScheduleMask, read_tdi, write_measurements, write_tdi
    from tdialgebra.io.lisainstrument import process as process_instrument
    from tdialgebra.io.lisainstrument import read_measurements as read_instrument
    from tdialgebra.io.lisaorbits import load_lisaorbits, write_lisaorbits
    from tdialgebra.io.orbitfile import load_provider, provider_from_orbit
    from tdialgebra.io.positions import OrbitPositions, load_positions
    from tdialgebra.io.pytdi import (
        entry_to_pytdi,
        pytdi_combination,
    )
    from tdialgebra.io.pytdi import export_catalog as export_pytdi
    from tdialgebra.io.pytdi import identify as identify_loop
    from tdialgebra.io.pytdi import loop_to_string as pytdi_string
    from tdialgebra.io.pytdi import parse_string as parse_pytdi_string
    from tdialgebra.io.spk import write_spk
    from tdialgebra.io.tables import read_dt_table, write_table
    from tdialgebra.workflows.catalogs import best_surviving, catalog_max_dt, rank_catalog, select_entries
    from tdialgebra.workflows.deltat import DeltaTSeries, as_provider, check_pytdi, combination_entry, delta_t_series, delta_t_table, noise_table
    from tdialgebra.workflows.gw import data_snr, gw_response_to_file, load_track, snr_entries, snr_rows, snr_table
    from tdialgebra.workflows.instrument import estimate_instrument, instrument_config, simulate_instrument
    from tdialgebra.workflows.linear import linear_delta_t_series, refuse_lost
    from tdialgebra.workflows.sensitivity import (
        load_orbit_geometry,
        nominal_geometry,
        orbit_geometry,
        paper_ranking,
        paper_second_generation,
        sensitivity_entries,
        sensitivity_entry,
        sensitivity_ranking,
        sensitivity_rows,
        sensitivity_table,
        sky_sensitivity,
    )
    from tdialgebra.workflows.timedomain import (
        TdiJob,
        apply_to_file,
        open_measurements,
        simulate_to_file,
        simulation_config,
        tdi_job,
    )
