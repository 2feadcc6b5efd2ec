"""The public API (tdialgebra.api, orbits): every name exists, is documented, loads lazily; the table and
its TYPE_CHECKING imports agree; renamed names warn."""

import ast
import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import orbits
import tdialgebra
from orbits.base.lazy import attach
from tdialgebra import api

ROOT = Path(__file__).resolve().parents[1]
#: What issue 20 asks the API to cover, by the names a user reaches for (a name missing here fails).
CAPABILITIES = {
    "orbits": ["integrate_orbit", "load_elements", "preset", "KeplerElements", "ForceModel", "ChebyshevOrbit", "LightTimes",
               "requirements_report", "armlength_variations", "breathing_angles", "range_rates", "run_campaign"],
    "loops and combinations": ["Loop", "Combination", "closure_levels", "closure_report", "leading_residual",
                               "count_loops", "enumerate_loops", "splice_family"],
    "catalog": ["load_catalog", "find_entry", "build_catalogs", "export_pytdi", "pytdi_combination"],
    "Delta t": ["delta_t_series", "delta_t_table", "compile_loop", "load_provider", "sample_times", "statistics"],
    "noise and sensitivity": ["noise_table", "required_dt_minimum", "secondary_psd", "sensitivity_of", "Geometry",
                              "orbit_geometry", "response_matrix"],
    "time domain": ["SimulationConfig", "simulate", "apply_combination", "Processor", "write_measurements",
                    "open_measurements", "read_tdi", "write_tdi"],
    "LISA formats": ["write_lisaorbits", "load_lisaorbits", "read_instrument", "process_instrument", "parse_pytdi_string"],
    "sky position": ["direction_response", "direction_amplitudes", "noise_psd", "source_frame"],
    "gravitational waves": ["GalacticBinary", "StrainTable", "load_sources", "verification_binaries", "link_responses",
                            "LinkSignal", "load_positions", "write_gw_file", "read_gw_file"],
    "SNR": ["snr_track", "accumulate_snr", "Track", "snr_time_domain"],
}


@pytest.mark.parametrize("package", [orbits, tdialgebra, api], ids=lambda m: m.__name__)
def test_every_public_name_resolves_and_is_documented(package):
    assert package.__all__ == sorted(package.__all__) and len(package.__all__) >= 30
    for name in package.__all__:
        obj = getattr(package, name)
        assert name in dir(package)
        if inspect.isclass(obj) or inspect.isroutine(obj):
            doc = inspect.getdoc(obj) or ""
            assert len(doc.split()) >= 5, f"{package.__name__}.{name} has no docstring"
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        package.not_a_name


def test_the_api_covers_every_capability():
    missing = {what: [n for n in names if n not in tdialgebra.__all__] for what, names in CAPABILITIES.items()}
    assert not any(missing.values()), missing
    assert set(orbits.__all__) <= set(tdialgebra.__all__)
    from orbits.integrate import integrate

    assert tdialgebra.integrate_orbit is orbits.integrate_orbit is integrate


def test_gw_and_snr_names_are_the_modules_objects():
    """The GW and SNR names are the objects the commands use (tqtdi gw-response, snr, sensitivity --sky)."""
    from tdialgebra.evaluation import sensitivity, snr
    from tdialgebra.evaluation.gw import response, sources
    from tdialgebra.io import gwfile, gwsources

    assert tdialgebra.accumulate_snr is snr.accumulate and tdialgebra.snr_track is snr.snr_track
    assert tdialgebra.noise_psd is sensitivity.noise_psd  # the frequency-domain one (item, geometry, f)
    assert tdialgebra.link_responses is response.link_responses and tdialgebra.GalacticBinary is sources.GalacticBinary
    assert tdialgebra.write_gw_file is gwfile.write_gw_file and tdialgebra.load_sources is gwsources.load_sources
    [vb] = tdialgebra.load_sources("vb:J0806")
    assert vb == tdialgebra.verification_binary("J0806") == tdialgebra.verification_binaries()[0]


@pytest.mark.parametrize("package", [orbits, tdialgebra], ids=lambda m: m.__name__)
def test_no_public_name_is_a_submodule(package):
    """A public name that is also a submodule's name would be replaced by the module once it is imported."""
    import pkgutil

    clash = {info.name for info in pkgutil.iter_modules(package.__path__)} & set(package.__all__)
    assert not clash, clash


def test_type_checking_imports_equal_the_table():
    """The imports lint-imports and tests/test_layers.py see are exactly the names served at run time."""
    tree = ast.parse((ROOT / "tdialgebra" / "api.py").read_text(encoding="utf-8"))
    block = next(node for node in tree.body if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING")
    imported = {}
    for node in block.body:
        for alias in node.names:
            imported[alias.asname or alias.name] = (node.module if alias.asname is None
                                                    else f"{node.module}:{alias.name}")
    assert imported == api.TDIALGEBRA_EXPORTS


def test_import_is_lazy():
    """``import tdialgebra`` and ``import orbits`` load no numerical module; the first use loads its module."""
    code = ("import sys, tdialgebra, orbits\n"
            "heavy = [m for m in sys.modules if m.split('.')[0] in ('numba', 'sympy', 'h5py', 'scipy', 'numpy')\n"
            "         or m.startswith(('tdialgebra.io', 'tdialgebra.evaluation', 'tdialgebra.algebra', 'orbits.integrate'))]\n"
            "assert not heavy, heavy\n"
            "tdialgebra.Loop\n"
            "assert 'tdialgebra.algebra.loops' in sys.modules and 'tdialgebra.io.catalog' not in sys.modules\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr


def test_renamed_names_warn():
    namespace = {"__name__": "demo"}
    getattr_, dir_, all_ = attach(namespace, {"sqrt": "math"}, {"square_root": ("sqrt", "0.2")})
    with pytest.warns(DeprecationWarning, match=r"demo.square_root is deprecated since 0.2; use demo.sqrt"):
        assert getattr_("square_root")(9.0) == 3.0
    assert all_ == ["sqrt"] and "square_root" not in dir_()


def test_cli_commands_are_library_calls(tmp_path, capsys):
    """What ``tqtdi check`` and ``tqtdi noise`` print is what the API returns."""
    import json

    from tdialgebra.cli import main

    assert main(["check", "->213 <-2'1'3'", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == json.loads(json.dumps(tdialgebra.closure_report("->213 <-2'1'3'")))
    assert main(["noise", "X16-1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == json.loads(json.dumps(tdialgebra.noise_table(["X16-1"])))
