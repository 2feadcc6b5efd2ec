"""Atomic outputs: a file is either the old one or the complete new one, never a partial write.

Every writer of the toolkit writes through :func:`atomic_output`: the data go to a temporary file beside the
target (same directory, so the final rename is atomic on POSIX), which is flushed to disk and renamed onto the
target only when the writer has finished without error. On any exception the temporary file is removed and
the old target is untouched.

>>> import os, tempfile
>>> from pathlib import Path
>>> d = tempfile.mkdtemp()
>>> target = os.path.join(d, "out.txt")
>>> with atomic_output(target) as tmp:
...     with open(tmp, "w") as fh:
...         _ = fh.write("new")
>>> Path(target).read_text()
'new'
>>> sorted(os.listdir(d))
['out.txt']
"""

import contextlib
import os
import tempfile
from pathlib import Path

from orbits.errors import InputError

TEMP_PREFIX = ".tqtdi-tmp-"  # temporary files beside a target start with this


def _fsync(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def refuse_overwriting_inputs(output, inputs):
    """InputError if ``output`` is the same file as one of ``inputs`` (an output must never destroy an input)."""
    out = Path(output)
    for item in inputs:
        if item is None:
            continue
        p = Path(item)
        same = out.resolve() == p.resolve()
        if not same and out.exists() and p.exists():
            same = os.path.samefile(out, p)
        if same:
            raise InputError(f"output {str(output)!r} is also an input; write the result to another file")


@contextlib.contextmanager
def atomic_output(path, suffix=None, inputs=()):
    """Yield a temporary path beside ``path``; rename it onto ``path`` when the block succeeds.

    suffix : the temporary file's extension (default: the target's, so writers that add an extension, such as
        ``numpy.savez`` or matplotlib, see the one they expect).
    inputs : paths the output must not be (see :func:`refuse_overwriting_inputs`).
    """
    path = Path(path)
    refuse_overwriting_inputs(path, inputs)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=path.suffix if suffix is None else suffix, dir=directory)
    os.close(fd)
    try:
        yield tmp
        _fsync(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
