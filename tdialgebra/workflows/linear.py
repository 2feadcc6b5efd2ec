"""Linear combinations of loops on an orbit and on data (A2, E2, T2; A_opt, E_opt, T_opt), and the refusal of a
combination that needs a lost link: ``tqtdi dt A2``, ``tqtdi tdi A2 --data F``, ``tqtdi tdi NAME --without 1``.

Library calls (the command line is a thin layer over them). A linear entry of the catalog
(:func:`tdialgebra.io.catalog.linear_entry`) lists its parts (``components``: loop, anchor, start satellite and
weight). On an orbit its Delta t is the equivalent time difference of
:func:`tdialgebra.algebra.orthogonal.effective_delta_t` (independent lasers on the parts' start satellites);
on data it is ``sum_j w_j loop_j`` with every part through the same processor as a single loop
(:class:`tdialgebra.workflows.timedomain.TdiJob`: LISA Instrument files with their axis, delays, intermediary
variables and clock correction), valid where every part is.

A lost link (issue 26 item 3): a measurement file may flag links lost (its attribute ``lost_links``, e.g.
``"1,2'"``, whose series may then be absent: :func:`tdialgebra.io.filecheck.check_measurement_file`), and ``available``
(``--without LINK``, ``--without-arm ARM``) names more; a combination that uses one is refused, naming the best
surviving catalog entry (:func:`tdialgebra.workflows.catalogs.best_surviving`).
"""

import json
from dataclasses import dataclass

import numpy as np

from orbits.base.errors import InputError
from orbits.links import LINKS
from tdialgebra.algebra.available import check_available, describe, missing_links
from tdialgebra.algebra.loops import Loop
from tdialgebra.algebra.orthogonal import effective_delta_t, is_linear, label
from tdialgebra.evaluation.compile import compile_loop, statistics

__all__ = ["linear_entry_named", "LinearDeltaT", "linear_delta_t_series", "refuse_lost", "LinearTdiJob"]


def linear_entry_named(name):
    """The catalog entry of a linear combination (``"A2"``, ``"E_opt"``, ...), with its ``components``."""
    from tdialgebra.io.catalog import find_entry

    if not is_linear(name):
        raise InputError(f"{name!r} is not a linear combination (A_opt, E_opt, T_opt, A2, E2, T2)")
    entry = find_entry(name)
    if not entry.get("components"):
        raise InputError(f"catalog entry {name!r} lists no components: run 'tqtdi catalog build'")
    return entry


def _parts(entry):
    return [{"name": c["name"], "loop": c["loop"], "anchor": c["anchor"], "weight": float(c["weight"]),
             "start": int(c["start"])} for c in entry["components"]]


class LinearCompiled:
    """``sum_j w_j loop_j`` compiled: ``self(provider, t)`` is Delta t_eff [s] (>= 0), ``parts`` the compiled loops."""

    def __init__(self, entry):
        self.name = entry["name"]
        self.components = _parts(entry)
        self.parts = [compile_loop(c["loop"], anchor=c["anchor"], name=c["name"]) for c in self.components]
        self.loop = None
        self.anchor = None

    def part_series(self, provider, t):
        """{part name: Delta t [s] at t}."""
        return {c["name"]: p(provider, t) for c, p in zip(self.components, self.parts)}

    def __call__(self, provider, t):
        series = self.part_series(provider, t)
        return effective_delta_t([(c["weight"], c["start"], series[c["name"]]) for c in self.components])


