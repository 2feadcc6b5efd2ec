"""``tqtdi`` in the test's process with its output captured: (exit status, stderr, stdout)."""

import contextlib
import io

from tdialgebra.cli import main


def run_cli(argv):
    """Run ``tqtdi argv`` (any path-like arguments as strings); (exit status, stderr text, stdout text)."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = main([str(a) for a in argv])
    return code, err.getvalue(), out.getvalue()
