"""The realisation spread of X16-1 when one cancelled noise is on alone (laser, reciprocal backlink): the numbers
behind tests/test_instrument_vs_lisainstrument.py's ``CANCELLED`` rule.

Same harness as that test (tests/_lisa_compare.py: 20 min at 4 Hz on the flexing TianQin orbit, Welch segments
of 512, X16-1 by tqtdi): the median PSD ratio of ours (seeds 8 .. 11) against LISA Instrument's seed 7, LISA
Instrument against itself (seeds 9, 10 against 7) and ours against itself (9 .. 11 against 8).

    python benchmarks/x16_cancelled_spread.py laser
    python benchmarks/x16_cancelled_spread.py reciprocal_backlink

Measured 2026-12-23 (quiet 2-core machine): laser: ours/LISA 1.107, 0.692, 0.673, 1.324; LISA/LISA 0.423, 0.511;
ours/ours 0.663, 0.634, 1.207. Reciprocal backlink: ours/LISA 0.812, 0.834, 0.960, 0.695; LISA/LISA 0.653,
1.433; ours/ours 1.072, 1.237, 0.881. The medians' estimated sigma is 0.02 .. 0.08.
"""

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


def main(noise):
    import _lisa_compare as lc
    from _interop import write_flexing_orbit

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        orbit = write_flexing_orbit(d / "orbit.h5", hours=0.7)
        n = 4800
        lisa, ours = {}, {}
        for s in (7, 9, 10):
            lc.run_lisa(orbit, d / f"l{s}.h5", n, s, (noise,))
            lisa[s] = lc.x16_tqtdi(d / f"l{s}.h5")
        for s in (8, 9, 10, 11):
            lc.run_ours(orbit, d / f"o{s}.h5", n, s, (noise,))
            ours[s] = lc.x16_tqtdi(d / f"o{s}.h5")

        def med(a, b):
            m = min(a.size, b.size)
            st = lc.compare(lc.single(a[:m]), lc.single(b[:m]), 512)
            return round(st["median"], 3), round(st["median_sigma"], 3)

        print(noise, "ours (seed) / LISA 7:", {s: med(ours[s], lisa[7]) for s in ours})
        print(noise, "LISA (seed) / LISA 7:", {s: med(lisa[s], lisa[7]) for s in (9, 10)})
        print(noise, "ours (seed) / ours 8:", {s: med(ours[s], ours[8]) for s in (9, 10, 11)})


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "laser")