@dataclass(frozen=True)
class LinearDeltaT:
    """Delta t_eff(t) of a linear combination on an orbit (:func:`tdialgebra.algebra.orthogonal.effective_delta_t`)
    and each part's Delta t(t); ``statistics()`` as :class:`tdialgebra.workflows.deltat.DeltaTSeries`'s."""

    name: str
    compiled: LinearCompiled
    t: np.ndarray
    cadence: float
    dt: np.ndarray
    parts: dict
    light_time_bound: float = None

    def statistics(self):
        stats = statistics(self.t, self.dt)
        stats.update({"name": self.name, "label": label(self.name), "loop": None, "anchor": None,
                      "components": {c["name"]: c["weight"] for c in self.compiled.components},
                      "delta_t": "effective: sqrt(sum over start satellites of (sum w_j Delta t_j)^2)",
                      "parts_max_abs_s": {k: float(np.max(np.abs(x))) for k, x in self.parts.items()},
                      "cadence_s": self.cadence, "t_max_days": stats["t_max"] / 86400.0})
        if self.light_time_bound is not None:
            stats["light_time_interpolation_bound_s"] = self.light_time_bound
        return stats


def linear_delta_t_series(name, orbit, cadence=600.0, years=None, exact=False):
    """Delta t_eff(t) of ``name`` (A2, ...) on an orbit (``tqtdi dt A2 --orbit FILE``): a :class:`LinearDeltaT`.

    >>> from tdialgebra.evaluation.compile import SinusoidalArms
    >>> s = linear_delta_t_series("A2", SinusoidalArms.tianqin_like(), cadence=3600.0, years=1 / 365.25)
    >>> s.t.size, bool(np.all(s.dt >= 0)), sorted(s.parts)
    (24, True, ['X16-1', 'Z16-1'])
    """
    from tdialgebra.workflows.deltat import _times, as_provider

    entry = linear_entry_named(name)
    provider = as_provider(orbit, exact=exact)
    t = _times(provider, cadence, years)
    compiled = LinearCompiled(entry)
    parts = compiled.part_series(provider, t)
    dt = effective_delta_t([(c["weight"], c["start"], parts[c["name"]]) for c in compiled.components])
    return LinearDeltaT(name, compiled, t, float(cadence), dt, parts, getattr(provider, "error_bound", None))


# --------------------------------------------------------------------------------------------------
# lost links


def entry_links(entry):
    """The links a catalog entry (loop or linear combination) uses."""
    if entry.get("loop") is not None:
        return Loop.parse(entry["loop"]).links_used
    if entry.get("links_used"):
        return tuple(entry["links_used"])
    return LINKS


def refuse_lost(entry, data=None, available=None):
    """InputError if ``entry`` uses a link that is lost: flagged by the data file (``data.lost_links``) or
    missing from ``available``; the message names the best surviving entry. Returns the lost links (a tuple)."""
    lost = set(getattr(data, "lost_links", ()) or ())
    if available is not None:
        lost.update(missing_links(check_available(available)))
    lost = tuple(link for link in LINKS if link in lost)
    needs = [link for link in entry_links(entry) if link in lost]
    if needs:
        from tdialgebra.workflows.catalogs import best_surviving

        left = tuple(link for link in LINKS if link not in lost)
        best = best_surviving(left) if left else None
        where = f" (flagged in {data.path!r})" if set(needs) & set(getattr(data, "lost_links", ()) or ()) else ""
        hint = (f"; the best surviving combination is {best['name']} (smallest S_h at 10 mHz among the "
                f"second-generation entries that need none of them: tqtdi catalog rank --without "
                f"{','.join(lost)})" if best else "; no catalogued second-generation combination survives")
        raise InputError(f"{entry['name']} uses link(s) {', '.join(needs)}, lost{where}: "
                         f"{describe(left) if left else 'no link left'}{hint}")
    return lost


# --------------------------------------------------------------------------------------------------
# a linear combination on data


