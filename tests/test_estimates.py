"""Size and time estimates before long work (issue 27): ``simulate --fs 1000`` for a day (4.15 GB) and
``gw-response`` with thousands of sources are refused at once with the estimate and the option that allows them;
smaller outputs are announced; an output larger than the free disk is refused; ``enumerate`` on long loops says
its estimate, a line per level, and that it is still counting."""

import json
import re
import time

import numpy as np
import pytest
from _cli import run_cli
from _synthetic import DAY, circular

_run = run_cli


@pytest.fixture(scope="module")
def cheb(tmp_path_factory):
    from orbits.chebyshev import ChebyshevOrbit

    d = tmp_path_factory.mktemp("estimates")
    ChebyshevOrbit.fit(circular(np.arange(0.0, 3 * DAY + 1, 3600.0))).save(d / "cheb.npz")
    return d


def test_simulate_a_day_at_1000_hz_refused_first(cheb):
    out = cheb / "huge.h5"
    t0 = time.perf_counter()
    code, err, _ = _run(["simulate", "--orbit", cheb / "cheb.npz", "--duration", "1d", "--fs", "1000", "-o", out])
    assert time.perf_counter() - t0 < 10.0
    assert code == 2 and "about 4.15 GB" in err and "--allow-large" in err, err  # 6 x 86.4e6 x 8 bytes
    assert not out.exists()


def test_simulate_size_announced_and_true(cheb, monkeypatch):
    from tdialgebra.cli import estimates

    monkeypatch.setattr(estimates, "ANNOUNCE_BYTES", 1e4)
    out = cheb / "small.h5"
    code, err, _ = _run(["simulate", "--orbit", cheb / "cheb.npz", "--duration", "10m", "--fs", "1", "-o", out,
                         "--no-progress"])
    assert code == 0 and "writing about 0.0288 MB" in err, err
    assert abs(out.stat().st_size - 48 * 600) < 0.2 * 48 * 600 + 50_000  # the estimate against the file


def test_output_beyond_free_disk_refused(cheb, monkeypatch):
    import collections
    import shutil

    usage = collections.namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(10**9, 10**9, 1000))
    code, err, _ = _run(["simulate", "--orbit", cheb / "cheb.npz", "--duration", "10m", "--fs", "1", "-o",
                         cheb / "nospace.h5", "--allow-large"])
    assert code == 2 and "free" in err and not (cheb / "nospace.h5").exists(), err


def test_gw_response_many_sources_refused_first(cheb):
    sources = [{"type": "galactic_binary", "name": f"b{i}", "frequency": {"value": 1e-2, "unit": "Hz"},
                "amplitude": 1e-23, "ecliptic_latitude": {"value": 10, "unit": "deg"},
                "ecliptic_longitude": {"value": 20, "unit": "deg"}, "inclination": {"value": 30, "unit": "deg"},
                "polarisation": {"value": 10, "unit": "deg"}, "phase": {"value": 0, "unit": "deg"}} for i in range(3000)]
    path = cheb / "many.json"
    path.write_text(json.dumps(sources))
    code, err, _ = _run(["gw-response", path, "--orbit", cheb / "cheb.npz", "--duration", "10m", "--fs", "0.1",
                         "-o", cheb / "g.h5"])
    assert code == 2 and "would take about" in err and "--allow-long" in err, err
    assert not (cheb / "g.h5").exists()


def test_gw_estimate_matches_a_small_run(cheb):
    """The estimate of 100 sources on 600 samples against the run itself: within a factor of 10 (the rate is a
    benchmark on a loaded machine; the check is that the estimate is not off by orders of magnitude)."""
    from tdialgebra.cli.gw import estimate_seconds

    sources = [{"type": "galactic_binary", "name": f"b{i}", "frequency": {"value": 1e-3 * (1 + i / 100), "unit": "Hz"},
                "amplitude": 1e-23, "ecliptic_latitude": {"value": 10, "unit": "deg"},
                "ecliptic_longitude": {"value": 20, "unit": "deg"}, "inclination": {"value": 30, "unit": "deg"},
                "polarisation": {"value": 10, "unit": "deg"}, "phase": {"value": 0, "unit": "deg"}} for i in range(100)]
    path = cheb / "hundred.json"
    path.write_text(json.dumps(sources))
    t0 = time.perf_counter()
    code, err, _ = _run(["gw-response", path, "--orbit", cheb / "cheb.npz", "--duration", "10m", "--fs", "1",
                         "-o", cheb / "g100.h5", "--no-progress"])
    took = time.perf_counter() - t0
    assert code == 0, err
    est = estimate_seconds(100, 600)
    assert est / 10 < took < est * 10 + 5.0, (est, took)


def test_enumerate_says_what_it_does(monkeypatch):
    from tdialgebra.cli import catalog

    monkeypatch.setattr(catalog, "ENUMERATE_NOTE_LINKS", 8)
    monkeypatch.setattr(catalog, "HEARTBEAT_S", 1e-3)
    count = catalog.count_loops

    def slow_count(*args):  # the counts are cached once made: each level lasts 50 heartbeats whatever ran before
        time.sleep(0.05)
        return count(*args)

    monkeypatch.setattr(catalog, "count_loops", slow_count)
    code, err, out = _run(["enumerate", "--links", "14"])
    assert code == 0
    lines = err.strip().splitlines()
    assert lines[0].startswith("tqtdi enumerate: 14 links at 5 level(s): about") and "measured" in lines[0]
    assert sum(bool(re.fullmatch(r"tqtdi enumerate: 14 links, \w+: \d+ loops \(\d+ s so far\)", line))
               for line in lines) == 5  # a line per level
    assert any("still counting 14 links at" in line for line in lines)
    assert catalog.count_loops(14)["Ldot3"] == int(out.splitlines()[-1].split()[4])
