"""The sensitivity: ``tqtdi sensitivity`` on the nominal or an orbit's constellation, and at one sky position.

Library calls, one per command (the command line, :mod:`tdialgebra.cli`, is a thin layer over them): each
takes Python objects or file names and returns numbers, arrays or JSON-ready dicts; none prints, parses
arguments or writes a figure. Public through :mod:`tdialgebra.api`.
"""

import math

import numpy as np

from orbits.base import validate as v
from orbits.base.errors import InputError
from orbits.base.validate import MAX_SAMPLES
from tdialgebra.io.catalog import catalog_entries, load_catalog, resolve_entry
from tdialgebra.io.orbitfile import provider_from_orbit
from tdialgebra.workflows.deltat import EPOCH_MARGIN, as_provider

__all__ = ["orbit_geometry", "load_orbit_geometry", "nominal_geometry", "sensitivity_entries",
           "sensitivity_entry", "paper_second_generation", "sensitivity_table", "sensitivity_rows",
           "sensitivity_ranking", "sky_sensitivity", "paper_ranking"]


def orbit_geometry(orbit, provider=None, epoch=None):
    """The constellation of a Chebyshev orbit at one epoch, for the sensitivity (``tqtdi sensitivity --orbit``).

    Parameters
    ----------
    orbit : orbits.chebyshev.ChebyshevOrbit
        The orbit: spacecraft positions ``orbit.position(epoch)``.
    provider : light-time provider, optional
        The light times the plans use (default: the orbit's, :func:`as_provider`).
    epoch : float, optional
        [s, TDB from t0]; default the span's start + 30 s; at least 30 s inside the span.

    Returns
    -------
    tdialgebra.evaluation.sensitivity.Geometry
    """
    from tdialgebra.evaluation.sensitivity import Geometry

    provider = as_provider(orbit) if provider is None else provider
    lo, hi = provider.span
    epoch = lo + EPOCH_MARGIN if epoch is None else float(epoch)
    if not (math.isfinite(epoch) and lo + EPOCH_MARGIN <= epoch <= hi - EPOCH_MARGIN):
        raise InputError(f"--epoch {epoch!r} s must lie in the orbit's span {lo:.0f}..{hi:.0f} s, "
                         f"{EPOCH_MARGIN:g} s clear of its ends")
    pos = np.asarray(orbit.position(epoch), dtype=float).reshape(3, 3)
    return Geometry(pos, provider=provider, epoch=epoch, label=f"orbit at t = {epoch:.0f} s ({epoch / 86400.0:.3f} d)")


def load_orbit_geometry(path, epoch=None):
    """:func:`orbit_geometry` of an orbit file (a Chebyshev orbit of ``tqtdi orbit fit``, or a trajectory)."""
    from orbits import trajectory
    from orbits.chebyshev import ChebyshevOrbit
    from tdialgebra.io.filekind import require_orbit

    if require_orbit(path) == "lisaorbits":
        raise InputError(f"--orbit {str(path)!r} is a lisaorbits orbit file (HDF5); 'tqtdi sensitivity' wants an "
                         "interpolated orbit (.npz, 'tqtdi orbit fit') or a trajectory (.npz, 'tqtdi orbit integrate'): "
                         "it needs the satellites' positions in the orbit's frame")
    tag = trajectory.read_format_tag(path, "orbit")  # one line for a missing, empty, truncated or foreign file
    if tag == trajectory.FORMAT:
        orbit = ChebyshevOrbit.fit(trajectory.Trajectory.load(path))
    else:
        orbit = ChebyshevOrbit.load(path)
    return orbit_geometry(orbit, provider_from_orbit(orbit), epoch)



#: Frequencies [Hz] of ``tqtdi sensitivity``'s table; the figure of merit of rankings (S_h at the centre of
#: TianQin's band) [Hz]; the relative difference of S_h below which two loops tie in a ranking.
REPORT_FREQUENCIES = (1e-3, 1e-2, 1e-1)
RANK_FREQUENCY = 1e-2
TIE = 1e-3


def finite_or_none(x):
    x = float(x)
    return x if math.isfinite(x) else None


