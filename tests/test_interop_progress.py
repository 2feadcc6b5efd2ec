"""Progress bars through tqdm (issue 13, part 5): the same interface, off when stderr is not a terminal."""

import io

from orbits.base.progress import Progress
from tdialgebra.cli import build_parser


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_forced_bar_draws_label_count_and_status():
    out = io.StringIO()
    with Progress(4, "work", enabled=True, stream=out, min_interval=0) as bar:
        for k in range(4):
            bar.update(1, status=f"best {k}")
    text = out.getvalue()
    assert "work" in text and "4/4" in text and "best 3" in text
    assert bar.done == 4 and bar.status == "best 3"


def test_automatic_off_when_not_a_terminal_and_on_when_it_is():
    pipe = io.StringIO()
    with Progress(10, "quiet", stream=pipe) as bar:
        bar.update(10)
    assert pipe.getvalue() == "" and bar.done == 10 and not bar.enabled
    tty = _Tty()
    with Progress(10, "loud", stream=tty, min_interval=0) as bar:
        bar.update(3)
        bar.update(30)  # clipped at the total
    assert "loud" in tty.getvalue() and bar.done == 10


def test_disabled_bar_keeps_counting():
    with Progress(0, enabled=False) as bar:  # a total of 0 counts as 1
        bar.update(5)
    assert (bar.total, bar.done) == (1, 1)


def test_commands_with_a_bar_take_no_progress_and_keep_progress():
    parser = build_parser()
    for argv in (["dt", "--all", "--orbit", "o.npz"], ["orbit", "export", "o.npz", "-o", "x.h5"],
                 ["orbit", "integrate", "-o", "x.npz"], ["simulate", "--orbit", "o.npz", "-o", "s.h5"],
                 ["tdi", "X", "--data", "s.h5", "-o", "t.h5"]):
        args = parser.parse_args(argv + ["--no-progress"])
        assert args.no_progress is True
    assert parser.parse_args(["dt", "--all", "--orbit", "o.npz", "--progress"]).progress is True
    assert parser.parse_args(["orbit", "export", "o.npz", "-o", "x.h5", "--progress"]).progress is True
    assert parser.parse_args(["tdi", "X", "--data", "s.h5", "-o", "t.h5", "--progress"]).progress is True
    assert parser.parse_args(["orbit", "optimize", "-o", "x.json", "--no-progress"]).progress is False  # its own on/off flag
