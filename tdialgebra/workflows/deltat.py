"""Delta t on an orbit and the noise table: ``tqtdi dt``, ``dt --all``, ``check --pytdi``, ``noise``.

Library calls, one per command (the command line, :mod:`tdialgebra.cli`, is a thin layer over them): each
takes Python objects or file names and returns numbers, arrays or JSON-ready dicts; none prints, parses
arguments or writes a figure. Public through :mod:`tdialgebra.api`.

Delta t of X16-1 on synthetic flexing arms (any light-time provider works where an orbit file does):

>>> from tdialgebra.evaluation.compile import SinusoidalArms
>>> arms = SinusoidalArms.tianqin_like()  # breathing arms, 3.65-day period
>>> series = delta_t_series("X16-1", arms, cadence=3600.0, years=1 / 365.25)
>>> series.name, series.t.size, series.dt.shape == series.t.shape
('X16-1', 24, True)
>>> stats = series.statistics()
>>> 0 < stats["max_abs"] < 1e-9
True
"""


from dataclasses import dataclass

import numpy as np

from orbits.base.errors import InputError
from orbits.base.validate import MAX_SAMPLES
from tdialgebra.algebra.report import is_trivial
from tdialgebra.evaluation import noise
from tdialgebra.evaluation.compile import CompiledLoop, compile_loop, sample_times, statistics
from tdialgebra.io.catalog import catalog_entries, resolve_entry
from tdialgebra.io.orbitfile import load_provider, provider_from_orbit

__all__ = ["as_provider", "combination_entry", "DeltaTSeries", "delta_t_series", "delta_t_table", "check_pytdi",
           "noise_table", "check_noise_name"]


#: The epoch of an orbit geometry stays this far inside the orbit's span [s] (as ``tqtdi dt``'s samples).
EPOCH_MARGIN = 30.0
#: The combinations ``tqtdi noise`` compares when none is named.
NOISE_DEFAULT = ("alpha", "X", "U", "P", "E", "alpha12-1", "X16-1")


def as_provider(orbit, exact=False):
    """A light-time provider (``L``, ``Ldot``, ``span``) from an orbit file, an orbit object or a provider.

    Parameters
    ----------
    orbit : str, path, orbits.chebyshev.ChebyshevOrbit or provider
        A file for :func:`tdialgebra.io.orbitfile.load_provider` (Chebyshev orbit, trajectory, lisaorbits
        HDF5), a :class:`~orbits.chebyshev.ChebyshevOrbit` (its light times, resampled unless ``exact``), or
        anything with ``L(link, t)``, ``Ldot(link, t)`` and ``span`` (returned as it is).
    exact : bool
        Evaluate the light-time solution directly instead of its resampled form (slower; same to 1e-15 s).
    """
    if all(hasattr(orbit, a) for a in ("L", "Ldot", "span")):
        return orbit
    if hasattr(orbit, "position") and hasattr(orbit, "span"):
        return provider_from_orbit(orbit, exact=exact)
    return load_provider(orbit, exact=exact)


def combination_entry(combination):
    """The catalog entry (a dict with ``name``, ``loop``, ``anchor``) a combination names.

    ``combination`` is a catalog name (``"X16-1"``), a loop in arrow notation or an entry dict. An
    identically zero combination (a loop retracing its own steps, ``->1 <-1``) is refused: its Delta t is
    zero by construction.

    >>> combination_entry("X16-1")["loop"]
    "->3'322'[22'3'3 <-2'233']33'2'2"
    """
    if isinstance(combination, dict):
        entry = combination
    elif isinstance(combination, str):
        entry = resolve_entry(combination)
    else:
        raise InputError(f"a combination is a catalog name, a loop in arrow notation or an entry, not {combination!r}")
    if entry.get("loop") is None:
        raise InputError(f"{entry.get('name')}: has no loop (a y expression only), so no light-time walk to evaluate")
    if is_trivial(entry["loop"], entry.get("anchor")):
        raise InputError(f"{entry.get('name') or entry['loop']}: the loop retraces its own steps, its combination is "
                         "identically zero (trivial), so its Delta t is 0 by construction")
    return entry


