"""Size and time estimates before long work (issue 27): said first, refused past a documented limit unless asked.

Part of ``tdialgebra.cli``. ``tqtdi simulate`` and ``tqtdi gw-response`` compute what they will write (bytes) and,
for the GW response, how long it will take (source-samples at the measured rate), before any work:

- an output above :data:`ANNOUNCE_BYTES` or work above :data:`ANNOUNCE_S` is announced on stderr (one line);
- an output above :data:`LARGE_OUTPUT_BYTES` needs ``--allow-large``, work above :data:`LONG_WORK_S`
  ``--allow-long`` (the message gives the estimate and the option);
- an output larger than the free space of its folder is refused whatever the options (a full disk would fail
  the write after the work: the old file stays, the time is lost).

The limits: 2 GB is 120 days of ``tqtdi simulate`` at 4 Hz (six float64 links: 48 bytes per sample) or a day at
482 Hz; 10 minutes of GW response is 1.6e9 source-samples at benchmarks/bench_gw.py's 2.6e6 per second: 100
binaries over 45 days at 4 Hz, or 100,000 over 65 minutes.
"""

import shutil
import sys
from pathlib import Path

from orbits.base.errors import InputError

#: Outputs above this many bytes need ``--allow-large``.
LARGE_OUTPUT_BYTES = 2e9
#: Outputs above this many bytes are announced before the work.
ANNOUNCE_BYTES = 1e8
#: Work above this many seconds (estimated) needs ``--allow-long``.
LONG_WORK_S = 600.0
#: Work above this many seconds (estimated) is announced before it starts.
ANNOUNCE_S = 60.0


def _gb(nbytes):
    return f"{nbytes / 1e9:.3g} GB" if nbytes >= 1e9 else f"{nbytes / 1e6:.3g} MB"


def _duration(seconds):
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def check_output_size(nbytes, output, how, command, allow=False):
    """Announce, bound and fit on disk an output of ``nbytes`` (``how``: how the size was computed)."""
    folder = Path(output).parent if str(Path(output).parent) else Path(".")
    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        free = None
    if free is not None and nbytes > free:
        raise InputError(f"{command} would write about {_gb(nbytes)} ({how}) but {str(folder)!r} has {_gb(free)} "
                         "free; allowed: an output that fits (shorten --duration or lower --fs)")
    if nbytes > LARGE_OUTPUT_BYTES and not allow:
        raise InputError(f"{command} would write about {_gb(nbytes)} ({how}); allowed without --allow-large: at most "
                         f"{_gb(LARGE_OUTPUT_BYTES)} (shorten --duration or lower --fs, or give --allow-large)")
    if nbytes > ANNOUNCE_BYTES:
        print(f"{command}: writing about {_gb(nbytes)} ({how})", file=sys.stderr, flush=True)


def check_work_time(seconds, how, command, allow=False):
    """Announce and bound work estimated at ``seconds`` (``how``: how it was estimated)."""
    if seconds > LONG_WORK_S and not allow:
        raise InputError(f"{command} would take about {_duration(seconds)} ({how}); allowed without --allow-long: at "
                         f"most {_duration(LONG_WORK_S)} (fewer sources, shorten --duration or lower --fs, or give "
                         "--allow-long)")
    if seconds > ANNOUNCE_S:
        print(f"{command}: about {_duration(seconds)} of work ({how})", file=sys.stderr, flush=True)


__all__ = ["check_output_size", "check_work_time", "LARGE_OUTPUT_BYTES", "LONG_WORK_S"]
