"""``tqtdi check`` through the front door: text, --json, and one-line errors with exit status 2."""

import json

import pytest

from tdialgebra.cli import main


def test_check_json_alpha12_1(capsys):
    assert main(["check", "->213[3'1'2' <-312]2'1'3'", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["loop"] == "->213[3'1'2' <-312]2'1'3'"
    assert report["anchor"] == 6 and report["n_links"] == 12 and report["n_beams"] == 2
    assert report["y"].startswith("y_{23;133'1'2'} + y_{12;33'1'2'}")
    assert report["levels"] == {"spatial": True, "L3": True, "L6": True, "Ldot3": True, "Ldot6": False}
    assert report["highest"] == "Ldot3"
    assert report["residual"]["six_links"]["order"] == 1
    assert report["residual"]["three_arms"]["order"] == 2


def test_check_text_with_anchor_and_unicode(capsys):
    assert main(["check", "\u2192213 \u21902\u20321\u20323\u2032", "--anchor", "3"]) == 0
    out = capsys.readouterr().out
    assert "->213 <-2'1'3'" in out
    assert "y_{23;13} + y_{12;3} + y_{31} - y_{21} - y_{13;2'} - y_{32;1'2'}" in out
    assert "passes:    spatial, L3\n" in out
    assert "order 0: L1 - L1' + L2 - L2' + L3 - L3'" in out


def test_check_y_expression(capsys):
    assert main(["check", "y_{12,2} + y_{23,3} + y_{31,1} - y_{13,3} - y_{21,1} - y_{32,2}", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["kind"] == "combination" and report["highest"] == "L3"


@pytest.mark.parametrize("argv, needle", [
    (["check", "->213[3'1'2' <-31]2'1'3'"], "step 9 (link 2', backward) starts at S1 but the path is at S3 at position 18"),
    (["check", "->21x"], "unexpected character 'x'"), (["check", "->21x"], "at position 4 of '->21x'"),
    (["check", "->213 <-2'1'3'", "--anchor", "9"], "anchor event 9 out of range"),
    (["check", "y_{23;14}"], "position 7"),
])
def test_check_errors_one_line_exit_2(capsys, argv, needle):
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tqtdi: error: ") and needle in lines[0]


def test_check_bad_option_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(["check", "->213 <-2'1'3'", "--anchor", "x"])
    assert info.value.code == 2