@dataclass(frozen=True)
class DeltaTSeries:
    """Delta t(t) of one combination on one orbit: the residual laser-noise time difference (paper Eq. 14).

    Attributes
    ----------
    name : str
        The combination's name (or its arrow notation).
    compiled : tdialgebra.evaluation.compile.CompiledLoop
        The loop with its anchor, compiled; ``compiled(provider, t)`` evaluates more times.
    t : numpy.ndarray
        Anchor times [s, TDB from the orbit's epoch].
    cadence : float
        Their spacing [s].
    dt : numpy.ndarray
        Delta t [s] at ``t``.
    light_time_bound : float or None
        For a lisaorbits file: its interpolation bound per light time [s].
    """

    name: str
    compiled: CompiledLoop
    t: np.ndarray
    cadence: float
    dt: np.ndarray
    light_time_bound: float = None

    @property
    def loop(self):
        """The loop (:class:`~tdialgebra.algebra.loops.Loop`)."""
        return self.compiled.loop

    @property
    def anchor(self):
        """The event at time t."""
        return self.compiled.anchor

    def statistics(self):
        """``tqtdi dt``'s figures: :func:`~tdialgebra.evaluation.compile.statistics` plus the name, loop, anchor."""
        stats = statistics(self.t, self.dt)
        stats.update({"name": self.name, "loop": str(self.loop), "anchor": self.anchor,
                      "cadence_s": self.cadence, "t_max_days": stats["t_max"] / 86400.0})
        if self.light_time_bound is not None:
            stats["light_time_interpolation_bound_s"] = self.light_time_bound
        return stats


def _times(provider, cadence, years):
    lo, hi = provider.span
    if (hi - lo) / cadence > MAX_SAMPLES:
        raise InputError(f"--cadence {cadence:g} s gives {(hi - lo) / cadence:.3g} samples of the orbit's "
                         f"span; allowed: at most {MAX_SAMPLES} (raise --cadence or give --years)")
    return sample_times(provider, cadence, years)


def delta_t_series(combination, orbit, cadence=600.0, years=None, exact=False):
    """Delta t(t) of a combination on an orbit (``tqtdi dt NAME --orbit FILE``).

    Parameters
    ----------
    combination : str or dict
        A catalog name (``"X16-1"``), a loop in arrow notation or a catalog entry.
    orbit : str, path, ChebyshevOrbit or provider
        See :func:`as_provider`.
    cadence : float
        Spacing of the anchor times [s] (600).
    years : float, optional
        Only the first ``years`` of the orbit.
    exact : bool
        Evaluate the light times directly (see :func:`as_provider`).

    Returns
    -------
    DeltaTSeries
        ``t`` and ``dt`` arrays, the compiled loop, ``statistics()``.
    """
    entry = combination_entry(combination)
    provider = as_provider(orbit, exact=exact)
    t = _times(provider, cadence, years)
    compiled = compile_loop(entry["loop"], anchor=entry.get("anchor"), name=entry.get("name"))
    return DeltaTSeries(str(entry.get("name") or entry["loop"]), compiled, t, float(cadence), compiled(provider, t),
                        getattr(provider, "error_bound", None))


def delta_t_table(orbit, cadence=600.0, years=None, exact=False, entries=None, progress=None, return_series=False):
    """Delta t statistics of every catalogued combination on an orbit (``tqtdi dt --all``).

    Parameters
    ----------
    orbit, cadence, years, exact
        As :func:`delta_t_series`.
    entries : list of dict, optional
        The entries to evaluate (default :func:`tdialgebra.io.catalog.catalog_entries`: the catalogs, or the
        paper's named loops if none is installed).
    progress : object, optional
        Anything with ``update(n, status=...)`` (e.g. :class:`orbits.base.progress.Progress`).
    return_series : bool
        Also return the anchor times and every entry's Delta t series.

    Returns
    -------
    rows : list of dict
        One row per entry: ``name``, ``loop``, ``anchor``, ``family``, ``generation``, ``max_abs_dt_s``,
        ``rms_dt_s``, ``t_max_s``.
    t : numpy.ndarray
        With ``return_series``: the anchor times [s].
    series : dict
        With ``return_series``: ``{name: Delta t [s] at t}``.

    Examples
    --------
    >>> from tdialgebra.evaluation.compile import SinusoidalArms
    >>> entries = [combination_entry(name) for name in ("X", "X16-1")]
    >>> rows, t, series = delta_t_table(SinusoidalArms.tianqin_like(), 3600.0, 1 / 365.25, entries=entries,
    ...                                 return_series=True)
    >>> [r["name"] for r in rows], t.size, series["X16-1"].shape
    (['X', 'X16-1'], 24, (24,))
    """
    provider = as_provider(orbit, exact=exact)
    return delta_t_rows(provider, _times(provider, cadence, years), catalog_entries() if entries is None else entries,
                  progress, return_series)


