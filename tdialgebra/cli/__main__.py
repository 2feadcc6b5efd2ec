"""``python -m tdialgebra.cli``: the same front door as the ``tqtdi`` script."""

import sys

from tdialgebra.cli import main

sys.exit(main())
