"""The layers of ARCHITECTURE.md hold: no import cycle (file and package level), each layer imports only
layers below it, and the import-linter contract in pyproject.toml fails on a forbidden import."""

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Bottom to top; a module belongs to the longest prefix that matches it.
LAYERS = ["orbits.base", "orbits", "tdialgebra.algebra", "tdialgebra.evaluation", "tdialgebra.io", "tdialgebra.workflows",
          "tdialgebra.api", "tdialgebra.cli"]
BASE, ORBITS, ALGEBRA, EVALUATION = range(4)
SHARED = {"orbits.links"}  # the piece of the orbit physics layer that algebra and evaluation may use (and the base)


def _modules():
    mods = {}
    for top in ("orbits", "tdialgebra"):
        for path in (ROOT / top).rglob("*.py"):
            name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            mods[name.removesuffix(".__init__")] = path
    return mods


def _edges(mods):
    edges = {m: set() for m in mods}
    for m, path in mods.items():
        pkg = m if path.name == "__init__.py" else m.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                    base = ".".join(parts + ([base] if base else []))
                names = [f"{base}.{a.name}" for a in node.names] + [base]
            else:
                continue
            for n in names:
                while n and n not in mods:
                    n = n.rpartition(".")[0]
                if n and n != m:
                    edges[m].add(n)
    return edges


def _layer(module):
    """The layer of the longest prefix that matches (``orbits.base.errors`` is the base, not ``orbits``)."""
    found = [i for i, layer in enumerate(LAYERS) if module == layer or module.startswith(layer + ".")]
    # None: the tdialgebra package itself, the public names of tdialgebra.api (test_root_packages_are_facades)
    return max(found, key=lambda i: len(LAYERS[i])) if found else None


def test_no_import_cycle_between_files():
    edges = _edges(_modules())
    state = {}

    def visit(v, path):
        state[v] = 1
        for w in edges[v]:
            if state.get(w) == 1:
                pytest.fail("import cycle: " + " -> ".join(path[path.index(w):] + [w]))
            if w not in state:
                visit(w, path + [w])
        state[v] = 2

    for v in edges:
        if v not in state:
            visit(v, [v])


def test_each_layer_imports_only_layers_below():
    bad = []
    for src, targets in _edges(_modules()).items():
        for dst in targets:
            ls, ld = _layer(src), _layer(dst)
            if ls is None or ld is None:
                continue
            if ld > ls:
                bad.append(f"{src} -> {dst}")
            if ls in (ALGEBRA, EVALUATION) and ld == ORBITS and dst not in SHARED:
                bad.append(f"{src} -> {dst} (only the shared base and {sorted(SHARED)} of orbits)")
    assert not bad, bad


def test_the_shared_base_imports_nothing_else_of_ours():
    """orbits.base is the bottom: the orbit physics imports it, never the other way (issue 28 item 2)."""
    edges = _edges(_modules())
    up = [(m, d) for m, targets in edges.items() if _layer(m) == BASE for d in targets if _layer(d) != BASE]
    assert not up, up
    assert any(_layer(m) == ORBITS and any(_layer(d) == BASE for d in t) for m, t in edges.items())


def test_import_linter_contract_breaks_on_a_forbidden_import(tmp_path):
    lint = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which("lint-imports")
    if lint is None:
        pytest.skip("import-linter is not installed (it is in the test extra)")
    for item in ("orbits", "tdialgebra", "pyproject.toml"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp_path / item)
    env = {"PYTHONPATH": str(tmp_path), "PATH": str(Path(sys.executable).parent)}
    good = subprocess.run([lint], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert good.returncode == 0, good.stdout[-2000:]
    with open(tmp_path / "orbits" / "constants.py", "a") as fh:  # orbits reaching up into the application
        fh.write("\nimport tdialgebra.cli  # noqa\n")
    broken = subprocess.run([lint], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert broken.returncode != 0 and "BROKEN" in broken.stdout


def test_root_packages_are_facades():
    """``import tdialgebra`` / ``import orbits`` load only the lazy tables; every table entry names a library
    module of the right layer (the public API never reaches into the application)."""
    edges = _edges(_modules())
    assert edges["tdialgebra"] <= {"tdialgebra.api", "orbits.base.lazy"}, edges["tdialgebra"]
    assert edges["orbits"] <= {"orbits.base.lazy"}, edges["orbits"]
    assert not [m for m, targets in edges.items() if "tdialgebra" in targets], "a module imports the root package"
    import orbits
    from tdialgebra import api

    assert all(target.startswith("orbits.") for target in orbits.EXPORTS.values())
    for name, target in api.TDIALGEBRA_EXPORTS.items():
        layer = _layer(target.partition(":")[0])
        assert layer is not None and BASE <= layer < LAYERS.index("tdialgebra.api"), (name, target)
    # the TYPE_CHECKING imports (the edges lint-imports and the tests above see) are the table
    assert {m for m in edges["tdialgebra.api"] if m.startswith("tdialgebra.")} == {
        t.partition(":")[0] for t in api.TDIALGEBRA_EXPORTS.values()}
