"""Hostile LISA Instrument metadata (issue 27): each field the toolkit reads, crafted wrong in a copy of a short real
LISA Instrument 2.3 run, is refused with one line naming the field and what is allowed (exit 2, never 70).

The run: laser noise only, 200 s at 4 Hz on the TianQin-like orbit of tests/_interop.py (TianQin's delay bounds,
default locking N1-12). The crafted copies change only ``metadata_json`` (tests/fuzz_corpus.py's ``craft``):
``dt`` 0.5 s on samples at 4 Hz (``fs`` 4, ``physics_dt`` 0.0625 s x 4 say 0.25 s), ``fs`` alone, a key twice,
``modulation_freqs`` as text, a list, 1e300 Hz or NaN, ``aafilter_group_delay`` 1e9 s or off the filter's own
(taps - 1) / (2 physics_fs), garbage ``aafilter_coeffs``, ``clock_*`` NaN, inf, text or lists.
"""

import contextlib
import io
import json
import logging
import re
import warnings

import pytest
from _interop import tianqin_like_orbit
from fuzz_corpus import craft

from orbits.base.errors import InputError
from tdialgebra.cli import main
from tdialgebra.io.lisainstrument import read_measurements

pytest.importorskip("lisainstrument")

SIZE, DT = 800, 0.25


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    from lisainstrument import Instrument

    from orbits.lighttime import LightTimes
    from tdialgebra.io.lisaorbits import write_lisaorbits

    d = tmp_path_factory.mktemp("hostile_md")
    orbit = tianqin_like_orbit(days=0.05)
    write_lisaorbits(d / "orbit.h5", orbit, dt=10.0, light_times=LightTimes(orbit))
    ins = Instrument(size=SIZE, dt=DT, orbits=str(d / "orbit.h5"), orbit_dataset="tcb/ltt", seed=7,
                     delay_isc_min=0.5, delay_isc_max=0.7)
    ins.disable_all_noises(excluding="laser")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # LISA Instrument's note on the default frequency plan
        logging.getLogger("lisainstrument").setLevel(logging.ERROR)
        ins.export_hdf5(str(d / "m.h5"), overwrite=True)
    return d, d / "m.h5"


def _with_metadata(run, name, edit=None, text=None):
    """A copy of the run whose metadata_json is ``edit(md)`` (a dict edited in place) or the raw ``text(raw)``."""
    d, src = run

    def change(f):
        raw = f.attrs["metadata_json"]
        raw = raw.decode() if isinstance(raw, bytes) else str(raw)
        if text is not None:
            f.attrs["metadata_json"] = text(raw)
        else:
            md = json.loads(raw)
            edit(md)
            f.attrs["metadata_json"] = json.dumps(md)
    return craft(src, d / f"{name}.h5", change)


def _set(**changes):
    def edit(md):
        md.update(changes)
    return edit


def _sub(key, first, value):
    """A raw-text edit: in object ``key``, the value of its first member ``first`` becomes ``value`` (JSON text
    such as NaN that json.dumps would not write); asserts that it matched."""
    def text(raw):
        out, n = re.subn(rf'("{key}": \{{\s*"{first}": )[^,}}\s]+', rf"\g<1>{value}", raw, count=1)
        assert n == 1, key
        return out
    return text


def _cli(argv):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main([str(a) for a in argv])
    return code, err.getvalue()


HOSTILE = [
    # (name, edit, text, what the message must name)
    ("dt_half_rate", _set(dt=0.5), None, r"fs = 4\.0.*allowed: 2\.0 \(1/dt"),
    ("dt_all_but_physics", _set(dt=0.5, fs=2.0, duration=400.0), None, r"physics_dt"),
    ("fs_off", _set(fs=3.0), None, r"metadata_json fs = 3\.0; allowed: 4\.0"),
    ("duration_off", _set(duration=1e6), None, r"duration"),
    ("dt_twice", None, lambda raw: raw[:-1] + ', "dt": 0.5}', r"key 'dt' twice"),
    ("nested_twice", None, _sub("clock_asds", "1", '0.0, "1": 0.0'), r"key '1' twice"),
    ("modulation_text", _set(modulation_freqs="2.4e9"), None, r"modulation_freqs = '2\.4e9'; allowed: an object"),
    ("modulation_list", _set(modulation_freqs=[2.4e9] * 6), None, r"modulation_freqs = \[.*allowed: an object"),
    ("modulation_huge", lambda md: md["modulation_freqs"].update({"12": 1e300}), None,
     r"modulation_freqs\['12'\] = 1e\+300; allowed: .*\[1e\+06, 1e\+11\] Hz"),
    ("modulation_nan", None, _sub("modulation_freqs", "12", "NaN"), r"modulation_freqs\['12'\] = nan"),
    ("modulation_missing_mosa", lambda md: md["modulation_freqs"].pop("21"), None, r"modulation_freqs"),
    ("group_delay_1e9", _set(aafilter_group_delay=1e9), None, r"aafilter_group_delay = 1000000000\.0; allowed"),
    ("group_delay_off_filter", _set(aafilter_group_delay=4.0), None, r"aafilter_group_delay = 4\.0; allowed: 4\.5 s"),
    ("group_delay_text", _set(aafilter_group_delay="4.5"), None, r"aafilter_group_delay = '4\.5'"),
    ("group_delay_without_filter", _set(aafilter_coeffs=None), None, r"aafilter_coeffs is null"),
    ("coeffs_text", _set(aafilter_coeffs="x" * 145), None, r"aafilter_coeffs = 'xxx"),
    ("coeffs_strings", lambda md: md.update(aafilter_coeffs=[str(c) for c in md["aafilter_coeffs"]]), None,
     r"aafilter_coeffs\[0\]"),
    ("coeffs_asymmetric", lambda md: md["aafilter_coeffs"].__setitem__(3, 0.5), None, r"symmetric"),
    ("coeffs_unnormalised", lambda md: md.update(aafilter_coeffs=[2 * c for c in md["aafilter_coeffs"]]), None,
     r"summing to 1"),
    ("coeffs_empty", _set(aafilter_coeffs=[]), None, r"aafilter_coeffs = \[\]"),
    ("clock_nan", None, _sub("clock_offsets", "1", "NaN"), r"clock_offsets\['1'\] = nan"),
    ("clock_inf", None, _sub("clock_freqoffsets", "1", "Infinity"), r"clock_freqoffsets\['1'\] = inf"),
    ("clock_text", _set(clock_asds="6e-14"), None, r"clock_asds = '6e-14'"),
    ("clock_list", _set(clock_freqlindrifts=[0.0, 0.0, 0.0]), None, r"clock_freqlindrifts = \[0\.0"),
    ("clock_bool", lambda md: md["clock_freqquaddrifts"].update({"2": True}), None, r"clock_freqquaddrifts\['2'\]"),
    ("clock_huge", lambda md: md["clock_freqoffsets"].update({"3": 0.5}), None, r"clock_freqoffsets\['3'\] = 0\.5"),
    ("ranging_text", _set(ranging_asds="on"), None, r"ranging_asds"),
    ("orbit_dataset_other", _set(orbit_dataset="tcb/x"), None, r"orbit_dataset = 'tcb/x'; allowed: one of"),
    ("orbit_file_number", _set(orbit_file=5), None, r"orbit_file = 5"),
    ("prn_negative", _set(prn_ambiguity=-1.0), None, r"prn_ambiguity"),
    ("laser_shape_list", _set(laser_shape=["white"]), None, r"laser_shape = \['white'\]; allowed: text or null"),
]


