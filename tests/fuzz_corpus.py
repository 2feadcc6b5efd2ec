"""The malformed-input corpus of issue 10, shared by ``tests/test_fuzz_cli.py`` and ``benchmarks/fuzz_cli.py``.

:func:`make_fixtures` writes small valid inputs (a synthetic trajectory, its Chebyshev fit, elements, a PSO
checkpoint) into a folder; :func:`invocations` yields seeded ``(command, argv, expect)`` cases for every
subcommand: hostile numbers, corrupted npz and JSON files, bad output paths, random and mutated loop and y
strings, crafted coefficients. ``expect`` is ``"refuse"`` (must be a clean refusal), ``"ok"`` (must succeed
with a correct result), ``"same:REF"`` (must succeed with the pristine input's result, stored in REF) or
``"any"`` (either). Issue 19 adds crafted HDF5 files of every format (:func:`hostile_measurement_files`,
:func:`hostile_lisaorbits_files`, :func:`hostile_instrument_files`) and the resource bounds
(:func:`cli_limit_cases`). :func:`run` calls ``tdialgebra.cli.main`` in-process and
classifies the outcome; :func:`check_result` verifies a successful ``check --json`` against an independent
computation. Nothing here is a test by itself (the file name does not start with ``test_``).
"""

import contextlib
import hashlib
import io
import json
import random
import traceback
import zipfile
from pathlib import Path

import numpy as np
from _synthetic import circular

DAY = 86400.0
#: A file that a crafted coefficient would create if user text were ever evaluated.
MARKER = "fuzz-code-execution-marker"

HOSTILE_NUMBERS = ["0", "-1", "-0", "nan", "inf", "-inf", "1e-300", "1e300", "1e308", "1e30", "abc", "",
                   "0x10", "1e999", "-1e-300", " ", "9" * 400, "1,5", "--1"]
HOSTILE_INTEGERS = ["0", "-1", "1e30", "99999999999999999999", "nan", "abc", "", "1.5", "-99999999999"]


# ----------------------------------------------------------------------------------------------- fixtures

def _circular(t):
    return circular(t, source="fuzz")


def make_fixtures(folder):
    """Valid small inputs in ``folder``; returns a dict name -> path (str)."""
    from orbits import optimize as opt
    from orbits.chebyshev import ChebyshevOrbit

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    traj = _circular(np.arange(0.0, 3 * DAY + 1, 3600.0))
    paths = {"traj": folder / "traj.npz", "cheb": folder / "cheb.npz", "elements": folder / "elements.json",
             "checkpoint": folder / "ck.json", "old": folder / "old.npz", "old_json": folder / "old.json"}
    traj.save(paths["traj"])
    ChebyshevOrbit.fit(traj).save(paths["cheb"])
    paths["elements"].write_text(json.dumps({"satellites": [{"a_km": 1e5, "i_deg": 94.7, "e": 0.0}] * 3}))
    opt.pso(lambda X: np.sum(X ** 2, axis=1), [-1, -1], [1, 1], opt.PSOSettings(n_particles=3, n_iterations=2),
            checkpoint=paths["checkpoint"])
    paths["old"].write_bytes(b"old output, must survive")
    paths["old_json"].write_bytes(b'{"old": true}')
    (folder / "adir.npz").mkdir(exist_ok=True)
    return {k: str(v) for k, v in paths.items()}


# ------------------------------------------------------------------------------------------ corruptions

def corrupt_npz(src, folder, rng):
    """(name, path, expect) of damaged copies of the tagged npz ``src``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    raw = Path(src).read_bytes()
    out = []

    def put(name, data, expect="refuse"):
        p = folder / f"{name}.npz"
        p.write_bytes(data)
        out.append((name, str(p), expect))

    put("empty", b"")
    put("text", b"not an npz file at all\n")
    put("random", bytes(rng.getrandbits(8) for _ in range(2000)))
    put("utf16", "\ufeffgarbage".encode("utf-16"))
    for frac in (0.01, 0.1, 0.5, 0.9, 0.99):
        put(f"truncated{frac}", raw[: int(len(raw) * frac)])
    for k in range(3):
        b = bytearray(raw)
        for _ in range(8):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
        put(f"bitflip{k}", bytes(b), "any")
    with np.load(src, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}

    def save(name, changes, drop=(), expect="refuse"):
        a = {k: v for k, v in arrays.items() if k not in drop}
        a.update(changes)
        p = folder / f"{name}.npz"
        with open(p, "wb") as fh:
            np.savez(fh, **a)
        out.append((name, str(p), expect))

    save("notag", {}, drop=("format",))
    save("wrongtag", {"format": np.array("something-else-1")})
    save("nometa", {}, drop=("meta",))
    save("meta_not_json", {"meta": np.array("{not json")})
    save("meta_list", {"meta": np.array("[1, 2]")})
    save("meta_deep", {"meta": np.array("[" * 100_000 + "]" * 100_000)})
    for key, value in arrays.items():
        if key in ("format", "meta"):
            continue
        save(f"drop_{key}", {}, drop=(key,), expect="any" if key == "low" else "refuse")  # 'low' is optional
        if value.dtype.kind == "f" and value.size:
            bad = value.copy()
            bad.flat[bad.size // 2] = np.nan
            save(f"nan_{key}", {key: bad})
            bad = value.copy()
            bad.flat[0] = np.inf
            save(f"inf_{key}", {key: bad})
            save(f"shape_{key}", {key: value.ravel()[:-1]})
            save(f"scalar_{key}", {key: np.array(1.0)})
            save(f"text_{key}", {key: np.array(["a"] * 3)})
        if key in ("t", "boundaries"):
            save(f"reversed_{key}", {key: value[::-1].copy()}, expect="refuse" if key == "boundaries" else "any")
            save(f"constant_{key}", {key: np.zeros_like(value)})
    p = folder / "pickled.npz"
    with open(p, "wb") as fh:
        np.savez(fh, format=arrays["format"], meta=arrays["meta"], t=np.array([object(), 1], dtype=object))
    out.append(("pickled", str(p), "refuse"))
    p = folder / "zip_of_text.npz"
    with zipfile.ZipFile(p, "w") as z:
        z.writestr("format.npy", "hello")
    out.append(("zip_of_text", str(p), "refuse"))
    return out


def absurd_orbits(folder):
    """(name, trajectory path, chebyshev path, expect) of finite but physically absurd constellations."""
    from orbits.chebyshev import ChebyshevOrbit
    from orbits.trajectory import Trajectory

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    t = np.arange(0.0, 3 * DAY + 1, 3600.0)
    base = _circular(t)
    r, v = base.position, base.velocity
    variants = {"far": (r * 1e290, v * 1e290), "zero": (r * 0, v * 0), "tiny": (r * 1e-300, v * 1e-300),
                "coincident": (np.repeat(r[:1], 3, axis=0), np.repeat(v[:1], 3, axis=0)),
                "fast": (r, v * 1e9), "beyond_67au": (r * 1e6, v * 1e-3), "apart": (r * 100, v),
                "one_sat": (r[:1], v[:1])}
    out = []
    for name, (rr, vv) in variants.items():
        traj = Trajectory(t, rr, vv, {})
        tp, cp = folder / f"{name}.npz", folder / f"{name}_cheb.npz"
        traj.save(tp)
        ChebyshevOrbit.fit(traj).save(cp)
        out.append((name, str(tp), str(cp), "refuse"))
    return out


def corrupt_elements(folder, rng):
    """(name, path, expect) of broken elements JSON files."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    sat = {"a_km": 1e5, "i_deg": 94.7, "e": 0.0}
    cases = {
        "latin1": "{\"satellites\": [{\"a_km\": 1e5, \"i_deg\": 94.7, \"e\": 0, \"n\": \"\xe9\"}]}".encode("latin-1"),
        "binary": bytes(rng.getrandbits(8) for _ in range(300)),
        "deep_list": ("[" * 200_000 + "]" * 200_000).encode(),
        "deep_dict": ('{"a":' * 50_000 + "1" + "}" * 50_000).encode(),
        "empty": b"",
        "null": b"null",
        "list": b"[]",
        "no_sats": b"{}",
        "sats_not_list": b'{"satellites": 3}',
        "sat_string": b'{"satellites": ["x"]}',
        "nan": b'{"satellites": [{"a_km": NaN, "i_deg": 94.7, "e": 0}]}',
        "inf": b'{"satellites": [{"a_km": 1e400, "i_deg": 94.7, "e": 0}]}',
        "inside_earth": json.dumps({"satellites": [dict(sat, a_km=1000.0)] * 3}).encode(),
        "perigee_inside": json.dumps({"satellites": [dict(sat, a_km=1e4, e=0.5)] * 3}).encode(),
        "far": json.dumps({"satellites": [dict(sat, a_km=1e300)] * 3}).encode(),
        "beyond_hill": json.dumps({"satellites": [dict(sat, a_km=5e6)] * 3}).encode(),
        "i900": json.dumps({"satellites": [dict(sat, i_deg=900.0)] * 3}).encode(),
        "M_huge": json.dumps({"satellites": [dict(sat, M_deg=1e300)] * 3}).encode(),
        "Omega_huge": json.dumps({"Omega_deg": -1e300, "satellites": [sat] * 3}).encode(),
        "e1": json.dumps({"satellites": [dict(sat, e=1.0)] * 3}).encode(),
        "a_text": json.dumps({"satellites": [dict(sat, a_km="1e5")] * 3}).encode(),
        "a_bool": json.dumps({"satellites": [dict(sat, a_km=True)] * 3}).encode(),
        "missing_e": json.dumps({"satellites": [{"a_km": 1e5, "i_deg": 94.7}]}).encode(),
        "truncated": json.dumps({"satellites": [sat] * 3}).encode()[:20],
    }
    out = []
    for name, data in cases.items():
        p = folder / f"el_{name}.json"
        p.write_bytes(data)
        out.append((name, str(p), "refuse"))
    return out


