"""Gravitational waves: the optimal SNR of ``tqtdi snr`` and the link responses of ``tqtdi gw-response``.

Library calls, one per command (the command line, :mod:`tdialgebra.cli`, is a thin layer over them): each
takes Python objects or file names and returns numbers, arrays or JSON-ready dicts; none prints, parses
arguments or writes a figure. Public through :mod:`tdialgebra.api`.
"""

import numpy as np

from orbits.base import validate as v
from orbits.base.errors import InputError
from orbits.base.validate import MAX_SAMPLES
from tdialgebra.io.orbitfile import load_provider
from tdialgebra.workflows.deltat import combination_entry
from tdialgebra.workflows.sensitivity import entry_list, paper_second_generation, sensitivity_entry
from tdialgebra.workflows.timedomain import HDF5_EXTENSIONS

__all__ = ["snr_entries", "load_track", "snr_table", "snr_rows", "gw_response_to_file", "data_snr"]


#: ``tqtdi snr``"s combinations when none is named, and the orthogonal channels combined when given together: the
#: second-generation A2, E2, T2 (PyTDI's ortho; :mod:`tdialgebra.algebra.orthogonal`). The first-generation
#: A_opt, E_opt, T_opt leave laser noise on the flexing orbit; they are named "(first generation)" in tables.
SNR_DEFAULT = ("X16-1", "A2", "E2", "T2")
AET = ("A2", "E2", "T2")


def snr_entries(names=None, paper=False):
    """The combinations of ``tqtdi snr``: catalog names or loops (default :data:`SNR_DEFAULT`), or with ``paper``
    the paper"s 15 second-generation loops then A2, E2, T2; an identically zero loop is refused.

    >>> [e["name"] for e in snr_entries()]
    ['X16-1', 'A2', 'E2', 'T2']
    """
    if paper:
        return paper_second_generation() + [sensitivity_entry(n) for n in AET]
    entries = [sensitivity_entry(n) for n in (SNR_DEFAULT if names is None else names)]
    for e in entries:
        if e.get("loop") is not None:
            combination_entry(e)
    return entries


def load_track(path):
    """An orbit file as a :class:`tdialgebra.evaluation.snr.Track` (light times and positions; ``tqtdi snr --orbit``)."""
    from tdialgebra.evaluation.snr import Track
    from tdialgebra.io.positions import load_positions

    path = v.input_path(path, "orbit")
    return Track(load_positions(path), load_provider(path), str(path))


def galactic_binaries(sources):
    """The galactic binaries among the sources; a strain table is refused with its name."""
    from tdialgebra.evaluation.gw.sources import GalacticBinary

    for s in sources:
        if not isinstance(s, GalacticBinary):
            raise InputError(f"source {s.name!r} is a strain table: 'tqtdi snr' integrates quasi-monochromatic "
                             "sources (galactic binaries) along the orbit")
    return list(sources)


def snr_table(sources, entries, track, t_start, duration, schedule="continuous", step=None, test_mass="spacecraft"):
    """The optimal SNR of each source per combination along the orbit (``tqtdi snr``): ``{source name: result}``
    of :func:`tdialgebra.evaluation.snr.snr_track` (``rho^2 = int |S(t)|^2 / S_n(f(t), t) dt``; Cutler 1998,
    Eq. 2.3, on the flexing constellation; :mod:`tdialgebra.evaluation.snr`). ``sources``: galactic binaries
    (:func:`tdialgebra.io.gwsources.load_sources`); ``track``: :func:`load_track`; ``t_start``, ``duration``,
    ``step`` [s]."""
    from tdialgebra.evaluation import snr

    if isinstance(sources, str):
        from tdialgebra.io.gwsources import load_sources

        sources = load_sources(sources)
    if not isinstance(sources, (list, tuple)) or not sources:
        raise InputError(f"sources = {sources!r:.60}; allowed: a sources spec or a non-empty list of GalacticBinary")
    entry_list(entries)
    if not isinstance(track, snr.Track):
        raise InputError(f"track = {track!r:.60}; allowed: a Track (load_track)")
    t_start = v.check_number(t_start, "t_start", unit="s")
    duration = v.check_number(duration, "duration", 0.0, None, "s", lo_open=True)
    step = snr.DEFAULT_STEP if step is None else v.check_number(step, "step", 0.0, None, "s", lo_open=True)
    if duration / step > MAX_SAMPLES:
        raise InputError(f"duration / step = {duration:g} s / {step:g} s = {duration / step:.3g} steps; allowed: at "
                         f"most {MAX_SAMPLES}")
    return {s.name: snr.snr_track(s, entries, track, t_start, duration, step=step, schedule=schedule,
                                  test_mass=test_mass) for s in galactic_binaries(sources)}