def test_the_pristine_run_is_read(run):
    """The real run passes every check: 4 Hz, the 4.5 s group delay of its 145-tap filter, LISA's modulation
    frequencies, clocks at TPS."""
    m = read_measurements(run[1])
    assert (m.fs, m.group_delay, m.clocks) == (4.0, 4.5, False)
    assert m.checked["modulation_freqs"]["12"] == 2.4e9


@pytest.mark.parametrize("name,edit,text,match", HOSTILE, ids=[h[0] for h in HOSTILE])
def test_hostile_metadata_refused(run, name, edit, text, match):
    """Each crafted copy: InputError naming the field and what is allowed (before: processed at 2 Hz, the last
    key silently winning, exit 70, the clock correction silently vanishing, a 31.7-year axis shift)."""
    path = _with_metadata(run, name, edit, text)
    with pytest.raises(InputError, match=match):
        read_measurements(path)


@pytest.mark.parametrize("name", ["dt_half_rate", "modulation_text", "modulation_list", "clock_list"])
def test_hostile_metadata_cli_exit_2(run, tmp_path, name):
    """``tqtdi tdi`` on them: exit 2 with one line, never 70, no output written."""
    case = next(h for h in HOSTILE if h[0] == name)
    path = run[0] / f"{name}.h5"
    if not path.exists():
        _with_metadata(run, name, case[1], case[2])
    out = tmp_path / "t.h5"
    code, err = _cli(["tdi", "X", "--data", path, "-o", out])
    assert code == 2 and len(err.strip().splitlines()) == 1 and "metadata_json" in err, err
    assert not out.exists()


def test_consistent_edits_are_accepted(run):
    """Fields agreeing with each other pass: the group delay given only by the coefficients (no
    aafilter_group_delay), and a file with neither (no filter: no delay)."""
    a = _with_metadata(run, "gd_from_coeffs", lambda md: md.pop("aafilter_group_delay"))
    assert read_measurements(a).group_delay == 4.5
    b = _with_metadata(run, "no_filter", lambda md: (md.pop("aafilter_group_delay"), md.pop("aafilter_coeffs")))
    assert read_measurements(b).group_delay == 0.0


def test_tdi_time_attributes(run, tmp_path):
    """``tqtdi tdi`` on the run: ``t0`` the stamp, ``axis_t0`` = t0 - 4.5 s the time sample 0 represents,
    ``valid_s`` on that axis (``valid_stamps_s`` on the stamps), every time attribute described in
    ``time_attributes``; a run whose clocks deviate has ``time_frame`` SCET beside ``clock_time`` True."""
    from tdialgebra.io.hdf5 import read_tdi
    from tdialgebra.workflows.timedomain import apply_to_file

    out = tmp_path / "x.h5"
    summary = apply_to_file("X16-1", run[1], out)
    _, attrs = read_tdi(out)
    lo, hi = summary["valid"]
    assert attrs["t0"] == 85.0 and attrs["axis_t0"] == 80.5 and attrs["time_frame"] == "TCB"
    assert summary["valid_s"] == [80.5 + lo / 4.0, 80.5 + hi / 4.0]
    assert summary["valid_stamps_s"] == [85.0 + lo / 4.0, 85.0 + hi / 4.0]
    for name in ("t0", "axis_t0", "valid_lo", "time_frame", "orbit_time_frame", "clock_time"):
        assert f"{name}" in attrs["time_attributes"]
    clocked = _with_metadata(run, "clocked", lambda md: md["clock_freqoffsets"].update({"1": 5e-8}))
    m = read_measurements(clocked)
    assert (m.time_frame, m.orbit_time_frame, m.clocks) == ("SCET", "TCB", True)
    assert m.axis_attrs({})["time_frame"] == "SCET" and "SCET" in m.axis_attrs({})["time_attributes"]