def corrupt_checkpoints(src, folder, rng):
    """(name, path, expect) of damaged PSO checkpoints (every one must be refused on --resume)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    doc = json.loads(Path(src).read_text())
    out = []

    def put(name, data):
        p = folder / f"ck_{name}.json"
        p.write_bytes(data if isinstance(data, bytes) else json.dumps(data).encode())
        out.append((name, str(p), "refuse"))

    put("empty", b"")
    put("binary", bytes(rng.getrandbits(8) for _ in range(200)))
    put("deep", ("[" * 100_000 + "]" * 100_000).encode())
    put("truncated", json.dumps(doc).encode()[: len(json.dumps(doc)) // 2])
    for key in list(doc):
        put(f"drop_{key}", {k: v for k, v in doc.items() if k != key})
    for key in list(doc["state"]):
        put(f"drop_state_{key}", dict(doc, state={k: v for k, v in doc["state"].items() if k != key}))
        put(f"null_state_{key}", dict(doc, state=dict(doc["state"], **{key: None})))
    put("state_list", dict(doc, state=[]))
    put("rng_garbage", dict(doc, rng={"bit_generator": "PCG64", "state": "x"}))
    put("old_code", dict(doc, code_version="0.0.0+000000000000"))
    put("no_code_version", {k: v for k, v in doc.items() if k != "code_version"})
    return out


# ------------------------------------------------------------------------------------ hostile HDF5 files

#: LISA's MOSA order and the project's links (orbits.links.LISA_INDEX): the crafted LISA Instrument file.
_MOSAS = {"12": "3", "23": "1", "31": "2", "13": "2'", "32": "1'", "21": "3'"}
CENTRAL_FREQ = 2.816e14


def _h5py():
    import h5py

    return h5py


def _craft(src, dst, change):
    """Copy ``src`` to ``dst`` and apply ``change(h5)`` to the copy opened read-write; returns ``dst`` as text."""
    import shutil

    assert not Path(dst).exists(), f"two crafted files named {dst}"
    shutil.copyfile(src, dst)
    with _h5py().File(dst, "r+") as f:
        change(f)
    return str(dst)


def craft(src, dst, change):
    """A copy of the HDF5 file ``src`` at ``dst`` with ``change(h5)`` applied (the public name of :func:`_craft`)."""
    return _craft(src, dst, change)


def transform(name, fn):
    """A change for :func:`craft`: dataset ``name`` replaced by ``fn(its values)`` (same shape and type)."""
    def change(f):
        f[name][...] = fn(f[name][...])
    return change


def _replace(name, data=None, **kw):
    def change(f):
        del f[name]
        if data is None:
            f.create_dataset(name, **kw)
        else:
            f.create_dataset(name, data=data, **kw)
    return change


def _set_attr(key, value, obj="/"):
    def change(f):
        f[obj].attrs[key] = value
    return change


def _del(name, attr=None):
    def change(f):
        if attr is None:
            del f[name]
        else:
            del f[name].attrs[attr]
    return change


def _apply(fn):
    """A change that replaces dataset ``name`` by fn(its data)."""
    def make(name):
        def change(f):
            old = f[name][()]
            del f[name]
            f.create_dataset(name, data=fn(old.copy()))
        return change
    return make


def _poke(value, where=None):
    def fn(a):
        a.flat[a.size // 2 if where is None else where] = value
        return a
    return _apply(fn)


def _attr_utf8_invalid(key):
    def change(f):
        f.attrs.create(key, b"\xff\xfe", dtype=_h5py().string_dtype("utf-8"))
    return change


def _link(name, link):
    def change(f):
        if name in f or f.get(name, getlink=True) is not None:
            del f[name]
        f[name] = link
    return change


def _hardlink_twice(name, other):
    def change(f):
        del f[name]
        f[name] = f[other]
    return change


def _external_storage(name, raw_path, shape):
    def change(f):
        data = f[name][()]
        np.asarray(data, dtype="<f8").tofile(raw_path)
        del f[name]
        f.create_dataset(name, shape=shape, dtype="<f8", external=[(str(raw_path), 0, _h5py().h5f.UNLIMITED)])
    return change


def _virtual(name, other_file, shape):
    def change(f):
        h5py = _h5py()
        layout = h5py.VirtualLayout(shape=shape, dtype="f8")
        layout[...] = h5py.VirtualSource(str(other_file), name, shape=shape)
        del f[name]
        f.create_virtual_dataset(name, layout)
    return change


def _null_dataset(name):
    def change(f):
        del f[name]
        f.create_dataset(name, data=_h5py().Empty("f8"))
    return change


def _group_instead(name):
    def change(f):
        del f[name]
        f.create_group(name)
    return change


def _common_dataset_attacks(name, shape, elsewhere, tag):
    """(label, change) of the attacks every float series of a format must survive: wrong types, shapes, kinds,
    non-finite and absurd values, links that leave the file, storage in other files."""
    raw = elsewhere / f"{tag}.raw"
    n = shape[0]
    wrong = (n - 1,) + tuple(shape[1:])
    return [
        ("missing", _del(name)),
        ("group", _group_instead(name)),
        ("complex", _apply(lambda a: a.astype(complex) + 1e-20j)(name)),
        ("bool", _apply(lambda a: a != 0)(name)),
        ("int", _apply(lambda a: a.astype(np.int64))(name)),
        ("float16", _apply(lambda a: a.astype(np.float16))(name)),
        ("string", _replace(name, np.array(["1.0"] * n, dtype="S8"))),
        ("vlen_string", _replace(name, np.array(["1.0"] * n, dtype=object), dtype=_h5py().string_dtype())),
        ("compound", _replace(name, np.zeros(n, dtype=[("a", "f8"), ("b", "f8")]))),
        ("nan", _poke(np.nan)(name)),
        ("inf", _poke(np.inf)(name)),
        ("neg_inf", _poke(-np.inf, 0)(name)),
        ("huge", _poke(1e308)(name)),
        ("all_nan", _apply(lambda a: np.full_like(a, np.nan))(name)),
        ("shorter", _replace(name, np.zeros(wrong))),
        ("longer", _replace(name, np.zeros((n + 7,) + tuple(shape[1:])))),
        ("zero_length", _replace(name, np.zeros((0,) + tuple(shape[1:])))),
        ("scalar", _replace(name, np.float64(1.0))),
        ("extra_dim", _replace(name, np.zeros(tuple(shape) + (1,)))),
        ("null_space", _null_dataset(name)),
        ("soft_dangling", _link(name, _h5py().SoftLink("/nowhere/at/all"))),
        ("soft_cycle", lambda f: (_link(name, _h5py().SoftLink("/loop_b"))(f), f.__setitem__("loop_b", _h5py().SoftLink(name)))),
        ("external_link", _link(name, _h5py().ExternalLink(str(elsewhere / f"{tag}_ext.h5"), "/data"))),
        ("external_storage", _external_storage(name, raw, shape)),
        ("virtual", _virtual(name, elsewhere / f"{tag}_ext.h5", shape)),
    ]


def _write_external_target(path, name, data):
    with _h5py().File(path, "w") as f:
        f.create_dataset("data", data=data)
        f.create_dataset(name, data=data)


def make_instrument_file(sim, dst, orbit_file=""):
    """A small LISA Instrument 2.x-style measurement file (metadata_json, debug/sci_carrier_fluctuations/<ij>
    in Hz, index_start/index_stop) holding the one-way measurements of the measurement file ``sim``."""
    h5py = _h5py()
    with h5py.File(sim, "r") as s, h5py.File(dst, "w") as f:
        n, fs, t0 = int(s.attrs["n"]), float(s.attrs["fs"]), float(s.attrs["t0"])
        f.attrs["metadata_json"] = json.dumps({"t0": t0, "dt": 1.0 / fs, "size": n, "central_freq": CENTRAL_FREQ,
                                               "orbit_file": orbit_file, "lock_config": "N1-12"})
        f.attrs["version"] = "2.3.0"
        for mosa, link in _MOSAS.items():
            ds = f.create_dataset(f"debug/sci_carrier_fluctuations/{mosa}", data=s[link][()] * CENTRAL_FREQ)
            ds.attrs["index_start"] = np.int64(0)
            ds.attrs["index_stop"] = np.int64(n)
            ref = f.create_dataset(f"debug/ref_carrier_fluctuations/{mosa}", data=np.float64(0.0))
            ref.attrs["index_start"] = np.int64(0)
            ref.attrs["index_stop"] = np.int64(n)
    return str(dst)


def hostile_measurement_files(sim, folder):
    """(label, path, expect) of crafted measurement files (``tqtdi simulate``'s format): every attribute and
    dataset class of issue 19 and more. ``expect``: refuse, or ``same`` (must give the pristine file's result)."""
    h5py = _h5py()
    folder = Path(folder)
    elsewhere = folder / "elsewhere"
    elsewhere.mkdir(parents=True, exist_ok=True)
    with h5py.File(sim, "r") as s:
        n = int(s.attrs["n"])
        y1 = s["1"][()]
        m = s["light_times/t"].shape[0]
        L1 = s["light_times/L/1"][()]
    _write_external_target(elsewhere / "m_ext.h5", "1", y1)
    _write_external_target(elsewhere / "lt_ext.h5", "light_times/L/1", L1)
    cases = []
    attrs = {
        "format": ["tqtdi-tdi", "", 7, np.bytes_(b"\xff\xfe")], "complete": [False, "yes", 2],
        "version": [2, "1", 1.5, 0], "fs": [0.0, -1.0, np.nan, np.inf, 1e300, 1e-300, "0.5", True, np.array([0.5, 0.5]),
                                          1j, 1e4],
        "n": [0, -1, 1.5, "3600", 1e30, np.int64(n - 1), np.int64(n + 1), 2**62],
        "t0": [np.nan, np.inf, "61", 1e300, True], "model": ["garbage", "", "Paper", 5, np.bytes_(b"\xff")],
        "tm_model": ["garbage", 3], "seed": [-1, "1", 1.5], "laser": ["False", 2, 0.5], "units": ["Hz"],
        "orbit": [np.bytes_(b"\xff\xfe\xfd"), "x" * (2 << 20)],
    }
    for key, values in attrs.items():
        for k, value in enumerate(values):
            cases.append((f"attr_{key}_{k}", _set_attr(key, value), "refuse"))
        if key in ("format", "complete", "fs", "n", "t0", "model", "version"):
            cases.append((f"attr_{key}_missing", _del("/", key), "refuse"))
    for key in ("model", "format", "orbit"):
        cases.append((f"attr_{key}_bad_utf8", _attr_utf8_invalid(key), "refuse"))
    cases.append(("attr_fs_empty", _set_attr("fs", h5py.Empty("f8")), "refuse"))
    cases.append(("attr_huge_unknown", _set_attr("junk", "x" * (4 << 20)), "same"))  # never read
    cases.append(("attr_tm_model_missing", _del("/", "tm_model"), "same"))  # old files: per-arm
    cases.append(("float32_link", _apply(lambda a: a.astype(np.float32))("1"), "any"))
    values_only = ("nan", "inf", "neg_inf", "huge", "all_nan")
    for label, change in _common_dataset_attacks("1", (n,), elsewhere, "m"):
        # X16-1 reads links 2, 3, 2', 3' only: bad samples on link 1 do not change it (the file's structure must
        # still be sound); on link 3 they are refused
        cases.append((f"link1_{label}", change, "same" if label in values_only else "refuse"))
    for label, change in _common_dataset_attacks("3", (n,), elsewhere, "m3"):
        if label in values_only:  # NaN is a missing sample (issue 26: a gap, read as NaN), infinities are refused
            cases.append((f"link3_{label}", change, "any" if label in ("nan", "all_nan") else "refuse"))
    cases.append(("link_duplicate", _hardlink_twice("2", "1"), "refuse"))
    cases.append(("link_soft_inside", lambda f: (f.move("1", "copy_of_1"), f.__setitem__("1", h5py.SoftLink("/copy_of_1"))),
                  "same"))
    cases.append(("link_soft_relative", lambda f: (f.move("1", "copy_of_1"), f.__setitem__("1", h5py.SoftLink("copy_of_1"))),
                  "same"))
    cases.append(("y_above_one", _poke(2.0)("3"), "refuse"))
    for label, change in _common_dataset_attacks("light_times/L/1", (m,), elsewhere, "lt"):
        cases.append((f"L1_{label}", change, "refuse"))
    for label, fn in (("zero", lambda a: a * 0), ("negative", lambda a: -a), ("above_33s", lambda a: a + 40.0)):
        cases.append((f"L1_{label}", _apply(fn)("light_times/L/1"), "refuse"))
    cases.append(("Ldot1_one", _apply(lambda a: a * 0 + 1.0)("light_times/Ldot/1"), "refuse"))
    cases.append(("Ldot1_nan", _poke(np.nan)("light_times/Ldot/1"), "refuse"))
    cases.append(("t_nan", _poke(np.nan)("light_times/t"), "refuse"))
    cases.append(("t_reversed", _apply(lambda a: a[::-1])("light_times/t"), "refuse"))
    cases.append(("t_uneven", _poke(0.0, 1)("light_times/t"), "refuse"))
    cases.append(("t_short", lambda f: [_replace(name, f[name][: m // 2])(f) for name in
                                        ["light_times/t"] + [f"light_times/{q}/{l}" for q in ("L", "Ldot")
                                                             for l in ("1", "2", "3", "1'", "2'", "3'")]], "refuse"))
    cases.append(("t_string", _replace("light_times/t", np.array(["0"] * m, dtype="S4")), "refuse"))
    cases.append(("t_missing", _del("light_times/t"), "refuse"))
    cases.append(("light_times_dataset", lambda f: (_del("light_times")(f), f.create_dataset("light_times", data=1.0)),
                  "refuse"))
    cases.append(("light_times_external", lambda f: (_del("light_times")(f), f.__setitem__(
        "light_times", h5py.ExternalLink(str(elsewhere / "lt_ext.h5"), "/light_times"))), "refuse"))
    out = []
    for label, change, expect in cases:
        out.append((label, _craft(sim, folder / f"m_{label}.h5", change), expect))
    return out


def hostile_lisaorbits_files(src, folder):
    """(label, path, expect) of crafted lisaorbits orbit files (``tqtdi orbit export``'s format)."""
    h5py = _h5py()
    folder = Path(folder)
    elsewhere = folder / "elsewhere"
    elsewhere.mkdir(parents=True, exist_ok=True)
    with h5py.File(src, "r") as s:
        size = int(s.attrs["size"])
        ltt = s["tcb/ltt"][()]
    _write_external_target(elsewhere / "o_ext.h5", "tcb/ltt", ltt)
    cases = []
    attrs = {"version": ["garbage", "", "1.0", "1.4.2", "4.0", "2", 2, np.bytes_(b"\xff\xfe"), "2.4.2" + "x" * 100],
             "t0": ["0", np.nan, np.inf, True, 1e300, np.array([1.0, 2.0])],
             "dt": [0.0, -600.0, np.nan, "600", 1e-300, 1e300, True],
             "size": ["432", np.nan, np.int64(size - 1), np.int64(size + 1), 0, 1, -5, 1.5, 1e30]}
    for key, values in attrs.items():
        for k, value in enumerate(values):
            cases.append((f"attr_{key}_{k}", _set_attr(key, value), "refuse"))
        cases.append((f"attr_{key}_missing", _del("/", key), "refuse"))
    cases.append(("attr_version_bad_utf8", _attr_utf8_invalid("version"), "refuse"))
    cases.append(("attr_version_major3", _set_attr("version", "3.0.1"), "same"))
    cases.append(("attr_huge_unknown", _set_attr("junk", "x" * (4 << 20)), "same"))
    cases.append(("attr_unknown_bad_utf8", _attr_utf8_invalid("frame"), "same"))
    for label, change in _common_dataset_attacks("tcb/ltt", (size, 6), elsewhere, "o"):
        cases.append((f"ltt_{label}", change, "refuse"))
    for label, fn in (("zero", lambda a: a * 0), ("negative", lambda a: -a), ("above_33s", lambda a: a + 40.0),
                      ("one_zero", lambda a: np.where(np.arange(a.size).reshape(a.shape) == 7, 0.0, a)),
                      ("five_links", lambda a: a[:, :5]), ("transposed", lambda a: a.T.copy())):
        cases.append((f"ltt_{label}", _apply(fn)("tcb/ltt"), "refuse"))
    cases.append(("d_ltt_nan", _poke(np.nan)("tcb/d_ltt"), "refuse"))
    cases.append(("d_ltt_one", _apply(lambda a: a * 0 + 1.0)("tcb/d_ltt"), "refuse"))
    cases.append(("d_ltt_missing", _del("tcb/d_ltt"), "refuse"))
    cases.append(("tcb_external", lambda f: (_del("tcb")(f), f.__setitem__(
        "tcb", h5py.ExternalLink(str(elsewhere / "o_ext.h5"), "/tcb"))), "refuse"))
    cases.append(("tcb_dataset", lambda f: (_del("tcb")(f), f.create_dataset("tcb", data=np.zeros(3))), "refuse"))
    cases.append(("ltt_soft_inside", lambda f: (f.move("tcb/ltt", "tcb/ltt_copy"),
                                                f.__setitem__("tcb/ltt", h5py.SoftLink("/tcb/ltt_copy"))), "same"))
    cases.append(("ltt_float32", _apply(lambda a: a.astype(np.float32))("tcb/ltt"), "any"))
    return [(label, _craft(src, folder / f"o_{label}.h5", change), expect) for label, change, expect in cases]


def hostile_instrument_files(src, folder):
    """(label, path, expect) of crafted LISA Instrument measurement files."""
    h5py = _h5py()
    folder = Path(folder)
    elsewhere = folder / "elsewhere"
    elsewhere.mkdir(parents=True, exist_ok=True)
    with h5py.File(src, "r") as s:
        md = json.loads(s.attrs["metadata_json"])
        n = int(md["size"])
        data = s["debug/sci_carrier_fluctuations/12"][()]
    _write_external_target(elsewhere / "i_ext.h5", "debug/sci_carrier_fluctuations/12", data)

    def meta(**changes):
        doc = dict(md)
        for k, val in changes.items():
            if val is _DROP:
                doc.pop(k, None)
            else:
                doc[k] = val
        return _set_attr("metadata_json", json.dumps(doc))

    cases = [("md_not_json", _set_attr("metadata_json", "{not json"), "refuse"),
             ("md_not_utf8", _set_attr("metadata_json", np.bytes_(b'{"t0": "\xff"}')), "refuse"),
             ("md_bad_utf8_vlen", _attr_utf8_invalid("metadata_json"), "refuse"),
             ("md_list", _set_attr("metadata_json", "[1, 2]"), "refuse"),
             ("md_deep", _set_attr("metadata_json", "[" * 10_000 + "]" * 10_000), "refuse"),
             ("md_number", _set_attr("metadata_json", 5), "refuse"),
             ("md_array", _set_attr("metadata_json", np.array(["{}", "{}"], dtype="S2")), "refuse")]
    for key, values in {"dt": [0, -2.0, "2", None, 1e-300, 1e300, True], "size": ["3600", 0, 1.5, n + 1, 1e30],
                        "t0": ["x", None, 1e300], "central_freq": [0, -1.0, None, "2.8e14", 1e300, 1.0]}.items():
        for k, value in enumerate(values):
            cases.append((f"md_{key}_{k}", meta(**{key: value}), "refuse"))
        cases.append((f"md_{key}_missing", meta(**{key: _DROP}), "refuse"))
    cases.append(("md_nan_dt", _set_attr("metadata_json", json.dumps(md).replace('"dt": 2.0', '"dt": NaN')), "refuse"))
    sci = "debug/sci_carrier_fluctuations"
    for label, change in _common_dataset_attacks(f"{sci}/12", (n,), elsewhere, "i"):
        if label == "scalar":
            continue  # a scalar dataset is a constant series: valid
        # NaN is a missing sample (issue 26: a gap), infinities are refused
        cases.append((f"sci12_{label}", change, "any" if label in ("nan", "all_nan") else "refuse"))
    cases.append(("sci_missing_mosa", _del(f"{sci}/31"), "refuse"))
    cases.append(("sci_missing", _del(sci), "refuse"))
    cases.append(("sci_duplicate", _hardlink_twice(f"{sci}/23", f"{sci}/12"), "refuse"))
    cases.append(("sci_above_central", _poke(1e15)(f"{sci}/12"), "refuse"))
    for key, value in (("index_start", "0"), ("index_start", 1.5), ("index_start", -5), ("index_stop", 5),
                       ("index_stop", np.int64(n + 3)), ("index_stop", True), ("index_start", 1e300)):
        cases.append((f"sci12_{key}_{value!r}"[:40], _set_attr(key, value, f"{sci}/12"), "refuse"))
    cases.append(("ref_nonzero", _replace("debug/ref_carrier_fluctuations/12", np.float64(1.0)), "refuse"))
    cases.append(("ref_missing_mosa", _del("debug/ref_carrier_fluctuations/21"), "refuse"))
    cases.append(("ref_nan", _replace("debug/ref_carrier_fluctuations/12", np.float64(np.nan)), "refuse"))
    cases.append(("sci_soft_inside", lambda f: (f.move(f"{sci}/12", "moved12"),
                                                f.__setitem__(f"{sci}/12", h5py.SoftLink("/moved12"))), "same"))
    return [(label, _craft(src, folder / f"i_{label}.h5", change), expect) for label, change, expect in cases]


_DROP = object()


def _sparse_links(n):
    def change(f):
        f.attrs["n"] = np.int64(n)
        for link in ("1", "2", "3", "1'", "2'", "3'"):
            del f[link]
            f.create_dataset(link, shape=(n,), dtype="f8", chunks=(1 << 16,))  # declared, never written
    return change


def special_files(sim, lo, li, folder, rng):
    """(label, reader, path, expect) of files that are hostile as files: FIFOs, devices, folders, empty, text,
    truncated or bit-flipped copies, sparse datasets declaring 1e9 samples, big-endian samples (valid: the same
    result). ``reader`` is "data" (a measurement file: ``tdi --data``) or "orbit" (``dt --orbit``)."""
    import os

    h5py = _h5py()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    fifo = folder / "fifo.h5"
    if not fifo.exists():
        os.mkfifo(fifo)
    zero = folder / "zero.h5"
    if not zero.exists():
        os.symlink("/dev/zero", zero)
    (folder / "adir.h5").mkdir(exist_ok=True)
    for reader in ("data", "orbit"):
        for label in ("fifo", "zero", "adir"):
            out.append((f"{reader}_{label}", reader, str(folder / f"{label}.h5"), "refuse"))
    for label, data in (("empty", b""), ("text", b"not an HDF5 file\n"), ("signature_only", b"\x89HDF\r\n\x1a\n"),
                        ("random", bytes(rng.getrandbits(8) for _ in range(4096)))):
        p = folder / f"{label}.h5"
        p.write_bytes(data)
        out += [(f"data_{label}", "data", str(p), "refuse"), (f"orbit_{label}", "orbit", str(p), "refuse")]
    for reader, src in (("data", sim), ("orbit", lo), ("data", li)):
        raw = Path(src).read_bytes()
        tag = Path(src).stem
        for frac in (0.02, 0.3, 0.7, 0.98):
            p = folder / f"{tag}_cut{frac}.h5"
            p.write_bytes(raw[: int(len(raw) * frac)])
            out.append((f"{tag}_cut{frac}", reader, str(p), "refuse"))
        for k in range(3):
            b = bytearray(raw)
            for _ in range(16):
                i = rng.randrange(len(b))
                b[i] ^= 1 << rng.randrange(8)
            p = folder / f"{tag}_bitflip{k}.h5"
            p.write_bytes(bytes(b))
            out.append((f"{tag}_bitflip{k}", reader, str(p), "any"))
    out.append(("sparse_1e9", "data", _craft(sim, folder / "sparse.h5", _sparse_links(10**9)), "refuse"))

    def huge_chunks(f):  # a compressed series of 1e9 zeros in one 4 GB chunk: kB on disk, 8 GB per read
        f.attrs["n"] = np.int64(10**9 // 2)
        for link in ("1", "2", "3", "1'", "2'", "3'"):
            del f[link]
            f.create_dataset(link, shape=(10**9 // 2,), dtype="f8", chunks=(10**9 // 2,), compression="gzip")
    out.append(("one_4gb_chunk", "data", _craft(sim, folder / "huge_chunk.h5", huge_chunks), "refuse"))
    out.append(("gzip_same", "data", _craft(sim, folder / "gzip.h5", lambda f: [
        _replace(name, f[name][()], compression="gzip", chunks=(600,))(f) for name in ("2", "3", "2'", "3'")]), "same"))
    big = _craft(sim, folder / "bigendian.h5", lambda f: [_apply(lambda a: a.astype(">f8"))(name)(f)
                                                          for name in ("3", "2'", "light_times/L/2")])
    out.append(("bigendian", "data", big, "same"))
    out.append(("orbit_bigendian", "orbit", _craft(lo, folder / "o_bigendian.h5",
                                                   _apply(lambda a: a.astype(">f8"))("tcb/ltt")), "same"))
    ext = folder / "elsewhere_i.h5"
    with h5py.File(ext, "w") as f, h5py.File(li, "r") as g:
        g.copy("debug", f)
    out.append(("sci_group_external", "data", _craft(li, folder / "i_group_external.h5", lambda f: (
        _del("debug/sci_carrier_fluctuations")(f), f.__setitem__(
            "debug/sci_carrier_fluctuations", h5py.ExternalLink(str(ext), "/debug/sci_carrier_fluctuations")))),
        "refuse"))
    out.append(("orbit_is_measurement_file", "orbit", str(sim), "refuse"))
    out.append(("data_is_orbit_file", "data", str(lo), "refuse"))
    return out


# ---------------------------------------------------------------------------------------- loop strings

LOOP_ALPHABET = list("123'[] ~") + ["->", "<-", "\u2192", "\u2190", "\u2032"]
Y_ALPHABET = list("y123;,~{}_ +-*/().'0") + ["\\overline{", "\\bar", "y_{", "sqrt("]


def random_text(rng, alphabet, max_tokens=24):
    return "".join(rng.choice(alphabet) for _ in range(rng.randint(0, max_tokens)))


def mutate(rng, text, alphabet, n=None):
    """``text`` with 1..3 random insertions, deletions or replacements of alphabet tokens."""
    s = list(text)
    for _ in range(n or rng.randint(1, 3)):
        op = rng.choice("idr")
        i = rng.randint(0, len(s))
        if op == "i" or not s:
            s.insert(i, rng.choice(alphabet))
        elif op == "d":
            del s[min(i, len(s) - 1)]
        else:
            s[min(i, len(s) - 1)] = rng.choice(alphabet)
    return "".join(s)


def _catalog_texts():
    from tdialgebra.io.catalog import load_catalog

    loops, ys = [], []
    for e in load_catalog():
        if e.get("loop"):
            loops.append(e["loop"])
        if e.get("y"):
            ys.append(e["y"])
    return loops, ys


def crafted_coefficients(folder):
    marker = str(Path(folder) / MARKER)
    return [
        "(__import__('os').getpid()) y_{12}",
        f"(open({marker!r}, 'w').write('x')) y12",
        f"(__import__('pathlib').Path({marker!r}).touch()) y12",
        "(1/0) y12", "(9**9**9) y12", "(lambda: 0) y12", "(().__class__) y12", "(sqrt(__import__('os'))) y12",
        "(sqrt(2)**99) y12", "(" + "9" * 5000 + ") y12", "1e99999 y12",
    ]


# ---------------------------------------------------------------------------------------- invocations

def invocations(folder, seed=0, scale=1, hostile=True):
    """Seeded malformed invocations of every subcommand: a list of (command, argv, expect).

    ``scale`` multiplies the number of random and mutated loop/y strings (the fixed hostile cases are always
    included). The inputs live in ``folder`` (made by :func:`make_fixtures` and the corruption helpers).
    ``hostile``: include issue 19's crafted HDF5 files and command-line bounds (:func:`hostile_cases`,
    :func:`cli_limit_cases`; ``tests/test_hostile_files.py`` runs them with their messages checked).
    ``expect`` is ``"refuse"``, ``"ok"``, ``"any"`` or ``"same:REF"`` (must succeed with the result stored in REF,
    the pristine input's).
    """
    rng = random.Random(seed)
    folder = Path(folder)
    fx = make_fixtures(folder / "fixtures")
    bad_npz_traj = corrupt_npz(fx["traj"], folder / "bad_traj", rng)
    bad_npz_cheb = corrupt_npz(fx["cheb"], folder / "bad_cheb", rng)
    bad_elements = corrupt_elements(folder / "bad_el", rng)
    bad_ck = corrupt_checkpoints(fx["checkpoint"], folder / "bad_ck", rng)
    out_dir = folder / "out"
    out_dir.mkdir(exist_ok=True)
    (folder / "adir.npz").mkdir(exist_ok=True)
    o = str(out_dir)
    missing = str(folder / "no" / "such" / "dir")
    cases = []

    def add(cmd, argv, expect="refuse"):
        cases.append((cmd, [str(a) for a in argv], expect))

    # -- check: loops and y expressions
    loops, ys = _catalog_texts()
    for text in crafted_coefficients(folder):
        add("check", ["check", text, "--json"])
    add("check", ["check", "->" + "11'" * 5001, "--json"])  # 10,002 links
    add("check", ["check", "y12;" + "1" * 10_000 + " - y13", "--json"])  # 10,000 delays
    add("check", ["check", "y12;" + "\\overline{" + "1" * 10_000 + "}", "--json"])
    add("check", ["check", " + ".join("y12;" + "".join(rng.choice(["1", "2'", "~3"]) for _ in range(1024))
                                      for _ in range(33)), "--json"])  # 33,792 unrelated delays in all
    for text in ("->1 <-1", "y_{12;1} - y_{12;1}", "->2 <-2 ->3' <-3'", "0 y12", "y12 - y12 + 0*y13"):
        add("check", ["check", text, "--json"], "ok")
    for text in ("->213[ <-2'1'3'", "->213] <-2'1'3'", "->21[]3 <-2'1'3'", "->213 <-", "-><-213", "->",
                 "[->213 <-2'1'3'", "", " ", "y", "y_{", "y12;", "y12 y13", "->213 <-2'1'3'\x00"):
        add("check", ["check", text, "--json"])
    for _ in range(60 * scale):
        add("check", ["check", random_text(rng, LOOP_ALPHABET), "--json"], "any")
        add("check", ["check", random_text(rng, Y_ALPHABET), "--json"], "any")
    for _ in range(60 * scale):
        add("check", ["check", mutate(rng, rng.choice(loops), LOOP_ALPHABET), "--json"], "any")
    for _ in range(20 * scale):
        add("check", ["check", mutate(rng, rng.choice(ys), Y_ALPHABET), "--json"], "any")
    for a in HOSTILE_INTEGERS[1:] + ["7", "100"]:
        add("check", ["check", "->213 <-2'1'3'", "--anchor", a])

    # -- enumerate and catalog
    for a in ["7", "1", "0", "-2", "25", "26", "1e3", "abc", "8:", ":8", "8:24:2", "1:99999999999", "", "2,3",
              "30:40", "9:9", "x" * 500, "8," * 200]:
        add("enumerate", ["enumerate", "--links", a])
    for a in ["L7", "", "ldot9", "spatial;rm"]:
        add("enumerate", ["enumerate", "--links", "8", "--level", a])
    for name in ["X16-999", "", "x" * 10_000, "X16-1;rm -rf", "\udcff", "../../etc/passwd"]:
        add("catalog", ["catalog", "show", name])
    for a in ["3", "0", "x"]:
        add("catalog", ["catalog", "list", "--generation", a])
    add("catalog", ["catalog", "list", "--family", "nosuch"])
    add("catalog", ["catalog", "build", "--output", fx["old"]])  # a file, not a folder
    add("catalog", ["catalog", "build", "--output", missing])
    for k, garbage in enumerate([b"", b"garbage", b"\xff\xfe", b"[]", b'{"entries": 3}',
                                 b'{"entries": [{"loop": "->213 <-2\'1\'3\'", "anchor": 3, "leading_residual": '
                                 b'{"arms3": {"order": 1, "expression": "__import__(\'os\')"}, "arms6": {}}}]}',
                                 ("[" * 100_000).encode()]):
        d = folder / f"catalog_garbage{k}"
        d.mkdir(exist_ok=True)
        (d / "first_generation.json").write_bytes(garbage)
        add("catalog", ["catalog", "build", "--output", d])

    # -- dt and noise
    for a in HOSTILE_NUMBERS + ["1e12"]:
        add("dt", ["dt", "X16-1", "--orbit", fx["cheb"], "--cadence", a])
        add("dt", ["dt", "X16-1", "--orbit", fx["cheb"], "--years", a],
            "any" if a in ("1e300", "1e308", "1e30", "1e12") else "refuse")  # beyond the span: the whole orbit
    for name in ["X16-999", "nosuch", "->1 <-1", "->213[", "->" + "1" * 2000, ""]:
        add("dt", ["dt", name, "--orbit", fx["cheb"]])
    for name, path, expect in bad_npz_cheb + bad_npz_traj[:8]:
        add("dt", ["dt", "alpha", "--orbit", path, "--cadence", "3600"], expect)
    add("dt", ["dt", "alpha", "--orbit", str(folder / "adir.npz")])
    add("dt", ["dt", "alpha", "--orbit", str(folder / "missing.npz")])
    for plot in ["fig.xyz", "fig", f"{missing}/f.png", fx["cheb"]]:
        add("dt", ["dt", "alpha", "--orbit", fx["cheb"], "--plot", plot])
    add("dt", ["dt", "--all", "--orbit", fx["cheb"], "--csv", f"{o}/table.txt"])
    add("dt", ["dt", "--all", "--orbit", fx["cheb"], "--json-out", fx["cheb"]])
    add("dt", ["dt", "alpha", "--orbit", fx["cheb"], "--cadence", "3600"], "ok")
    for name in ["X16-999", "alpha12-99", "nosuch", "", "X" * 1000, "E16-0"]:
        add("noise", ["noise", name])
    for opt_name in ("--dt", "--f-min", "--f-max"):
        for a in HOSTILE_NUMBERS:
            add("noise", ["noise", "alpha", opt_name, a], "any" if (opt_name, a) == ("--dt", "1e-300") else "refuse")
    add("noise", ["noise", "--f-min", "0.1", "--f-max", "0.01"])
    add("noise", ["noise", "X16-1", "--dt", "1e-8"], "ok")

    # -- reproduce (only refusals: a real run takes minutes)
    for a in HOSTILE_NUMBERS + ["0.001", "16"]:
        add("reproduce", ["reproduce", "--out", f"{o}/rep", "--years", a, "--no-plots"])
        add("reproduce", ["reproduce", "--out", f"{o}/rep", "--cadence", a, "--no-plots"])
    add("reproduce", ["reproduce", "--out", fx["old"], "--years", "0.05", "--no-plots"])
    add("reproduce", ["reproduce", "--out", str(folder / "fixtures"), "--years", "0.05", "--no-plots"])  # not ours
    for argv in ([], ["orbit"], ["catalog"], ["nosuch"], ["orbit", "nosuch"], ["catalog", "nosuch"]):
        add("front door", argv)
    add("reproduce", ["reproduce", "--out", f"{missing}/rep", "--years", "0.05", "--no-plots"])

    # -- orbit integrate
    base = ["orbit", "integrate", "--elements", fx["elements"], "--no-progress", "--degree", "0", "--bodies",
            "none"]
    for a in HOSTILE_NUMBERS + ["200", "1e-9"]:
        add("integrate", base + ["--years", a, "-o", f"{o}/i.npz"])
    for a in HOSTILE_NUMBERS + ["1e5", "0.5"]:
        add("integrate", base + ["--years", "0.002", "--step", a, "-o", f"{o}/i.npz"])
    for a in HOSTILE_INTEGERS[1:] + ["31"]:
        add("integrate", ["orbit", "integrate", "--years", "0.002", "--degree", a, "-o", f"{o}/i.npz"])
    for a in ["vulcan", "all,none", "sun;rm", "sun,vulcan"]:
        add("integrate", ["orbit", "integrate", "--years", "0.002", "--bodies", a, "-o", f"{o}/i.npz"])
    for name, path, expect in bad_elements:
        add("integrate", ["orbit", "integrate", "--elements", path, "--years", "0.002", "-o", f"{o}/i.npz"], expect)
    for out in [f"{o}/i", f"{o}/i.txt", f"{missing}/i.npz", str(folder / "adir.npz"), fx["elements"]]:
        add("integrate", base + ["--years", "0.002", "-o", out])
    add("integrate", base + ["--years", "0.002", "--step", "7200", "-o", f"{o}/i.npz"], "ok")

    # -- orbit metrics
    for name, path, expect in bad_npz_traj:
        add("metrics", ["orbit", "metrics", path], expect)
    for name, traj_path, cheb_path, expect in absurd_orbits(folder / "absurd"):
        add("metrics", ["orbit", "metrics", traj_path], expect)
        add("lighttimes", ["orbit", "lighttimes", cheb_path, "-o", f"{o}/lt.npz"], expect)
        add("dt", ["dt", "alpha", "--orbit", cheb_path, "--cadence", "3600"], expect)
        add("dt", ["dt", "X16-1", "--orbit", traj_path, "--cadence", "3600"], expect)
    for plot in ["fig.xyz", "fig", f"{missing}/f.png", fx["traj"]]:
        add("metrics", ["orbit", "metrics", fx["traj"], "--plot", plot])

    # -- orbit optimize (only refusals)
    ob = ["orbit", "optimize", "--particles", "2", "--iterations", "2", "--years", "0.002", "-o", f"{o}/e.json"]
    for opt_name in ("--particles", "--iterations", "--polish-evals", "--seed"):
        for a in HOSTILE_INTEGERS[1:]:
            add("optimize", ob + [opt_name, a])
    for opt_name in ("--years", "--step", "--penalty", "--vmax", "--refine-width"):
        for a in HOSTILE_NUMBERS:
            if opt_name == "--penalty" and a in ("0", "-0", "1e-300"):
                continue  # valid penalties (0 is the paper's objective)
            extra = ["--refine", "table1"] if opt_name == "--refine-width" else []
            add("optimize", ob + [opt_name, a] + extra)
    for flag, lo, hi in (("--a-range", "1000", "2000"), ("--a-range", "1e5", "1e300"), ("--i-range", "800", "900"),
                         ("--i-range", "-10", "10"), ("--e-range", "0.5", "1.5"), ("--a-range", "nan", "1e5"),
                         ("--i-range", "96", "93"), ("--a-range", "6000", "7000")):
        add("optimize", ob + [flag, lo, hi])
    for out in [f"{o}/e", f"{o}/e.npz", f"{missing}/e.json", fx["elements"]]:
        add("optimize", ["orbit", "optimize", "--particles", "2", "--iterations", "2", "--years", "0.002",
                         "--reference", fx["elements"], "-o", out])
    add("optimize", ob + ["--force"])
    add("optimize", ob + ["--particles", "10000", "--iterations", "100000"])  # 1e9 integrations
    add("optimize", ["orbit", "optimize", "--particles", "10000", "--iterations", "2", "-o", f"{o}/e.json"])  # 63 GB
    for name, path, expect in bad_ck:
        add("optimize", ob + ["--resume", "--checkpoint", path], expect)

    # -- orbit fit, lighttimes, spk
    for name, path, expect in bad_npz_traj:
        add("fit", ["orbit", "fit", path, "-o", f"{o}/c.npz"], expect)
    for opt_name, values in (("--degree", HOSTILE_INTEGERS + ["2", "201"]),
                             ("--segment-days", HOSTILE_NUMBERS + ["3.5"]),
                             ("--velocity-weight", ["-1", "nan", "inf", "1e300", "abc"])):
        for a in values:
            add("fit", ["orbit", "fit", fx["traj"], "-o", f"{o}/c.npz", opt_name, a])
    for out in [f"{o}/c", f"{o}/c.txt", f"{missing}/c.npz", fx["traj"], str(folder / "adir.npz")]:
        add("fit", ["orbit", "fit", fx["traj"], "-o", out])
    add("fit", ["orbit", "fit", fx["traj"], "-o", f"{o}/c.npz"], "ok")
    for name, path, expect in bad_npz_cheb:
        add("lighttimes", ["orbit", "lighttimes", path, "-o", f"{o}/lt.npz"], expect)
        add("spk", ["orbit", "spk", path, "-o", f"{o}/s.bsp"], expect)
    for a in HOSTILE_NUMBERS + ["1e7"]:
        add("lighttimes", ["orbit", "lighttimes", fx["cheb"], "-o", f"{o}/lt.npz", "--cadence", a])
    for a in ["mars", "earth,,", "sun;rm"]:
        add("lighttimes", ["orbit", "lighttimes", fx["cheb"], "-o", f"{o}/lt.npz", "--shapiro", a])
    for out in [f"{o}/lt", f"{o}/lt.bsp", fx["cheb"], f"{missing}/lt.npz"]:
        add("lighttimes", ["orbit", "lighttimes", fx["cheb"], "-o", out])
    for plot in ["fig.xyz", "fig", fx["cheb"]]:
        add("lighttimes", ["orbit", "lighttimes", fx["cheb"], "-o", f"{o}/lt.npz", "--plot", plot])
    add("lighttimes", ["orbit", "lighttimes", fx["cheb"], "-o", f"{o}/lt.npz", "--cadence", "3600"], "ok")
    for a in ["1,2,3", "-1,-1,-1", "-1,-2", "x", "-99999999999,-2,-3", "-1,-2,-3,-4", ""]:
        add("spk", ["orbit", "spk", fx["cheb"], "-o", f"{o}/s.bsp", f"--naif-ids={a}"])
    for out in [f"{o}/s", f"{o}/s.npz", fx["cheb"], f"{missing}/s.bsp"]:
        add("spk", ["orbit", "spk", fx["cheb"], "-o", out])
    add("spk", ["orbit", "spk", fx["cheb"], "-o", f"{o}/s.bsp"], "ok")
    # -- sensitivity and catalog rank
    for opt_name in ("--f-min", "--f-max", "--n-freq", "--n-sky", "--psi"):
        for a in HOSTILE_NUMBERS + ["1e9"]:
            add("sensitivity", ["sensitivity", "X16-1", opt_name, a])
    add("sensitivity", ["sensitivity", "X16-1", "--f-min", "0.5", "--f-max", "0.1"])
    add("sensitivity", ["sensitivity", "X16-1", "--n-freq", "100000", "--n-sky", "100000"])
    for a in [x for x in HOSTILE_NUMBERS if "," not in x] + ["91,0", "0,360", "nan,0", "1,2,3", "0x1,2", "1e400,0", "",
                                                              "1," * 5000]:
        add("sensitivity", ["sensitivity", "X16-1", f"--sky={a}"])
    add("sensitivity", ["sensitivity", "X16-1", "--sky=-4.7,120.5", "--psi", "30", "--n-freq", "20", "--n-sky", "48", "--json"], "ok")
    for name in ["X16-999", "->213[", "", "->" + "1" * 2000]:
        add("sensitivity", ["sensitivity", name])
    for out in [f"{o}/s", f"{o}/s.npz", f"{missing}/s.csv"]:
        add("sensitivity", ["sensitivity", "--all", "-o", out])
    for plot in ["fig.xyz", "fig", f"{missing}/f.png"]:
        add("sensitivity", ["sensitivity", "X16-1", "--plot", plot])
    for name, path, expect in bad_npz_cheb[:8]:
        add("sensitivity", ["sensitivity", "X16-1", "--orbit", path], expect)
    for a in ["nan", "inf", "1e300", "abc"]:
        add("sensitivity", ["sensitivity", "X16-1", "--orbit", fx["cheb"], "--epoch", a])
    add("sensitivity", ["sensitivity", "X16-1", "--n-freq", "20", "--n-sky", "48", "--json"], "ok")
    # -- snr (issue 21)
    snr = ["snr", "vb:J0806", "--orbit", fx["cheb"]]
    for a in ["0", "-1", "nan", "inf", "1e-300", "1e308", "abc", "", "0x10", "9" * 400, "5yr", "3 mo", "2mo;x"]:
        add("snr", snr + ["--duration", a])
    for opt_name in ("--step", "--start"):
        for a in ["-1", "nan", "inf", "1e300", "abc"]:
            add("snr", snr + ["--duration", "1d", opt_name, a])
    for a in ["X16-999", "X16-1,,A_opt", "X16-1,X16-1", "->1 <-1"]:
        add("snr", snr + ["--duration", "1d", "--combinations", a])
    for a in ["vb:nothing", "", fx["elements"], fx["cheb"]]:
        add("snr", ["snr", a, "--orbit", fx["cheb"], "--duration", "1d"])
    for name, path, expect in bad_npz_cheb[:3]:
        add("snr", ["snr", "vb:J0806", "--orbit", path, "--duration", "1d"], expect)
    for out in [f"{o}/s.npz", f"{missing}/s.csv"]:
        add("snr", snr + ["--duration", "1d", "-o", out])
    for plot in ["fig.xyz", f"{missing}/f.png"]:
        add("snr", snr + ["--duration", "1d", "--plot", plot])
    add("snr", snr + ["--duration", "1d", "--schedule", "weekly"])
    add("snr", snr + ["--duration", "1d", "--json"], "ok")
    for a in ["1e-4", "abc", "", "1e-2;x"]:
        add("catalog", ["catalog", "rank", "--frequency", a])
    add("catalog", ["catalog", "rank", "--by", "dt"])
    for name, path, expect in bad_elements[:6] + bad_ck[:3]:
        add("catalog", ["catalog", "rank", "--by", "dt", "--dt-table", path], expect)
    for a in HOSTILE_NUMBERS[:8]:
        add("catalog", ["catalog", "rank", "--by", "dt", "--orbit", fx["cheb"], "--cadence", a])

    # -- simulate and tdi (the time-domain commands)
    sim = folder / "fixtures" / "sim.h5"
    from tdialgebra.cli import main as _main

    with contextlib.redirect_stdout(io.StringIO()):
        made = _main(["simulate", "--orbit", fx["cheb"], "--duration", "2h", "--fs", "0.5", "-o", str(sim)]) == 0
    sb = ["simulate", "--orbit", fx["cheb"], "--duration", "1h"]
    for a in HOSTILE_NUMBERS + ["1e4"]:
        add("simulate", sb + ["--fs", a, "-o", f"{o}/s.h5"])
    for a in ["0h", "-1h", "nan", "1e400d", "1e30s", "1y", "abc", "", "1e-300s", "99999d"]:
        add("simulate", ["simulate", "--orbit", fx["cheb"], "--duration", a, "-o", f"{o}/s.h5"])
    for a in HOSTILE_INTEGERS[1:]:
        add("simulate", sb + ["--chunk", a, "-o", f"{o}/s.h5"])
        add("simulate", sb + ["--seed", a, "-o", f"{o}/s.h5"])
    for a in ["nan", "inf", "-inf", "1e300", "abc"]:
        add("simulate", sb + ["--start", a, "-o", f"{o}/s.h5"])
    for out in [f"{o}/s", f"{o}/s.npz", fx["cheb"], f"{missing}/s.h5"]:
        add("simulate", sb + ["-o", out])
    for name, path, expect in bad_npz_cheb[:10]:
        add("simulate", ["simulate", "--orbit", path, "--duration", "1h", "-o", f"{o}/s.h5"], expect)
    if made:
        tb = ["tdi", "X16-1", "--data", str(sim)]
        for a in HOSTILE_INTEGERS + ["30", "103", "2"]:
            add("tdi", tb + ["--order", a, "-o", f"{o}/t.h5"])
            add("tdi", tb + ["--chunk", a, "-o", f"{o}/t.h5"])
        for name in ["X16-999", "->1 <-1", "->213[", "", "x" * 1000]:
            add("tdi", ["tdi", name, "--data", str(sim), "-o", f"{o}/t.h5"])
        for out in [f"{o}/t", f"{o}/t.npz", str(sim), f"{missing}/t.h5"]:
            add("tdi", tb + ["-o", out])
        for plot in ["fig.xyz", "fig", str(sim)]:
            add("tdi", tb + ["-o", f"{o}/t.h5", "--plot", plot])
        for name, path, expect in bad_npz_cheb[:6] + bad_elements[:4] + [("missing", missing + "/x.h5", "refuse")]:
            add("tdi", ["tdi", "X16-1", "--data", path, "-o", f"{o}/t.h5"], expect)
        raw = sim.read_bytes()
        for frac in (0.0, 0.1, 0.5, 0.9):
            p = folder / f"sim_cut{frac}.h5"
            p.write_bytes(raw[: int(len(raw) * frac)])
            add("tdi", ["tdi", "X16-1", "--data", str(p), "-o", f"{o}/t.h5"])
        add("tdi", tb + ["-o", f"{o}/t.h5"], "ok")
        if hostile:
            hostile_cases(folder, fx, sim, add, o, scale)
    if hostile:
        cli_limit_cases(folder, fx, add, o)
    return cases, fx


def _quiet_main(argv):
    from tdialgebra.cli import main as _main

    with contextlib.redirect_stdout(io.StringIO()) as out, contextlib.redirect_stderr(io.StringIO()):
        code = _main([str(a) for a in argv])
    return code, out.getvalue()


def hostile_cases(folder, fx, sim, add, o, scale=1):
    """Issue 19: crafted measurement, lisaorbits and LISA Instrument files (every class of the issue and more)
    through the commands that read them; ``same:REF`` cases must succeed with the pristine file's result."""
    fixtures = Path(fx["cheb"]).parent
    ref_tdi = fixtures / "ref_tdi.h5"
    _quiet_main(["tdi", "X16-1", "--data", sim, "-o", ref_tdi])
    for label, path, expect in hostile_measurement_files(sim, folder / "hostile_m"):
        add("tdi-hostile", ["tdi", "X16-1", "--data", path, "-o", f"{o}/t.h5"],
            f"same:{ref_tdi}" if expect == "same" else expect)
    lo = fixtures / "lo.h5"
    _quiet_main(["orbit", "export", fx["cheb"], "--dt", "600", "-o", lo])
    ref_dt = fixtures / "ref_dt.json"
    code, text = _quiet_main(["dt", "alpha", "--orbit", lo, "--cadence", "3600", "--json"])
    ref_dt.write_text(text)
    orbits = hostile_lisaorbits_files(lo, folder / "hostile_o")
    for label, path, expect in orbits:
        add("dt-hostile", ["dt", "alpha", "--orbit", path, "--cadence", "3600", "--json"],
            f"same:{ref_dt}" if expect == "same" else expect)
    for label, path, expect in orbits[:: max(1, 4 // scale)]:  # the other readers of orbit files, on a sample
        add("simulate-hostile", ["simulate", "--orbit", path, "--duration", "1h", "--start", "700", "--fs", "0.1",
                                 "-o", f"{o}/s.h5"], "any" if expect != "refuse" else "refuse")
    li = make_instrument_file(sim, fixtures / "li.h5")
    ref_li = fixtures / "ref_li_tdi.h5"
    _quiet_main(["tdi", "X16-1", "--data", li, "--orbit", fx["cheb"], "-o", ref_li])
    for label, path, expect in hostile_instrument_files(li, folder / "hostile_i"):
        add("tdi-instrument", ["tdi", "X16-1", "--data", path, "--orbit", fx["cheb"], "-o", f"{o}/t.h5"],
            f"same:{ref_li}" if expect == "same" else expect)
    add("tdi-instrument", ["tdi", "X16-1", "--data", li, "--orbit", fx["cheb"], "-o", f"{o}/t.h5"], f"same:{ref_li}")
    for label, reader, path, expect in special_files(sim, lo, li, folder / "hostile_special", random.Random(19)):
        if reader == "orbit":
            add("dt-hostile", ["dt", "alpha", "--orbit", path, "--cadence", "3600", "--json"],
                f"same:{ref_dt}" if expect == "same" else expect)
        else:
            ref = ref_li if "li" in Path(path).stem.split("_")[0] else ref_tdi
            extra = ["--orbit", fx["cheb"]] if ref == ref_li else []
            add("tdi-hostile", ["tdi", "X16-1", "--data", path, *extra, "-o", f"{o}/t.h5"],
                f"same:{ref}" if expect == "same" else expect)
    add("tdi-hostile", ["tdi", "X16-1", "--data", sim, "-o", f"{o}/t.h5"], f"same:{ref_tdi}")


def cli_limit_cases(folder, fx, add, o):
    """Issue 19: the command-line classes (time-reversed trajectories, extension mismatches, identifiers, --top,
    --dt-table, empty output folders) and the resource bounds (--workers, --scheduler, campaign sizes, steps)."""
    from _synthetic import circular

    folder = Path(folder)
    rev = folder / "reversed_traj.npz"
    circular(np.arange(3 * DAY, -1.0, -3600.0), source="fuzz").save(rev)
    add("metrics", ["orbit", "metrics", rev])
    add("metrics", ["orbit", "metrics", rev, "--json"])
    for out in [f"{o}/x.npz", f"{o}/x", f"{o}/x.txt", "", fx["cheb"], str(folder / "adir.npz")]:
        add("export", ["orbit", "export", fx["cheb"], "--format", "lisaorbits", "-o", out])
    for a in HOSTILE_NUMBERS + ["0.5", "1e7"]:
        add("export", ["orbit", "export", fx["cheb"], "--dt", a, "-o", f"{o}/x.h5"])
    for a in ["nan", "inf", "1e300", "-1e300"]:
        add("export", ["orbit", "export", fx["cheb"], "--start", a, "-o", f"{o}/x.h5"])
        add("export", ["orbit", "export", fx["cheb"], "--duration", a, "-o", f"{o}/x.h5"])
    add("export", ["orbit", "export", fx["cheb"], "--shapiro", "earth," * 5000, "-o", f"{o}/x.h5"])
    add("export", ["orbit", "export", fx["cheb"], "--dt", "3600", "-o", f"{o}/x.h5"], "ok")
    for name in ["", "1abc", "x" * 10_000, "a b", "class", "None", "__import__('os')", "eta;rm", "\u00e9t\u00e4",
                 "x" * 65, "a-b", " eta"]:
        add("catalog", ["catalog", "export", "X16-1", "--var-name", name])
    for name in ["eta", "y", "_x1"]:
        add("catalog", ["catalog", "export", "X16-1", "--var-name", name], "ok")
    for a in ["0", "-1", "1e30", "99999999999", "abc", ""]:
        add("catalog", ["catalog", "rank", "--top", a])
    add("catalog", ["catalog", "rank", "--top", "3"], "ok")
    tables = {"list_of_numbers.json": b"[1, 2, 3]", "empty_list.json": b"[]", "object.json": b'{"name": "X16-1"}',
              "unknown_names.json": json.dumps([{"name": "nosuch", "max_abs_dt_s": 1e-8}]).encode(),
              "negative.json": json.dumps([{"name": "X16-1", "max_abs_dt_s": -1.0}]).encode(),
              "nan.json": b'[{"name": "X16-1", "max_abs_dt_s": NaN}]',
              "huge.json": json.dumps([{"name": "X16-1", "max_abs_dt_s": 1e300}]).encode(),
              "text_value.json": json.dumps([{"name": "X16-1", "max_abs_dt_s": "abc"}]).encode(),
              "bool_value.json": json.dumps([{"name": "X16-1", "max_abs_dt_s": True}]).encode(),
              "twice.json": json.dumps([{"name": "X16-1", "max_abs_dt_s": 1e-8}] * 2).encode(),
              "name_number.json": json.dumps([{"name": 5, "max_abs_dt_s": 1e-8}]).encode(),
              "other_columns.csv": b"a,b\n1,2\n", "empty.csv": b"", "header_only.csv": b"name,max_abs_dt_s\n",
              "latin1.csv": "name,max_abs_dt_s\n\xe9,1\n".encode("latin-1"), "binary.csv": bytes(range(256)) * 4,
              "elements.json": Path(fx["elements"]).read_bytes(), "checkpoint.json": Path(fx["checkpoint"]).read_bytes(),
              "deep.json": b"[" * 100_000 + b"]" * 100_000}
    for name, data in tables.items():
        p = folder / f"dt_table_{name}"
        p.write_bytes(data)
        add("catalog", ["catalog", "rank", "--by", "dt", "--dt-table", p])
    add("catalog", ["catalog", "rank", "--by", "dt", "--dt-table", str(folder)])
    good = folder / "dt_table_good.csv"
    good.write_text("name,max_abs_dt_s\nX16-1,1.5e-8\nalpha,1.1e-5\n")
    add("catalog", ["catalog", "rank", "--by", "dt", "--dt-table", good], "ok")
    for out in ["", " ", "\t"]:
        add("catalog", ["catalog", "build", "--output", out])
    sb = ["simulate", "--orbit", fx["cheb"], "--duration", "1h", "-o", f"{o}/s.h5"]
    for a in ["10000", "100000000", "0", "-1", "1e3", "abc"]:
        add("workers", sb + ["--workers", a])
        add("workers", ["tdi", "X16-1", "--data", str(Path(fx["cheb"]).parent / "sim.h5"), "-o", f"{o}/t.h5",
                        "--workers", a])
    for a in ["tcp://" + "a" * 10_000 + ":8786", "tcp://host:0", "tcp://host:99999", "tcp://:8786", "udp://x:1",
              "x" * 100_000, "", "tcp://h;rm -rf:1"]:
        add("workers", sb + ["--scheduler", a])
    cb = ["orbit", "campaign", "--sigma", "a=1 m", "-o", f"{o}/c.json", "--no-progress"]
    for opt_name, values in (("--n", ["1e12", "100000000", "1000001", "0", "-1", "abc"]),
                             ("--step", HOSTILE_NUMBERS + ["0.5", "1e5"]),
                             ("--years", HOSTILE_NUMBERS + ["16"]),
                             ("--batch", ["0", "-1", "100000", "1e9"]),
                             ("--workers", ["10000", "0"])):
        for a in values:
            add("campaign", cb + [opt_name, a])


# ------------------------------------------------------------------------------------------ running

def _digest(path):
    p = Path(path)
    if p.is_dir():
        return "dir"
    try:
        return hashlib.sha256(p.read_bytes()).hexdigest()
    except OSError:
        return None


def run(argv):
    """``tdialgebra.cli.main(argv)`` in-process: (exit status, stdout, stderr, traceback text or None)."""
    from tdialgebra.cli import main

    out, err = io.StringIO(), io.StringIO()
    tb = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code if isinstance(exc.code, int) else 2
        except Exception:  # noqa: BLE001 - a traceback is what the fuzz suite hunts for
            code, tb = None, traceback.format_exc()
    return code, out.getvalue(), err.getvalue(), tb


def classify(code, stdout, stderr, tb):
    """'refused' (exit 2, exactly one line on stderr, no traceback), 'ok' (exit 0) or a failure label."""
    if tb is not None or "Traceback" in stderr:
        return "traceback"
    if code == 2:
        lines = stderr.splitlines()
        if len(lines) == 1 and lines[0].startswith("tqtdi") and "error" in lines[0]:
            return "refused"
        return "refusal-not-one-line"
    if code == 0:
        return "ok"
    return f"exit-{code}"


def check_result(argv, stdout):
    """For a successful ``check --json``: the report agrees with an independent computation, else a message."""
    from tdialgebra.algebra.closure import closure_levels, closure_levels_symbolic
    from tdialgebra.algebra.loops import Loop
    from tdialgebra.algebra.operators import Combination

    report = json.loads(stdout)
    text = argv[1]
    if report["kind"] == "combination":
        comb = Combination.parse(text)
        if report["trivial"]:
            return None if not comb.terms else "reported trivial but has terms"
        if Combination.parse(report["y_ascii"]) != comb:
            return "y round trip differs"
        if report["levels"] != closure_levels_symbolic(comb):
            return "levels differ"
        return None
    loop = Loop.parse(text)
    if Loop.parse(report["loop"]) != loop:
        return "loop round trip differs"
    comb = Combination.from_loop(loop, report["anchor"])
    if report["trivial"]:
        return None if not comb.terms else "reported trivial but has terms"
    if not comb.terms:
        return "identically zero combination not reported trivial"
    if report["levels"] != closure_levels(loop):
        return "levels differ from closure_levels"
    if Combination.parse(report["y_ascii"]) != comb:
        return "y round trip differs"
    if loop.n_links <= 24 and report["levels"] != closure_levels_symbolic(comb):
        return "integer and symbolic closure levels disagree"
    return None


def _same_as_reference(argv, stdout, reference):
    """For a ``same:REF`` case: the output equals the pristine input's (the HDF5 ``tdi`` dataset, or the JSON)."""
    ref = Path(reference)
    if ref.suffix == ".json":
        want, got = json.loads(ref.read_text()), json.loads(stdout)
        return None if want == got else f"result differs from the pristine file's: {got} != {want}"
    import h5py

    target = Path(argv[argv.index("-o") + 1])
    with h5py.File(ref, "r") as a, h5py.File(target, "r") as b:
        if not np.array_equal(a["tdi"][()], b["tdi"][()], equal_nan=True):
            return "output differs from the pristine file's"
        if (a.attrs["valid_lo"], a.attrs["valid_hi"]) != (b.attrs["valid_lo"], b.attrs["valid_hi"]):
            return "valid span differs from the pristine file's"
    return None


def verify_ok(cmd, argv, stdout, out_dir, expect="ok"):
    """A successful run's result checked (None if correct, else a message)."""
    if cmd == "check":
        return check_result(argv, stdout)
    if "-o" in argv:
        target = Path(argv[argv.index("-o") + 1])
        if not target.is_file():
            return f"said ok but {target} was not written"
        if f"wrote {target}" not in stdout and f"written: {target}" not in stdout:
            return "did not name the file it wrote"
        stray = [p for p in target.parent.iterdir() if p.name.startswith(".tqtdi-tmp-")]
        if stray:
            return f"temporary files left: {stray}"
        if target.suffix == ".npz":
            with np.load(target, allow_pickle=False) as data:
                if "format" not in data.files:
                    return "output lacks its format tag"
    if expect.startswith("same:"):
        return _same_as_reference(argv, stdout, expect[5:])
    if cmd == "dt":
        if "max |Delta t|" not in stdout:
            return "no Delta t statistics"
    if cmd == "noise" and "Minimum required dt" not in stdout:
        return "no noise table"
    return None


def tally(cases, fx, out_dir, stop_on_failure=False):
    """Run every case; returns (counts, failures). Counts: tried, refused, correct, and every failure kind."""
    guarded = [fx[k] for k in ("traj", "cheb", "elements", "checkpoint", "old", "old_json")]
    sim = Path(fx["traj"]).parent / "sim.h5"
    if sim.exists():
        guarded.append(str(sim))
    before = {p: _digest(p) for p in guarded}
    counts = {"tried": 0, "refused": 0, "correct": 0}
    failures = []
    for cmd, argv, expect in cases:
        counts["tried"] += 1
        code, stdout, stderr, tb = run(argv)
        kind = classify(code, stdout, stderr, tb)
        problem = None
        if kind == "refused":
            if expect == "ok" or expect.startswith("same:"):
                problem = f"refused a valid invocation: {stderr.strip()}"
        elif kind == "ok":
            if expect == "refuse":
                problem = "accepted an invalid invocation"
            else:
                problem = verify_ok(cmd, argv, stdout, out_dir, expect)
        else:
            problem = kind + ": " + (tb or stderr)[-600:]
        after = {p: _digest(p) for p in guarded}
        if after != before:
            problem = (problem or "") + f" lost or changed file(s): {[p for p in guarded if after[p] != before[p]]}"
            before = after
        if problem:
            label = kind if kind not in ("refused", "ok") else "wrong-outcome"
            counts[label] = counts.get(label, 0) + 1
            failures.append((cmd, argv, problem[:800]))
            if stop_on_failure:
                break
        elif kind == "refused":
            counts["refused"] += 1
        else:
            counts["correct"] += 1
    marker = Path(out_dir).parent / MARKER
    if marker.exists():
        counts["code-execution"] = 1
        failures.append(("check", [], f"{marker} was created: user text was executed"))
    return counts, failures


def per_command(cases):
    counts = {}
    for cmd, _, _ in cases:
        counts[cmd] = counts.get(cmd, 0) + 1
    return counts


__all__ = ["make_fixtures", "invocations", "run", "classify", "tally", "per_command", "MARKER"]