class LinearTdiJob:
    """``sum_j w_j loop_j`` on one open measurement file (``tqtdi tdi A2 --data FILE``): one
    :class:`~tdialgebra.workflows.timedomain.TdiJob` per part (``part_job``: that class, passed in by
    :func:`tdialgebra.workflows.timedomain.tdi_job`, which imports this module), their outputs summed chunk by chunk
    with the weights; valid where every part is (NaN elsewhere). The same interface as ``TdiJob``."""

    def __init__(self, combination, data, part_job, orbit=None, order=31, clock=None, distributed=False,
                 available=None):
        if distributed:
            raise InputError("--workers/--scheduler with a linear combination (A2, E2, T2, ...): not supported; "
                             "run without them (or process X16-1, Y16-1, Z16-1 and combine)")
        self.entry = combination if isinstance(combination, dict) else linear_entry_named(combination)
        refuse_lost(self.entry, data, available)
        self.data, self.orbit, self.order = data, orbit, order
        self.weights = [c["weight"] for c in _parts(self.entry)]
        self.jobs = [part_job({"name": c["name"], "loop": c["loop"], "anchor": c["anchor"]}, data, orbit=orbit,
                            order=order, clock=clock) for c in _parts(self.entry)]
        self.compiled = LinearCompiled(self.entry)
        self.provider = self.jobs[0].provider
        self.axis = self.jobs[0].axis
        lo = max(j.valid[0] for j in self.jobs)
        hi = min(j.valid[1] for j in self.jobs)
        self.valid = (lo, max(lo, hi))

    def _part_chunk(self, job, i0, i1):
        if job.pipe is not None:
            return job.pipe.chunk(i0, i1)[0]
        proc = job.proc
        w0, w1 = proc.window(i0, i1)
        return proc.chunk(self.data.read(w0, w1, proc.links), w0, i0, i1)

    def chunk(self, i0, i1):
        """Output samples [i0, i1) [fractional frequency], NaN outside :attr:`valid`."""
        out = np.zeros(i1 - i0)
        for w, job in zip(self.weights, self.jobs):
            out += w * self._part_chunk(job, i0, i1)
        lo, hi = self.valid
        idx = np.arange(i0, i1)
        out[(idx < lo) | (idx >= hi)] = np.nan
        return out

    def attrs(self):
        data = self.data
        return {"name": str(self.entry["name"]), "combination": json.dumps({c["name"]: c["weight"] for c in
                                                                            _parts(self.entry)}),
                "order": self.order, "doppler": self.jobs[0].doppler, "valid_lo": int(self.valid[0]),
                "valid_hi": int(self.valid[1]), "t0": data.t0, "fs": data.fs, "model": data.model,
                "data_file": str(data.path), "units": "fractional frequency", **self.axis, **self.gap_attrs()}

    def gap_attrs(self):
        """How far a gap reaches (issue 26): the largest of the parts' (``TdiJob.gap_attrs``)."""
        parts = [job.gap_attrs() for job in self.jobs]
        out = {key: max(p[key] for p in parts) for key in ("span_s", "span_light_times", "gap_widening_s")}
        out.update({k: val for k, val in parts[0].items() if k not in out})
        return out

    def run(self, write, chunk=1 << 18, progress=None, executor=None):
        """Stream the output into ``write(i0, values)`` in order (``executor`` is not supported: None)."""
        if executor is not None:
            raise InputError("a linear combination runs in one process (no executor)")
        n = self.data.n
        for i0 in range(0, n, int(chunk)):
            i1 = min(i0 + int(chunk), n)
            write(i0, self.chunk(i0, i1))
            if progress is not None:
                progress.update(i1 - i0)

    def write(self, output, chunk=1 << 18, progress=None, executor=None, on_chunk=None):
        """Write the output to a TDI file (atomic); returns :meth:`summary`."""
        from tdialgebra.io.hdf5 import write_job

        write_job(self, output, chunk, progress, executor, on_chunk)
        return self.summary(output)

    def summary(self, output):
        data, (lo, hi) = self.data, self.valid
        return {"name": self.entry["name"], "combination": {c["name"]: c["weight"] for c in _parts(self.entry)},
                "samples": data.n, "valid": [lo, hi], "valid_s": [data.t0 + lo / data.fs, data.t0 + hi / data.fs],
                "output": str(output), **self.axis, **self.gap_attrs(), **getattr(self, "stats", {})}
