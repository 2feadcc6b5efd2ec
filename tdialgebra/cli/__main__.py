"""``python -m tdialgebra.cli``: the same front door as the ``tqtdi`` script (Ctrl-C while importing: exit 130)."""

import sys

try:
    from tdialgebra.cli import console
except KeyboardInterrupt:
    print("tqtdi: interrupted", file=sys.stderr)
    sys.exit(130)

console()