#: Samples ``tqtdi snr --data`` reads into memory (six links, the template and the outputs: ~0.1 kB a sample).
MAX_DATA_SNR_SAMPLES = 20_000_000


def data_snr(sources, entries, data, orbit, step=600.0, test_mass="spacecraft"):
    """``tqtdi snr SOURCE --orbit ORBIT --data FILE``: the SNR of one source in a measurement file (issue 26).

    ``data``: a measurement file of ``tqtdi simulate`` (paper model; ``--gw SOURCE``; gaps and ``--schedule``
    windows as NaN or its mask); each combination of ``entries`` is applied to it and to the source's noise-free
    template on the valid samples (:func:`tdialgebra.evaluation.snr.snr_of_samples`: matched-filter, optimal,
    predicted on the valid samples, schedule-weighted over the span; the file's ``schedule`` attribute, else
    continuous). Returns ``{"data", "orbit", "source", "schedule", "t0", "fs", "n", "combinations": {name:
    {...}}}`` (JSON-ready)."""
    from tdialgebra.evaluation import snr
    from tdialgebra.workflows.timedomain import open_measurements

    sources = galactic_binaries(sources)
    if len(sources) != 1:
        raise InputError(f"--data measures one source at a time; got {len(sources)} ({', '.join(s.name for s in sources)})")
    (source,) = sources
    track = load_track(orbit)
    with open_measurements(data) as m:
        if getattr(m, "model", None) != "paper" or hasattr(m, "delays"):
            raise InputError(f"{str(data)!r}: --data reads this toolkit's paper-model measurement files "
                             "(tqtdi simulate --model paper); this one is not")
        if m.n > MAX_DATA_SNR_SAMPLES:
            raise InputError(f"{str(data)!r} holds {m.n} samples; --data reads at most {MAX_DATA_SNR_SAMPLES} "
                             "into memory (a lower --fs or a shorter --duration)")
        y, t0, fs = m.read(0, m.n), m.t0, m.fs
        schedule = str(m.attrs.get("schedule", "continuous"))
        injected = m.attrs.get("gw_sources")
    out = {"data": str(data), "orbit": str(orbit), "source": source.name, "schedule": schedule, "t0": t0, "fs": fs,
           "n": len(next(iter(y.values()))), "injected": injected, "combinations": {}}
    for entry in entries:
        r = snr.snr_of_samples(source, entry, track, y, t0, fs, schedule=schedule, test_mass=test_mass, step=step)
        out["combinations"][entry["name"]] = {k: (list(r[k]) if k == "band" else r[k]) for k in
                                              ("matched_filter_snr", "optimal_snr", "predicted_snr", "scheduled_snr",
                                               "valid_fraction", "observed_fraction", "band")}
    return out


def snr_rows(results, sources):
    """One row per source and combination of :func:`snr_table`'s results (and per source for the combined A/E/T:
    the sum of squares and the network SNR); ``tqtdi snr -o``'s table."""
    rows = []
    for s in sources:
        r = results[s.name]
        base = {"source": s.name, "frequency_hz": s.frequency, "amplitude": s.amplitude,
                "duration_s": r["duration_s"], "observed_s": r["observed_s"], "schedule": r["schedule"]}
        for name, rho, sn in zip(r["names"], r["snr"], r["S_n_mean"]):
            rows.append({**base, "combination": name, "snr": float(rho), "S_n_at_f0_per_hz": float(sn)})
        c = r["combined"]
        if c:
            label = "+".join(c["names"])
            rows.append({**base, "combination": f"{label} (sum of squares)", "snr": c["sum_of_squares_snr"],
                         "S_n_at_f0_per_hz": None})
            rows.append({**base, "combination": f"{label} (network)", "snr": c["network_snr"], "S_n_at_f0_per_hz": None})
    return rows



