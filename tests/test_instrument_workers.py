"""``tqtdi tdi --workers N`` on full-measurement files (issue 25 item 5): chunk tasks that read their own windows.

Truth: the one-process pipeline (:class:`tdialgebra.io.lisainstrument.Pipeline`, every dataset read whole) on
the same file. ``tqtdi tdi`` runs :class:`tdialgebra.io.instrumentchunks.InstrumentPlan`'s chunk tasks, in
this process or on 2 Dask workers (threads of this process for CI speed); both must give its bytes: on LISA Instrument's
default configuration (six lasers, locking N1-12, ranging noise so the delays are evaluated at every sample,
clocks with offsets and drifts, the sideband clock correction) for X16-1 with and without the correction and for
alpha (advancements: its fixed-point iteration is chunk-wide, so the tasks keep the one-process chunks), and on a
laser-only run processed with the orbit file's light times. Bounded memory: a task reads only its window of
every dataset (at most ``chunk + 2 halo`` samples) and at most ``MAX_PAGES`` pages of mprs per link, also when the
halo probe spans the whole file. 10 min at 4 Hz from LISA Instrument 2.3 (most of the time).
"""

import logging
import warnings

import numpy as np
import pytest
from _interop import write_flexing_orbit

from tdialgebra.cli import main
from tdialgebra.io.hdf5 import read_tdi

pytest.importorskip("lisainstrument")
pytest.importorskip("dask.distributed")
pytestmark = pytest.mark.slow

FS = 4.0
N = 2400  # 10 min
CHUNK = 500  # not a divisor of N: a short last chunk


@pytest.fixture(autouse=True)
def _quiet():
    logging.getLogger("lisainstrument").setLevel(logging.ERROR)


def _simulate(orbit, out, seed, laser_only=False):
    from lisainstrument import Instrument

    ins = Instrument(size=N, dt=1 / FS, orbits=str(orbit), orbit_dataset="tcb/ltt", seed=seed, lock="N1-12",
                     delay_isc_min=0.5, delay_isc_max=0.7)
    if laser_only:
        ins.disable_all_noises(excluding="laser")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ins.export_hdf5(str(out), overwrite=True)
    return out


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("workers")
    orbit = write_flexing_orbit(d / "tianqin_flex.h5", hours=1.0)
    return orbit, _simulate(orbit, d / "default.h5", 9), _simulate(orbit, d / "laser.h5", 4, laser_only=True)


def _tdi(data, out, name, extra=()):
    assert main(["tdi", name, "--data", str(data), "-o", str(out), "--no-progress", "--chunk", str(CHUNK),
                 *extra]) == 0
    return read_tdi(out)


def _whole(data, name, clock=None, orbit=None):
    """The one-process truth: :class:`tdialgebra.io.lisainstrument.Pipeline` (every dataset read whole) on the
    same chunks, and its attributes."""
    from tdialgebra.evaluation.compile import compile_loop
    from tdialgebra.io.lisainstrument import Pipeline, read_measurements
    from tdialgebra.workflows.deltat import combination_entry

    m = read_measurements(data)
    entry = combination_entry(name)
    provider, described = m.delays(orbit=orbit)
    pipe = Pipeline(m, compile_loop(entry["loop"], anchor=entry.get("anchor")), provider, described, clock=clock)
    parts = []
    pipe.run(write=lambda i0, v: parts.append(v), chunk=CHUNK)
    return np.concatenate(parts), pipe.attrs


@pytest.mark.parametrize("name, extra", [("X16-1", ()), ("X16-1", ("--no-clock-correction",)), ("alpha", ())])
def test_two_workers_give_the_bytes_of_one_process(files, tmp_path, name, extra):
    _, default, _ = files
    whole, whole_attrs = _whole(default, name, clock=False if extra else None)
    one, one_attrs = _tdi(default, tmp_path / "one.h5", name, extra)
    two, two_attrs = _tdi(default, tmp_path / "two.h5", name, (*extra, "--scheduler", "threads", "--workers", "2"))
    assert whole.tobytes() == one.tobytes() == two.tobytes()
    assert one_attrs == two_attrs and {k: one_attrs[k] for k in whole_attrs} == whole_attrs
    lo, hi = one_attrs["valid_lo"], one_attrs["valid_hi"]
    assert hi - lo > N // 2 and np.all(np.isfinite(one[lo:hi]))  # not vacuous: a real output
    assert ("--no-clock-correction" in extra) == (one_attrs["clock_correction"] == "none")


def test_orbit_delays_and_one_laser_per_satellite(files, tmp_path):
    """A laser-only run (one laser per satellite in effect: y = sci / central_freq) with the orbit's light times."""
    orbit, _, laser = files
    extra = ("--orbit", str(orbit))
    whole, _ = _whole(laser, "X16-1", orbit=str(orbit))
    one, one_attrs = _tdi(laser, tmp_path / "one.h5", "X16-1", extra)
    two, two_attrs = _tdi(laser, tmp_path / "two.h5", "X16-1", (*extra, "--scheduler", "threads", "--workers", "2"))
    assert whole.tobytes() == one.tobytes() == two.tobytes() and one_attrs == two_attrs
    assert one_attrs["delay_source"] == "orbit" and one_attrs["intermediary"].startswith("none")


def test_a_task_reads_only_its_window(files, monkeypatch):
    """Memory bounded by the chunk: every read of a task is its window, and the mprs pages held stay at most
    MAX_PAGES per link (here 4 pages of 64 samples, so the halo probe over the whole file is cut into
    groups), with the output still the one-process bytes."""
    from tdialgebra.io import instrumentchunks as ic
    from tdialgebra.workflows.timedomain import TdiJob, open_measurements

    _, default, _ = files
    monkeypatch.setattr(ic, "PAGE", 64)
    monkeypatch.setattr(ic, "MAX_PAGES", 4)
    reads, held = [], []
    series = ic.WindowReader.series

    def spy(self, key, a, b):
        reads.append(b - a)
        return series(self, key, a, b)

    monkeypatch.setattr(ic.WindowReader, "series", spy)
    fill = ic.FileDelays._fill

    def count(self, link, pages):
        fill(self, link, pages)
        held.append(int(self._have[link].sum()))

    monkeypatch.setattr(ic.FileDelays, "_fill", count)
    whole, _ = _whole(default, "X16-1")
    with open_measurements(default) as data:
        job = TdiJob("X16-1", data)
        reads.clear()
        out = []
        job.run(lambda i0, v: out.append(v), chunk=CHUNK)
    assert whole.tobytes() == np.concatenate(out).tobytes()
    plan = job.plan
    halo = plan.proc.halo + plan.stage.halo
    assert reads and max(reads) <= CHUNK + 2 * halo < N // 2
    assert held and max(held) <= 4