def nominal_geometry(facing_j0806=False):
    """The nominal equilateral constellation of ``tqtdi sensitivity`` without ``--orbit``: arm
    :data:`orbits.constants.NOMINAL_ARM` [m]; with ``facing_j0806`` its plane normal points to RX J0806.3+1527
    (ecliptic 120.5 deg, -4.7 deg, :mod:`orbits.constants`), as TianQin's does (geocentric equatorial frame).

    >>> nominal_geometry(facing_j0806=True).label
    'nominal equilateral facing RX J0806.3+1527, arm 1.73205e+08 m'
    """
    from orbits.constants import NOMINAL_ARM, RXJ0806_ECL_LAT, RXJ0806_ECL_LON
    from tdialgebra.evaluation import sensitivity as sens

    if not facing_j0806:
        return sens.Geometry.nominal(NOMINAL_ARM)
    normal = sens.source_frame(RXJ0806_ECL_LAT, RXJ0806_ECL_LON)[0]
    geo = sens.Geometry.nominal(NOMINAL_ARM, normal=normal)
    return sens.Geometry(geo.positions, label=f"nominal equilateral facing RX J0806.3+1527, arm {NOMINAL_ARM:.6g} m")


def sensitivity_entries():
    """Every catalog entry (loops and the y-only A/E/T; ``tqtdi sensitivity --all``); the paper's loops if the
    catalog is missing."""
    try:
        return load_catalog()
    except InputError:
        return catalog_entries()


def sensitivity_entry(name):
    """A catalog entry by name (also A/E/T, which have only a y expression) or an arrow-notation loop.

    >>> sensitivity_entry("A_opt")["loop"] is None, sensitivity_entry("X16-1")["name"]
    (True, 'X16-1')
    """
    for e in sensitivity_entries():
        if e["name"] == name:
            return e
    return resolve_entry(name)


def paper_second_generation():
    """The entries of the paper's 15 printed second-generation loops (``tqtdi sensitivity --paper``; paper Sec. III B)."""
    from tdialgebra.algebra.paper import SECOND_GENERATION_PRINTED

    return [sensitivity_entry(n) for n in SECOND_GENERATION_PRINTED]


def entry_list(entries):
    """InputError unless ``entries`` is a non-empty list of catalog entries (dicts with a name)."""
    if not isinstance(entries, (list, tuple)) or not entries or not all(isinstance(e, dict) and "name" in e
                                                                         for e in entries):
        raise InputError(f"entries = {entries!r:.60}; allowed: a non-empty list of catalog entries "
                         "(sensitivity_entry, snr_entries, catalog_entries)")
    return entries


