"""Atomic outputs: a file is either the old one or the complete new one, never a partial write.

Every writer of the toolkit writes through :func:`atomic_output`: the data go to a temporary file beside the
target (same directory, so the final rename is atomic on POSIX), which is flushed to disk and renamed onto the
target only when the writer has finished without error. On any exception the temporary file is removed and
the old target is untouched.

Signals and kills (issue 10): a SIGTERM is turned into an exception by the command line's front door
(:func:`tdialgebra.cli.main`), so the ``except`` below removes the temporary file. A SIGKILL cannot be caught:
the old target is still intact (the rename had not happened), and the temporary file is left behind; its
name records the writer's process id and the target (``TEMP_PREFIX + "<pid>-<target name>-<random>"``), and
the next writer of the same target removes the temporary files of writers that are no longer running
(:func:`remove_stale_temporaries`). A write that fails (disk full, file-size limit: :data:`WRITE_ERRNOS`,
from the operating system or inside HDF5) becomes one ``OSError`` naming the target and the errno, the
temporary file is removed, and the failed writer's objects are abandoned (:data:`ABANDONED`).
Folders (``tqtdi reproduce``) are written by :func:`atomic_directory`: a fresh temporary folder beside the
target, swapped in whole at the end.

Permissions (issue 27). ``mkstemp`` and ``mkdtemp`` create owner-only temporaries (0600, 0700), which keeps a
half-written output private; just before the rename the file gets ``0666 & ~umask`` and the folder ``0777 &
~umask`` (:func:`permitted_mode`), the modes ``open`` and ``mkdir`` would have given: with the usual umask 022
colleagues can read the figures and tables, with 077 they stay private, as for any other tool.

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
import errno
import os
import re
import tempfile
from pathlib import Path

from orbits.base.errors import InputError

TEMP_PREFIX = ".tqtdi-tmp-"  # temporary files beside a target start with this
#: errno values that mean the write itself failed (disk full, file-size limit, quota, I/O error, read-only disk).
WRITE_ERRNOS = tuple(getattr(errno, name) for name in ("ENOSPC", "EFBIG", "EDQUOT", "EIO", "EROFS")
                     if hasattr(errno, name))
#: Exceptions of failed writes whose objects must never be released (issue 19): after a failed flush, h5py's
#: handles of the temporary file are in a state where releasing them (garbage collection) crashes the process
#: (segmentation fault). They are kept alive here, and the command line ends with ``os._exit`` when this list is
#: not empty (:func:`tdialgebra.cli.console`); the temporary file itself is removed.
ABANDONED = []
_ERRNO_IN_TEXT = re.compile(r"errno\s*=\s*(\d+)")


def write_errno(exc):
    """The errno of ``exc`` if it (or an exception it was raised from or during) is a failed write: an OSError
    with one of :data:`WRITE_ERRNOS`, or an HDF5 error whose text names one (``errno = 28``); else None."""
    seen = 0
    while exc is not None and seen < 20:
        code = getattr(exc, "errno", None)
        if code is None and isinstance(exc, (OSError, RuntimeError)) and not isinstance(exc, InputError):
            m = _ERRNO_IN_TEXT.search(str(exc))  # h5py's errors carry HDF5's text, not an errno attribute
            code = int(m.group(1)) if m else None
        if code in WRITE_ERRNOS:
            return code
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return None


def current_umask():
    """The process's umask, read without changing it where the system says it (Linux ``/proc/self/status``),
    else by setting and restoring it."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    old = os.umask(0o077)
    os.umask(old)
    return old


def permitted_mode(directory=False):
    """The mode a new file (0666) or folder (0777) gets under the current umask."""
    return (0o777 if directory else 0o666) & ~current_umask()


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
        if not isinstance(item, (str, os.PathLike)):
            continue  # not a path (None: no such input)
        p = Path(item)
        try:
            same = out.resolve() == p.resolve()
        except (RuntimeError, OSError):  # a loop of symbolic links (RuntimeError before Python 3.13)
            raise InputError(f"{str(output)!r} or {str(item)!r} is a loop of symbolic links; allowed: files") from None
        if not same and out.exists() and p.exists():
            same = os.path.samefile(out, p)
        if same:
            raise InputError(f"output {str(output)!r} is also an input; write the result to another file")