def _proper_time_free(path):
    """True unless ``path`` is a lisaorbits file with non-zero proper-time deviations (then tps/y would differ)."""
    from tdialgebra.io.hdf5 import open_hdf5
    from tdialgebra.io.lisaorbits import is_lisaorbits_file

    if not is_lisaorbits_file(path):
        return True
    with open_hdf5(path, "orbit file") as f:
        return "tps/delta_t" not in f or not np.any(np.asarray(f["tps/delta_t"]))


def gw_response_to_file(sources, orbit, output, n, fs, t0=None, progress=None, inputs=()):
    """The six link responses of GW sources on an orbit, written in LISA GW Response's file layout
    (``tqtdi gw-response SOURCES --orbit F -o OUT``).

    :func:`tdialgebra.evaluation.gw.response.link_responses` (the sources summed; the exact emission and
    reception events on the orbit's light times and positions) on ``t0 + arange(n) / fs``, written by
    :func:`tdialgebra.io.gwfile.write_gw_file`: a file LISA Instrument accepts as
    ``Instrument(gws=output, orbits=<the same orbit exported>)``.

    Parameters
    ----------
    sources : str or list
        :func:`tdialgebra.io.gwsources.load_sources`'s spec (a JSON file, ``vb:NAME``, ``vb:all``) or its sources.
    orbit : str or path
        An orbit file (Chebyshev, trajectory or lisaorbits).
    output : str or path
        The HDF5 file to write.
    n, fs : int, float
        Samples and sampling frequency [Hz].
    t0 : float, optional
        First sample [s on the orbit's time axis] (default: the span's start + 60 s; at least 2 s in).
    progress : object, optional
        Anything with ``update(n)``.

    Returns
    -------
    dict
        ``output``, ``sources`` (names), ``t0``, ``fs``, ``size``, ``timeframe`` (``both``, or ``tcb`` for a
        lisaorbits file with proper-time deviations), ``rms`` per link.
    """
    from tdialgebra.evaluation.gw.response import link_responses
    from tdialgebra.evaluation.gw.sources import GalacticBinary, StrainTable
    from tdialgebra.io.gwfile import write_gw_file
    from tdialgebra.io.gwsources import check_band, load_sources
    from tdialgebra.io.positions import load_positions

    if isinstance(sources, str):
        sources = load_sources(sources)
    if not isinstance(sources, (list, tuple)) or not sources or not all(isinstance(s, (GalacticBinary, StrainTable))
                                                                         for s in sources):
        raise InputError(f"sources = {sources!r:.60}; allowed: a sources spec (a JSON file, vb:NAME, vb:all) or a "
                         "non-empty list of GalacticBinary / StrainTable")
    v.input_path(orbit, "orbit")
    v.check_output(output, HDF5_EXTENSIONS, "output", inputs=[orbit])
    n = v.check_integer(n, "n", 2, v.MAX_FILE_SAMPLES)
    fs = v.check_number(fs, "fs", *v.FS_HZ)
    provider = load_provider(orbit)
    positions = load_positions(orbit)
    lo = max(provider.span[0], positions.span[0])
    hi = min(provider.span[1], positions.span[1])
    t0 = lo + 60.0 if t0 is None else v.check_number(t0, "--t0", unit="s")
    t_end = t0 + (n - 1) / fs
    if t0 < lo + 2.0 or t_end > hi:
        raise InputError(f"--t0 {t0:.1f} s to {t_end:.1f} s does not fit in the orbit's span {lo + 2.0:.1f} .. {hi:.1f} s "
                         f"(2 s kept at the start for the light time)")
    check_band(sources, t0, t_end, fs)
    both = _proper_time_free(orbit)
    info = write_gw_file(output, sources, t0, 1.0 / fs, n, lambda t: link_responses(sources, t, provider, positions),
                         orbit_path=str(orbit), both=both, progress=progress, inputs=inputs)
    return {"output": str(output), "sources": [s.name for s in sources], "t0": t0, "fs": fs, "size": n,
            "timeframe": "both" if both else "tcb", "rms": info["rms"]}