def sensitivity_table(entries, geometry, f, test_mass="spacecraft", n_sky=None):
    """``tqtdi sensitivity``'s numbers: :func:`tdialgebra.evaluation.sensitivity.sensitivity_of` (R, S_n and
    S_h = S_n / R per entry on the frequencies ``f`` [Hz]; :mod:`tdialgebra.evaluation.sensitivity`, Eqs. 1-5)
    plus the same at :data:`REPORT_FREQUENCIES` (``"at"``, ``"at_R"``, ``"at_S_n"``: (n, 3)).

    >>> from tdialgebra.evaluation.sensitivity import frequency_grid
    >>> out = sensitivity_table([sensitivity_entry("X16-1")], nominal_geometry(), frequency_grid(n=5), n_sky=48)
    >>> out["S_h"].shape, out["at"].shape
    ((1, 5), (1, 3))
    """
    from tdialgebra.evaluation import sensitivity as sens

    entry_list(entries)
    if not hasattr(geometry, "provider"):
        raise InputError(f"geometry = {geometry!r:.60}; allowed: a Geometry (nominal_geometry, orbit_geometry)")
    try:
        given = np.asarray(f)
        if given.dtype == bool:  # True is not 1 Hz (hostile_pass2's api case)
            raise TypeError
        f = np.atleast_1d(np.asarray(given, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"f = {f!r:.60}; allowed: frequencies [Hz], positive finite numbers") from None
    if f.ndim != 1 or not f.size or f.size > MAX_SAMPLES or not np.all(np.isfinite(f) & (f > 0) & (f <= v.FS_HZ[1])):
        raise InputError(f"f = {f!r:.60}; allowed: 1 to {MAX_SAMPLES} frequencies in (0, {v.FS_HZ[1]:g}] Hz")
    n_sky = sens.DEFAULT_SKY if n_sky is None else v.check_integer(n_sky, "n_sky", 1, 1_000_000)
    out = sens.sensitivity_of(entries, geometry, f, test_mass=test_mass, n_sky=n_sky)
    at = sens.sensitivity_of(entries, geometry, np.array(REPORT_FREQUENCIES), test_mass=test_mass, n_sky=n_sky)
    out["at"] = at["S_h"]
    out["at_R"], out["at_S_n"] = at["R"], at["S_n"]
    return out


def _best(curve, f):
    if not np.any(np.isfinite(curve)):
        return None, None
    i = int(np.nanargmin(curve))
    return float(curve[i]), float(f[i])


def sensitivity_rows(entries, result):
    """One row per entry of :func:`sensitivity_table`'s result (``tqtdi sensitivity --all -o``'s table): S_h at
    1e-3, 1e-2, 1e-1 Hz [1/Hz], the best S_h on the grid [1/Hz] and where [Hz]."""
    rows = []
    for i, e in enumerate(entries):
        best, fbest = _best(result["S_h"][i], result["f"])
        row = {"name": e.get("name"), "family": e.get("family"), "generation": e.get("generation"),
               "n_links": e.get("n_links"), "n_beams": e.get("n_beams"),
               "vanishes": bool(result["vanishes"][i])}
        for f, value in zip(REPORT_FREQUENCIES, result["at"][i]):
            row[f"S_h_{f:.0e}_per_hz"] = finite_or_none(value)
        row["best_S_h_per_hz"], row["f_best_hz"] = best, fbest
        rows.append(row)
    return rows


def sensitivity_ranking(rows, key=f"S_h_{RANK_FREQUENCY:.0e}_per_hz"):
    """:func:`sensitivity_rows` sorted by ``key`` (smaller S_h is better); entries without a value last."""
    return sorted(rows, key=lambda r: (r[key] is None, r[key] if r[key] is not None else 0.0, r["name"]))


def sky_sensitivity(entries, geometry, f, result, lat_deg, lon_deg, psi_deg=None):
    """R and S_h = S_n / R at one sky position (``tqtdi sensitivity --sky LAT,LON [--psi PSI]``): ``{"R", "S_h"}``
    (n, nf), S_n from :func:`sensitivity_table`'s ``result``; R from
    :func:`tdialgebra.evaluation.sensitivity.direction_response` (ecliptic latitude and longitude [deg],
    geocentric J2000; averaged over polarisation without ``psi_deg``). A combination that vanishes has R = 0
    and S_h NaN; a null of the response (R = 0) gives S_h = inf."""
    from tdialgebra.evaluation import sensitivity as sens

    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    psi = None if psi_deg is None else math.radians(psi_deg)
    R = np.stack([sens.direction_response(e, geometry, f, lat, lon, psi) for e in entries])
    R[result["vanishes"]] = 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        S_h = np.where(R > 0, result["S_n"] / np.where(R > 0, R, 1.0), np.inf)
    S_h[result["vanishes"]] = np.nan
    return {"R": R, "S_h": S_h}


def paper_ranking(geometry, dt_by_name=None, f=None):
    """The paper's 15 second-generation loops ranked by sensitivity (S_h at each report frequency) and by
    Delta t (``dt_by_name``: name -> ``max |Delta t|`` [s]); and whether the eight-beam loops (P16, E16; paper
    Sec. III B: "the eight-beam interferometers are better") come first by each figure (``tqtdi reproduce``)."""
    from tdialgebra.evaluation import sensitivity as sens

    entries = paper_second_generation()
    f = sens.frequency_grid() if f is None else f
    result = sensitivity_table(entries, geometry, f)
    rows = sensitivity_rows(entries, result)
    out = {"geometry": geometry.label, "by_sensitivity": {}, "rows": rows}
    eight = {r["name"] for r in rows if r["n_beams"] == 8}
    for fr in REPORT_FREQUENCIES:
        key = f"S_h_{fr:.0e}_per_hz"
        order = [r["name"] for r in sensitivity_ranking(rows, key)]
        best = rows[[r["name"] for r in rows].index(order[0])][key]
        # S_h within TIE of the best are a tie (on equal arms a family's loops share S_h exactly)
        tied = [r["name"] for r in rows if r[key] is not None and r[key] <= best * (1 + TIE)]
        out["by_sensitivity"][f"{fr:.0e}"] = {
            "order": order, "best": order[0], "tied_with_best": tied,
            "eight_beam_best": all(n in eight for n in tied),
            "eight_beam_tied_best": any(n in eight for n in tied),
        }
    if dt_by_name:
        order = sorted((n for n in dt_by_name if n in {r["name"] for r in rows}), key=lambda n: dt_by_name[n])
        out["by_dt"] = {"order": order, "best": order[0] if order else None,
                        "eight_beam_best": bool(order) and order[0] in eight}
    out["eight_beam_best_by_sensitivity"] = all(v["eight_beam_best"] for v in out["by_sensitivity"].values())
    return out
