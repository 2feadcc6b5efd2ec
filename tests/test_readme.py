"""README is a front door a newcomer reads in two minutes (issue 28 item 3), and everything it shows is true:
the two commands are there (``.ci/run`` reads the test command), every command of the tour exists, its Python
example runs, its links and its figure exist."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```([a-z]*)\n(.*?)```", README, re.S)


def test_readme_is_short():
    assert len(README.splitlines()) <= 150


def test_the_two_commands():
    shell = [b for lang, b in BLOCKS if not lang]
    assert any("pip install" in b and "tqtdi reproduce" in b for b in shell)
    tests = [b for b in shell if "pytest" in b]
    assert tests and "pip install" in tests[0]  # the block .ci/run runs


def test_every_link_and_image_exists():
    targets = re.findall(r"\]\(([^)#]+)\)", README)
    assert targets
    for target in targets:
        if not target.startswith("http"):
            assert (ROOT / target).is_file(), target


def test_every_line_of_the_tour_parses():
    """Each ``tqtdi ...`` of the tour is a real command with real options (parsed by the real parser, not run)."""
    import shlex

    from tdialgebra.cli import build_parser

    tour = next(b for lang, b in BLOCKS if not lang and b.count("tqtdi ") > 5)
    calls = [c.strip() for line in tour.splitlines() for c in line.split("#")[0].split(" ; ") if c.strip()]
    assert len(calls) > 10
    for call in calls:
        argv = shlex.split(call)
        assert argv[0] == "tqtdi", call
        try:
            build_parser(argv[1:]).parse_args(argv[1:])
        except SystemExit as exc:
            raise AssertionError(f"README's {call!r} does not parse") from exc


def test_the_python_example_runs():
    code = next(b for lang, b in BLOCKS if lang == "python")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    max_abs, levels = out.stdout.splitlines()[:2]
    assert 0 < float(max_abs) < 1e-9  # X16-1 on breathing arms: second generation
    assert "'Ldot3': True" in levels and "'Ldot6': False" in levels  # alpha12-1 closes at Ldot3, not Ldot6 (docs/design.md, Closure levels)