def delta_t_rows(provider, t, entries, progress=None, return_series=False):
    """:func:`delta_t_table` on the anchor times ``t``."""
    rows, series = [], {}
    for e in entries:
        compiled = compile_loop(e["loop"], anchor=e.get("anchor"), name=e.get("name"))
        dt = compiled(provider, t)
        if return_series:
            series[e["name"]] = dt
        s = statistics(t, dt)
        rows.append({"name": e["name"], "loop": str(compiled.loop), "anchor": compiled.anchor,
                     "family": e.get("family"), "generation": e.get("generation"),
                     "max_abs_dt_s": s["max_abs"], "rms_dt_s": s["rms"], "t_max_s": s["t_max"]})
        if progress is not None:
            progress.update(1, status=e["name"])
    return (rows, t, series) if return_series else rows


def check_pytdi(text, anchor=None):
    """The closure report of a PyTDI path string, plus which catalog entry it is (``tqtdi check --pytdi``).

    Parameters
    ----------
    text : str
        PyTDI's path string, e.g. ``"131212131 -121313121"`` (anchor at event n/2, as ``from_string``'s
        ``half_way_shift``).
    anchor : int, optional
        Another anchor event.

    Returns
    -------
    dict
        :func:`~tdialgebra.algebra.report.closure_report` of the loop, with ``pytdi`` (the string) and
        ``catalog`` (:func:`tdialgebra.io.pytdi.identify`: name, relabelling, sign, rotation, or None).

    Examples
    --------
    PyTDI's X2 is the catalog's X16-1 read backwards, i.e. -X16-1:

    >>> r = check_pytdi("131212131 -121313121")
    >>> r["catalog"]["name"], r["catalog"]["sign"], r["highest"]
    ('X16-1', -1, 'Ldot6')
    """
    from tdialgebra.algebra.report import closure_report
    from tdialgebra.io.pytdi import identify, parse_string

    loop, pytdi_anchor = parse_string(text)
    report = closure_report(str(loop), pytdi_anchor if anchor is None else anchor)
    report["pytdi"] = text.strip()
    report["catalog"] = identify(loop)
    return report


def noise_table(names=None, band=noise.DEFAULT_BAND, dt=None):
    """The noise comparison (``tqtdi noise``): each combination's smallest required Delta t over a band.

    The required dt is where the residual laser noise ``(2 pi f dt)^2 |C|^2`` equals the combination's
    secondary noise (paper Sec. III, Eqs. 27-28; :mod:`tdialgebra.evaluation.noise`).

    Parameters
    ----------
    names : list of str, optional
        Families (alpha, X, U, P, E, ...), second-generation families (alpha12, X16, ...) or catalog names.
    band : (float, float)
        Frequencies [Hz] over which the minimum is taken (1e-4..0.1).
    dt : float, optional
        A time difference [s]: also where it is effective and ineffective, up to 1 Hz.

    Returns
    -------
    list of dict
        ``name``, ``min_required_dt_s``, ``f_at_min_hz``; with ``dt`` also ``effective_bands_hz`` and
        ``ineffective_bands_hz``.

    Examples
    --------
    >>> row = noise_table(["alpha"])[0]
    >>> row["name"], 1e-8 < row["min_required_dt_s"] < 1e-6
    ('alpha', True)
    """
    names = [check_noise_name(n) for n in names] if names else list(NOISE_DEFAULT)
    f_lo, f_hi = (float(b) for b in band)
    out = []
    for name in names:
        dt_min, f_min = noise.required_dt_minimum(name, band=(f_lo, f_hi))
        row = {"name": name, "min_required_dt_s": dt_min, "f_at_min_hz": f_min}
        if dt is not None:
            row["dt_s"] = dt
            row["effective_bands_hz"] = noise.effective_bands(name, dt, band=(f_lo, 1.0))
            row["ineffective_bands_hz"] = noise.ineffective_bands(name, dt, band=(f_lo, 1.0))
        out.append(row)
    return out


def check_noise_name(name):
    """``name`` if the noise model knows it: a family or first-generation name (alpha, X, beta, ...), a
    second-generation family (alpha12, X16, ...) or a catalog entry (X16-1, ...); else InputError, so that
    ``X16-999`` is refused instead of being answered with the X16 family's numbers."""
    base = str(name).split("-")[0]
    if "-" not in str(name) and (base in noise.FAMILY_ALIASES or
                                 any(base == f + suffix for f in noise.FAMILY_ALIASES for suffix in ("12", "16"))):
        return name
    names = [e["name"] for e in catalog_entries()]
    if name in names:
        noise.family(name)  # a catalogued name of a family the noise model knows
        return name
    close = [n for n in names if n.split("-")[0] == base][:8]
    raise InputError(f"no combination named {name!r} for the noise comparison"
                     + (f"; {base} has {', '.join(close)}" if close else
                        "; names are families (alpha, X, U, P, E, beta, ...), alpha12, X16, ... or catalog names"))
