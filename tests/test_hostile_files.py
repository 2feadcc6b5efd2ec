"""Issue 19: hostile data and orbit files, resource bounds, interrupts and failed writes.

Crafted files (small, generated here with h5py by ``tests/fuzz_corpus.py``) of every class of the issue and
more: our measurement files, lisaorbits orbit files and LISA Instrument files with wrong types, shapes, kinds,
non-finite or absurd values, bad or huge attributes, links that leave the file, external and virtual storage,
duplicated or missing links. Each one is refused in one line naming the file (exit 2), or, where the change
cannot matter (a soft link inside the file, a bad sample on a link the combination does not read, an
unknown attribute), gives exactly the pristine file's result.
"""

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from fuzz_corpus import (
    cli_limit_cases,
    hostile_instrument_files,
    hostile_lisaorbits_files,
    hostile_measurement_files,
    make_fixtures,
    make_instrument_file,
    run,
    special_files,
    tally,
)

from orbits.base.errors import InputError
from tdialgebra.cli import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Fixtures, a 2 h measurement file, its TDI output, a lisaorbits export and a LISA Instrument file."""
    folder = tmp_path_factory.mktemp("hostile")
    fx = make_fixtures(folder / "fixtures")
    fix = Path(fx["cheb"]).parent
    sim, lo, li = fix / "sim.h5", fix / "lo.h5", fix / "li.h5"
    assert run(["simulate", "--orbit", fx["cheb"], "--duration", "2h", "--fs", "0.5", "-o", str(sim)])[0] == 0
    assert run(["orbit", "export", fx["cheb"], "--dt", "600", "-o", str(lo)])[0] == 0
    make_instrument_file(sim, li)
    return {"folder": folder, "fx": fx, "sim": str(sim), "lo": str(lo), "li": str(li)}


def _outcome(argv):
    code, out, err, tb = run([str(a) for a in argv])
    assert tb is None and "Traceback" not in err, (argv, tb or err)
    return code, out, err


#: The links X16-1 reads (its loop ->3'322'[22'3'3 <-2'233']33'2'2): bad samples elsewhere cannot change it.
X16_LINKS = ("2", "3", "2'", "3'")


def _read_measurements(path):
    from tdialgebra.io.hdf5 import MeasurementFile

    with MeasurementFile(path) as f:
        y = f.read(0, f.n, X16_LINKS)
        arms = f.stored_arms()
        t = np.linspace(f.t0, f.t0 + (f.n - 1) / f.fs, 50)
        return y, {link: arms.L(link, t) for link in ("1", "2", "3", "1'", "2'", "3'")}, f.model


def _read_lisaorbits(path):
    from tdialgebra.io.lisaorbits import load_lisaorbits

    arms = load_lisaorbits(path)
    return {link: arms.samples(link) for link in arms.links}, arms.span


def _read_instrument(path):
    from tdialgebra.io.lisainstrument import read_measurements

    m = read_measurements(path)
    return m.one_way(), m.t0, m.fs


def _same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b, equal_nan=True)
    return a == b


def _check_class(cases, reader, pristine):
    """Every crafted file refused with an InputError of one line naming the file, or read exactly as the
    pristine file; returns (refused, same, {label: message})."""
    ref = reader(pristine)
    refused = same = 0
    messages = {}
    for label, path, expect in cases:
        try:
            got = reader(path)
        except InputError as exc:
            text = str(exc)
            assert expect != "same", (label, text)
            assert "\n" not in text and Path(path).name in text, (label, text)
            messages[label] = text
            refused += 1
            continue
        assert expect != "refuse", f"{label}: accepted"
        if expect == "same":
            assert _same(got, ref), label
            same += 1
    return refused, same, messages


def _through_the_cli(cases, argv_of, labels):
    """The command line on a sample of the crafted files: one line ``tqtdi: error: ...``, exit 2."""
    for label, path, expect in cases:
        if label in labels:
            code, out, err = _outcome(argv_of(path))
            assert code == 2 and err.count("\n") == 1 and err.startswith("tqtdi: error: "), (label, code, err)
            assert Path(path).name in err, (label, err)


@pytest.mark.timeout(300)
def test_hostile_measurement_files(files):
    cases = hostile_measurement_files(files["sim"], files["folder"] / "m")
    refused, same, m = _check_class(cases, _read_measurements, files["sim"])
    assert refused > 100 and same >= 5
    assert "attribute model = 'garbage'; allowed: 'paper' or 'physical'" in m["attr_model_0"]
    assert "attribute fs = 1e+300; allowed: a number from 0.001 to 1000 [Hz]" in m["attr_fs_4"]
    assert "dataset 3[1800] = inf; allowed: finite values" in m["link3_inf"] and "or NaN (a missing sample)" in m["link3_inf"]
    assert "dataset 3[1800] = 1e+308" in m["link3_huge"]
    assert "complex" in m["link1_complex"] and "boolean" in m["link1_bool"]
    assert "light_times/L/1[0] = 0.0" in m["L1_zero"] and "light_times/L/1[0] = -0.5" in m["L1_negative"]
    assert "dataset light_times/L/1 type" in m["L1_string"]
    assert "external link" in m["link1_external_link"] and "stores its data in another file" in m["link1_external_storage"]
    assert "shape = (122,); allowed: (123,)" in m["L1_shorter"]
    assert "same object" in m["link_duplicate"]
    out = files["folder"] / "t.h5"
    _through_the_cli(cases, lambda p: ["tdi", "X16-1", "--data", p, "-o", out],
                     {"attr_model_0", "attr_fs_4", "link3_inf", "link1_complex", "L1_zero", "link1_external_link",
                      "t_short"})
    # a bad sample on a link X16-1 does not read, and a soft link inside the file: the pristine file's output
    ref = files["folder"] / "ref.h5"
    assert _outcome(["tdi", "X16-1", "--data", files["sim"], "-o", ref])[0] == 0
    import h5py

    for label, path, _ in cases:
        if label in ("link1_nan", "link_soft_inside"):
            assert _outcome(["tdi", "X16-1", "--data", path, "-o", out])[0] == 0
            with h5py.File(ref, "r") as a, h5py.File(out, "r") as b:
                assert np.array_equal(a["tdi"][()], b["tdi"][()], equal_nan=True), label


@pytest.mark.timeout(300)
def test_hostile_lisaorbits_files(files):
    cases = hostile_lisaorbits_files(files["lo"], files["folder"] / "o")
    refused, same, o = _check_class(cases, _read_lisaorbits, files["lo"])
    assert refused > 60 and same >= 3
    for k in (0, 1, 2):  # "garbage", "", "1.0"
        assert "attribute version = " in o[f"attr_version_{k}"] and "2.x or 3.x" in o[f"attr_version_{k}"]
    assert "attribute size = '432'" in o["attr_size_0"] and "attribute t0 = nan" in o["attr_t0_1"]
    assert "UTF-8" in o["attr_version_bad_utf8"] and "UTF-8" in o["attr_version_7"]
    assert "tcb/ltt[0, 0] = 0.0" in o["ltt_zero"] and "tcb/ltt[0, 0] = -0.5" in o["ltt_negative"]
    assert "external link" in o["ltt_external_link"] and "tcb/ltt type" in o["ltt_string"]
    _through_the_cli(cases, lambda p: ["dt", "alpha", "--orbit", p, "--cadence", "3600"],
                     {"attr_version_0", "attr_dt_0", "ltt_zero", "ltt_external_link", "attr_size_0"})


@pytest.mark.timeout(300)
def test_hostile_instrument_files(files):
    cases = hostile_instrument_files(files["li"], files["folder"] / "i")
    refused, same, i = _check_class(cases, _read_instrument, files["li"])
    assert refused > 60 and same >= 1
    assert "metadata_json is not valid JSON" in i["md_not_json"] and "UTF-8" in i["md_not_utf8"]
    assert "metadata_json dt = 0; allowed:" in i["md_dt_0"]
    assert "metadata_json central_freq = 0; allowed:" in i["md_central_freq_0"]
    assert "lacks the datasets of MOSA(s) 31" in i["sci_missing_mosa"]
    out = files["folder"] / "t.h5"
    _through_the_cli(cases, lambda p: ["tdi", "X16-1", "--data", p, "--orbit", files["fx"]["cheb"], "-o", out],
                     {"md_not_json", "md_dt_0", "md_central_freq_0", "sci_missing_mosa", "sci12_inf"})


def _open_any(path):
    from tdialgebra.workflows.timedomain import open_measurements

    with open_measurements(path) as f:
        return f.read(0, f.n, X16_LINKS), f.t0, f.fs, f.model


def _orbit(path):
    from tdialgebra.io.orbitfile import load_provider

    arms = load_provider(path)
    return {link: arms.samples(link) for link in arms.links}, arms.span


@pytest.mark.timeout(300)
def test_hostile_special_files(files):
    """FIFOs and devices (which would block a read forever), folders, empty, text, truncated and bit-flipped
    files, a sparse file declaring 1e9 samples (kB on disk, hours of fill values), external groups: refused in
    one line naming the file; big-endian samples are valid and read exactly as the pristine file."""
    import random

    cases = special_files(files["sim"], files["lo"], files["li"], files["folder"] / "special", random.Random(19))
    readers = {"data": _open_any, "orbit": _orbit}
    refs = {"data": _open_any(files["sim"]), "orbit": _orbit(files["lo"])}
    refused = 0
    for label, reader, path, expect in cases:
        try:
            got = readers[reader](path)
        except InputError as exc:
            assert expect != "same" and "\n" not in str(exc), (label, str(exc))
            assert Path(path).name in str(exc) or label.endswith("_adir"), (label, str(exc))
            refused += 1
            continue
        assert expect != "refuse", f"{label}: accepted"
        if expect == "same":
            assert _same(got, refs[reader]), label
    assert refused >= 30
    code, out, err = _outcome(["tdi", "X16-1", "--data", files["folder"] / "special" / "fifo.h5", "-o",
                               files["folder"] / "t.h5"])
    assert code == 2 and "not a regular file" in err


def test_tdi_files_validated(files, tmp_path):
    """read_tdi: a TDI file is validated like the others (its only reader is the API)."""
    import shutil

    import h5py

    from tdialgebra.io.hdf5 import read_tdi

    good = tmp_path / "t.h5"
    assert _outcome(["tdi", "X16-1", "--data", files["sim"], "-o", good])[0] == 0
    values, attrs = read_tdi(good)
    assert attrs["model"] == "paper" and values.shape == (3600,) and 0 < attrs["valid_lo"] < attrs["valid_hi"] < 3600
    for label, change, needle in (
            ("model", lambda f: f.attrs.__setitem__("model", "nonsense"), "attribute model"),
            ("fs", lambda f: f.attrs.__setitem__("fs", 1e300), "attribute fs"),
            ("valid", lambda f: f.attrs.__setitem__("valid_hi", 10**9), "attribute valid_hi"),
            ("nan", lambda f: f["tdi"].__setitem__(slice(100, 101), np.nan), r"dataset tdi\[100\] = nan"),
            ("complex", lambda f: (f.__delitem__("tdi"), f.create_dataset("tdi", data=np.zeros(3600, complex))),
             "complex"),
            ("external", lambda f: (f.__delitem__("tdi"), f.__setitem__("tdi", h5py.ExternalLink("/etc/x.h5", "/t"))),
             "external link")):
        bad = tmp_path / f"bad_{label}.h5"
        shutil.copyfile(good, bad)
        with h5py.File(bad, "r+") as f:
            change(f)
        with pytest.raises(InputError, match=needle):
            read_tdi(bad)


def test_cli_classes_and_bounds(files):
    """The command-line classes and resource bounds of the issue: refused in one line (the fuzz corpus' cases)."""
    cases = []
    out = files["folder"] / "cli_out"
    out.mkdir(exist_ok=True)
    (files["folder"] / "adir.npz").mkdir(exist_ok=True)
    cli_limit_cases(files["folder"], files["fx"], lambda cmd, argv, expect="refuse": cases.append(
        (cmd, [str(a) for a in argv], expect)), str(out))
    counts, failures = tally(cases, files["fx"], out)
    assert not failures, failures[:5]
    assert counts["refused"] > 150 and counts["correct"] >= 5


def test_bound_messages(files):
    from _synthetic import circular

    fx = files["fx"]
    rev = files["folder"] / "reversed_traj.npz"
    circular(np.arange(3 * 86400.0, -1.0, -3600.0), source="test").save(rev)
    _, _, err = _outcome(["simulate", "--orbit", fx["cheb"], "--duration", "1h", "--workers", "10000", "-o",
                          str(files["folder"] / "s.h5")])
    assert f"--workers 10000; allowed: 1 to {4 * (os.cpu_count() or 1)}" in err
    _, _, err = _outcome(["orbit", "campaign", "--sigma", "a=1 m", "--n", "100000000", "-o", "c.json"])
    assert "--n 100000000; allowed: 1 to 1,000,000" in err
    _, _, err = _outcome(["orbit", "metrics", str(rev)])
    assert "time runs backwards" in err
    _, _, err = _outcome(["catalog", "export", "--var-name", "1abc"])
    assert "--var-name '1abc'; allowed: an ASCII Python identifier" in err


def test_campaign_estimate_printed_before_a_large_run(monkeypatch, capsys, tmp_path):
    """A campaign above a minute of work says what it will take before starting (the measured 1.07 worker-s per
    member per 5 yr); the run itself is stopped at its first step here."""
    import orbits.campaign as campaign

    def stop(*args, **kwargs):
        raise InputError("stopped by the test")

    monkeypatch.setattr(campaign, "run_campaign", stop)
    code = main(["orbit", "campaign", "--sigma", "a=1 m", "--n", "1000", "--years", "5", "-o", str(tmp_path / "c.json"),
                 "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2
    assert "about 0.297 worker-hours" in err  # 1000 x 1.07 s = 1070 worker-s
    assert "report ~0.15 MB" in err


def test_interrupt_inside_a_compiled_kernel_is_130_and_143(monkeypatch, capsys):
    """numba reports a signal that arrived inside a kernel as SystemError(...returned a result with an exception
    set) raised during the KeyboardInterrupt: the front door still exits 130 (143 for SIGTERM)."""
    import tdialgebra.cli.check as check
    from tdialgebra.cli import Terminated

    for interrupt, status, line in ((KeyboardInterrupt(), 130, "tqtdi: interrupted"),
                                    (Terminated(), 143, "tqtdi: terminated")):
        def kernel(args, interrupt=interrupt):
            try:
                raise interrupt
            except KeyboardInterrupt:
                raise SystemError("CPUDispatcher(<function k>) returned a result with an exception set")  # noqa: B904

        monkeypatch.setattr(check, "run", kernel)
        assert main(["check", "->1 <-1"]) == status
        assert capsys.readouterr().err.strip() == line


def _spawn(code, *args, cwd=ROOT):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-c", code, *map(str, args)], cwd=cwd, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_for_output(folder, min_bytes=1, timeout=90.0):
    """Wait until a temporary output beside the target (orbits.base.atomic.TEMP_PREFIX) holds ``min_bytes``: the
    command is past its start-up (imports, a Dask cluster) and writes what its kernels compute. A fixed sleep
    instead interrupts a loaded machine's run while it is still starting, a different moment from the one
    under test."""
    from orbits.base.atomic import TEMP_PREFIX

    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if any(p.name.startswith(TEMP_PREFIX) and p.stat().st_size >= min_bytes for p in Path(folder).iterdir()
               if p.is_file()):
            return True
        time.sleep(0.05)
    return False


FILE_SIZE_LIMIT = """
import resource, signal, sys
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write then fails with EFBIG instead of killing the process
limit = int(sys.argv[1])
resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
from tdialgebra.cli import console
sys.argv = ["tqtdi"] + sys.argv[2:]
console()
"""


@pytest.mark.timeout(180)
@pytest.mark.parametrize("command", ["simulate", "export"])
def test_failed_write_is_one_line_with_path_and_errno_and_no_crash(files, tmp_path, command):
    """A file-size limit hit mid-save (HDF5 writer): one line naming the output and the errno, exit 2, the old
    file intact, no temporary file, no segmentation fault (h5py's handles are abandoned, not released)."""
    target = tmp_path / "out.h5"
    target.write_bytes(b"the old file")
    argv = (["simulate", "--orbit", files["fx"]["cheb"], "--duration", "3h", "--fs", "1", "--chunk", "4096"]
            if command == "simulate" else ["orbit", "export", files["fx"]["cheb"], "--dt", "60"])
    proc = _spawn(FILE_SIZE_LIMIT, 200_000, *argv, "-o", target)
    out, err = proc.communicate(timeout=170)
    assert proc.returncode == 2, (proc.returncode, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tqtdi: error: "), err
    assert str(target) in err and f"errno {errno.EFBIG} EFBIG" in err
    assert target.read_bytes() == b"the old file"
    assert [p.name for p in tmp_path.iterdir()] == ["out.h5"]


def test_disk_full_is_one_line_with_path_and_errno(files, tmp_path, monkeypatch, capsys):
    """ENOSPC from the operating system (monkeypatched into the npz writer) is one line naming the output."""
    import orbits.trajectory as trajectory

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(trajectory.np, "savez_compressed", full)
    target = tmp_path / "i.npz"
    code = main(["orbit", "integrate", "--years", "0.001", "--degree", "0", "--bodies", "none", "--no-progress",
                 "-o", str(target)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert str(target) in err and f"errno {errno.ENOSPC} ENOSPC" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.timeout(180)
@pytest.mark.parametrize("sig, status, line", [(signal.SIGINT, 130, "tqtdi: interrupted"),
                                               (signal.SIGTERM, 143, "tqtdi: terminated")])
def test_signal_during_simulate_and_tdi(files, tmp_path, sig, status, line):
    """Ctrl-C or SIGTERM while the compiled kernels run: one line and 130 / 143, the old output intact."""
    target = tmp_path / "s.h5"
    target.write_bytes(b"old")
    code = "import sys\nfrom tdialgebra.cli import console\nsys.argv = ['tqtdi'] + sys.argv[1:]\nconsole()\n"
    proc = _spawn(code, "simulate", "--orbit", files["fx"]["cheb"], "--duration", "2d", "--fs", "4", "-o", target)
    _wait_for_output(tmp_path)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert "Traceback" not in err
    if proc.returncode == 0:  # finished before the signal (a fast machine): nothing to check
        return
    assert proc.returncode == status and err.strip() == line, (proc.returncode, err)
    assert target.read_bytes() == b"old"


@pytest.mark.slow
@pytest.mark.timeout(240)
def test_ctrl_c_with_dask_workers_is_one_line(files, tmp_path):
    """Ctrl-C while a LocalCluster of 2 workers simulates: exactly one line and 130 (the cluster's complaints
    about the tasks it loses are silenced, no leaked-semaphore warning), no worker left running."""
    target = tmp_path / "s.h5"
    code = "import sys\nfrom tdialgebra.cli import console\nsys.argv = ['tqtdi'] + sys.argv[1:]\nconsole()\n"
    proc = _spawn(code, "simulate", "--orbit", files["fx"]["cheb"], "--duration", "2d", "--fs", "4", "--workers", "2",
                  "-o", target)
    assert _wait_for_output(tmp_path), "the cluster never started writing"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=200)
    if proc.returncode == 0:  # finished before the signal: nothing to check
        return
    assert proc.returncode == 130 and err.strip() == "tqtdi: interrupted", (proc.returncode, err)
    assert not target.exists() and [p.name for p in tmp_path.iterdir()] == []