def _pid_alive(pid):
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def _temp_prefix(path):
    return f"{TEMP_PREFIX}{os.getpid()}-{path.name}-"


def remove_stale_temporaries(path):
    """Remove the temporary files (or folders) beside ``path`` left by writers of ``path`` that were killed.

    Only names ``TEMP_PREFIX + "<pid>-<name of path>-..."`` whose process ``<pid>`` no longer runs are removed;
    another live writer's temporary file is never touched. Returns the removed paths.
    """
    import shutil

    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    removed = []
    try:
        names = os.listdir(directory)
    except OSError:
        return removed
    for name in names:
        if not name.startswith(TEMP_PREFIX):
            continue
        pid_text, sep, rest = name[len(TEMP_PREFIX):].partition("-")
        if not sep or not pid_text.isdigit() or not rest.startswith(path.name + "-"):
            continue
        if _pid_alive(int(pid_text)):
            continue
        stale = directory / name
        with contextlib.suppress(OSError):
            if stale.is_dir() and not stale.is_symlink():
                shutil.rmtree(stale)
            else:
                stale.unlink()
            removed.append(stale)
    return removed


@contextlib.contextmanager
def atomic_output(path, suffix=None, inputs=()):
    """Yield a temporary path beside ``path``; rename it onto ``path`` when the block succeeds.

    suffix : the temporary file's extension (default: the target's, so writers that add an extension, such as
        ``numpy.savez`` or matplotlib, see the one they expect).
    inputs : paths the output must not be (see :func:`refuse_overwriting_inputs`).

    Stale temporary files of killed writers of the same target are removed first
    (:func:`remove_stale_temporaries`).
    """
    path = Path(path)
    refuse_overwriting_inputs(path, inputs)
    directory = path.parent if str(path.parent) else Path(".")
    remove_stale_temporaries(path)
    fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(path), suffix=path.suffix if suffix is None else suffix,
                               dir=directory)
    os.close(fd)
    try:
        yield tmp
        _fsync(tmp)
        os.chmod(tmp, permitted_mode())  # the temporary is 0600: the output gets what the umask allows
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        code = write_errno(exc)
        if code is None:
            raise
        ABANDONED.append(exc)  # keeps the writer's (possibly broken) file handles alive: see ABANDONED
        raise OSError(code, f"cannot write the output ({os.strerror(code)}, errno {code} "
                            f"{errno.errorcode.get(code, '')}); the old file, if any, is intact", str(path)) from None


def _exchange(a, b):
    """Atomically swap two paths (Linux ``renameat2(RENAME_EXCHANGE)``); False where unsupported."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0


@contextlib.contextmanager
def atomic_directory(path):
    """Yield a fresh temporary folder beside ``path``; when the block succeeds it replaces ``path`` whole.

    An existing folder ``path`` is swapped out in one atomic exchange where the system has one (Linux), else by
    two renames (the old folder is kept under a temporary name until the new one is in place), and then
    removed: ``path`` is never half old, half new. On any exception the temporary folder is removed and
    ``path`` is untouched.
    """
    import shutil

    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"output folder {str(path)!r} exists and is not a folder")
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise InputError(f"output folder {str(path)!r}: directory {str(directory)!r} does not exist")
    remove_stale_temporaries(path)
    tmp = Path(tempfile.mkdtemp(prefix=_temp_prefix(path), dir=directory))
    try:
        yield tmp
        os.chmod(tmp, permitted_mode(directory=True))  # mkdtemp's 0700 -> what the umask allows
        if not path.exists():
            os.rename(tmp, path)
        elif _exchange(tmp, path):
            shutil.rmtree(tmp, ignore_errors=True)  # tmp now holds the old folder
        else:
            old = Path(tempfile.mkdtemp(prefix=_temp_prefix(path), dir=directory))
            os.rmdir(old)
            os.rename(path, old)
            try:
                os.rename(tmp, path)
            except BaseException:
                os.rename(old, path)
                raise
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
