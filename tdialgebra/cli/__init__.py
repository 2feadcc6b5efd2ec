"""The application layer: the ``tqtdi`` command line, ``reproduce`` and the figures. No library module imports it.

One front door, sub-commands registered by the modules of this package that own them.

Each command module exposes ``register(subparsers)`` adding its parsers with ``set_defaults(func=...)``;
``func(args)`` returns an exit status. Bad input raises :class:`orbits.base.errors.InputError`, printed as
one line on stderr with exit status 2; so is an operating-system error on a named file (an output path in a
missing directory, a file without permission), wherever in a command it arises.

The front door is the one place that turns every way a command can end into one line and an exit status
(issue 10), so every command, present and future, inherits it:

* bad input (:class:`orbits.base.errors.InputError`, validators in :mod:`orbits.base.validate`): exit 2;
* input too deep or too large for the machine (``RecursionError``, ``MemoryError``): one line, exit 2;
* Ctrl-C at any moment, start-up (parser and command imports) included: ``tqtdi: interrupted``, exit 130;
* SIGTERM: :func:`main` installs a handler that raises :class:`Terminated` (a ``KeyboardInterrupt``), so
  every ``with atomic_output(...)`` block removes its temporary file and leaves the old output intact;
  ``tqtdi: terminated``, exit 143;
* an interrupt wrapped by a compiled kernel (numba's ``SystemError ... returned a result with an exception
  set``, whose cause or context is the KeyboardInterrupt): 130 or 143 all the same (:func:`interrupt_in_chain`);
* a failed write (disk full, file-size limit): one line naming the output and the errno, exit 2, the old
  file intact (:func:`orbits.base.atomic.atomic_output`);
* anything else is a bug: one line ``tqtdi: internal error: ...``, exit 70 (set ``TQTDI_DEBUG=1`` for the
  traceback).
"""

import argparse
import importlib
import os
import re
import signal
import sys

from orbits.base.errors import InputError

# The modules that register the commands, in the order ``tqtdi --help`` lists them. Modules that are not
# written yet are skipped, so the front door works at every stage of the project.
TOP_LEVEL_COMMANDS = [
    "tdialgebra.cli.check",
    "tdialgebra.cli.catalog",
    "tdialgebra.cli.dt",
    "tdialgebra.cli.reproduce",
    "tdialgebra.cli.timedomain",
    "tdialgebra.cli.sensitivity",
    "tdialgebra.cli.gw",
    "tdialgebra.cli.snr",
]
ORBIT_COMMANDS = [
    "tdialgebra.cli.orbit_integrate",
    "tdialgebra.cli.orbit_metrics",
    "tdialgebra.cli.orbit_fit",
    "tdialgebra.cli.orbit_export",
    "tdialgebra.cli.orbit_campaign",
]
# Which module registers each command word: a command imports only its own module (and what that needs), so
# ``tqtdi --version`` or ``tqtdi orbit export`` does not load sympy, numba and the catalogs first (2.4 s of CPU
# before any work). tests/test_cli_frontdoor.py checks these tables against what the modules register.
COMMAND_MODULES = {
    "check": "tdialgebra.cli.check",
    "enumerate": "tdialgebra.cli.catalog",
    "catalog": "tdialgebra.cli.catalog",
    "dt": "tdialgebra.cli.dt",
    "noise": "tdialgebra.cli.dt",
    "reproduce": "tdialgebra.cli.reproduce",
    "simulate": "tdialgebra.cli.timedomain",
    "tdi": "tdialgebra.cli.timedomain",
    "sensitivity": "tdialgebra.cli.sensitivity",
    "gw-response": "tdialgebra.cli.gw",
    "snr": "tdialgebra.cli.snr",
}
ORBIT_COMMAND_MODULES = {
    "integrate": "tdialgebra.cli.orbit_integrate",
    "metrics": "tdialgebra.cli.orbit_metrics",
    "optimize": "tdialgebra.cli.orbit_metrics",
    "fit": "tdialgebra.cli.orbit_fit",
    "lighttimes": "tdialgebra.cli.orbit_fit",
    "spk": "tdialgebra.cli.orbit_fit",
    "export": "tdialgebra.cli.orbit_export",
    "campaign": "tdialgebra.cli.orbit_campaign",
}


def _selected(word, table, every):
    """The modules to register for command ``word``: its own module if ``word`` names one, else all of
    ``every`` (help, a misspelt command: argparse then lists every choice, as before)."""
    if word in table:
        return [table[word]]
    return every


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # issue 27: '--sky -4.7,120' reads -4.7,120 as an option; say how to give a value starting with '-'
        found = re.fullmatch(r"argument ([-\w/]+): expected one argument", message)
        if found:
            opt = found.group(1).split("/")[-1]
            message += (f" (a value starting with '-', such as a negative number, must be joined with '=': "
                        f"{opt}=-4.7,120 rather than {opt} -4.7,120)" if opt == "--sky" else
                        f" (a value starting with '-', such as a negative number, must be joined with '=': {opt}=-VALUE)")
        self.exit(2, f"{self.prog}: error: {message}\n")


def _register_all(subparsers, names):
    for name in names:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        module.register(subparsers)


def version():
    """The version of the code that runs: ``tdialgebra.__version__`` (the same text as the installed metadata,
    ``pyproject.toml``'s version; a source checkout without installed metadata has it too)."""
    from tdialgebra.api import __version__

    return __version__


def build_parser(argv=None):
    """The ``tqtdi`` parser. Without ``argv``, every command; with it, only the command that ``argv`` names
    (its first word, and for ``orbit`` its second), so a command loads only its own modules. An ``argv``
    that names no command (``--help``, a misspelt word) gets every command, so help and errors list them all;
    ``--version`` first gets none."""
    argv = None if argv is None else list(argv)
    parser = _Parser(prog="tqtdi", description="Time-delay interferometry on TianQin's orbits.")
    parser.add_argument("--version", action="version", version=f"tqtdi (tianqin-tdi) {version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    if argv is not None and argv[:1] == ["--version"]:
        return parser
    word = argv[0] if argv else None
    if argv is None or word == "orbit" or word not in COMMAND_MODULES:
        orbit = sub.add_parser("orbit", help="integrate, measure, optimise and interpolate the orbits")
        orbit_sub = orbit.add_subparsers(dest="orbit_command", metavar="ORBIT_COMMAND", parser_class=_Parser)
        second = argv[1] if argv is not None and word == "orbit" and len(argv) > 1 else None
        _register_all(orbit_sub, _selected(second, ORBIT_COMMAND_MODULES, ORBIT_COMMANDS))
        orbit.set_defaults(func=lambda args: _missing(orbit))
    if argv is None or word != "orbit":
        _register_all(sub, _selected(word, COMMAND_MODULES, TOP_LEVEL_COMMANDS))
    return parser


def _missing(parser):
    """A command group given without its sub-command: one line naming the choices, exit 2."""
    choices = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            choices = list(action.choices)
    print(f"{parser.prog}: error: give a command: {', '.join(choices)} ('{parser.prog} --help' explains them)",
          file=sys.stderr)
    return 2


class Terminated(KeyboardInterrupt):
    """Raised in the main thread by the SIGTERM handler that :func:`main` installs (cleanup then runs)."""


#: Signals received by this process's handlers (:func:`main`): an exception that follows one is its consequence.
SIGNALLED = []


def _on_sigterm(signum, frame):
    SIGNALLED.append(signum)
    raise Terminated()


def _on_sigint(signum, frame):
    SIGNALLED.append(signum)
    raise KeyboardInterrupt()


def _unraisable(unraisable):
    """``sys.unraisablehook`` while :func:`main` runs: an interrupt raised by the handlers inside a finalizer or
    a weakref callback (where Python cannot raise it; it would print "Exception ignored in ..." with a traceback
    and go on as if Ctrl-C had not been pressed) is delivered again, 1 ms later, in the code that runs then
    (SIGALRM), so the command still stops with its one line. Anything else goes to the previous hook."""
    exc = unraisable.exc_value
    previous_hook = _PREVIOUS_HOOK[-1] if _PREVIOUS_HOOK else sys.__unraisablehook__
    if not isinstance(exc, KeyboardInterrupt):
        previous_hook(unraisable)
        return
    interrupt = Terminated if isinstance(exc, Terminated) else KeyboardInterrupt

    def deliver(signum, frame):
        signal.signal(signal.SIGALRM, previous_alarm)
        raise interrupt()

    try:
        previous_alarm = signal.signal(signal.SIGALRM, deliver)
        signal.setitimer(signal.ITIMER_REAL, 1e-3)
    except (ValueError, OSError):  # not the main thread: nothing better than the default report
        previous_hook(unraisable)


_PREVIOUS_HOOK = []


def _interrupt_after_signal(exc):
    """The interrupt to re-raise for ``exc`` if a signal caused it (its chain, or a signal received), else None.

    A C extension interrupted while it imports or runs (numpy importing ``datetime``, a numba kernel) may
    replace the KeyboardInterrupt by an error of its own (``ImportError``, ``SystemError``) without chaining it;
    the handlers record every signal, so the error is still recognised as the interrupt it is.
    """
    interrupt = interrupt_in_chain(exc)
    if interrupt is not None:
        return interrupt
    if SIGNALLED:
        return Terminated() if SIGNALLED[-1] == signal.SIGTERM else KeyboardInterrupt()
    return None


def main(argv=None):
    """Run ``tqtdi`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    SIGNALLED.clear()
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread: leave signals alone
        previous = None
    previous_int = None
    if previous is not None and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        previous_int = signal.signal(signal.SIGINT, _on_sigint)  # as Python's, and records the signal
    if previous is not None:
        _PREVIOUS_HOOK.append(sys.unraisablehook)
        sys.unraisablehook = _unraisable
    try:
        try:
            return _main(argv)
        except Exception as exc:  # noqa: BLE001 - start-up (parser, imports) interrupted inside a C extension
            interrupt = _interrupt_after_signal(exc)
            if interrupt is None:
                return _internal(exc)
            raise interrupt from None
    except Terminated:
        print("tqtdi: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("tqtdi: interrupted", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
            sys.unraisablehook = _PREVIOUS_HOOK.pop()
        if previous_int is not None:
            signal.signal(signal.SIGINT, previous_int)


def console():
    """The ``tqtdi`` script and ``python -m tdialgebra.cli``: :func:`main`, then exit with its status.

    After an interrupt the process ends with ``os._exit``: CPython remembers a KeyboardInterrupt raised inside
    code that a C extension runs during import (``PyRun_String``) even when it was caught, and would otherwise
    end the process by SIGINT (status -2) instead of the status 130 that was printed.
    """
    code = main()
    for sig in (signal.SIGINT, signal.SIGTERM):  # the work is over: a signal during shutdown cannot change its status
        try:
            signal.signal(sig, signal.SIG_IGN)
        except (ValueError, OSError):
            pass
    atomic = sys.modules.get("orbits.base.atomic")  # no import here: nothing may run outside main's handlers
    if code in (130, 143) or getattr(atomic, "ABANDONED", None):  # abandoned HDF5 handles must not be released
        mp_util = sys.modules.get("multiprocessing.util")
        if mp_util is not None:  # what atexit would do for multiprocessing (a Dask cluster's semaphores)
            try:
                mp_util._exit_function()
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    sys.exit(code)


def _main(argv):
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        return _missing(parser)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"tqtdi: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader went away (e.g. `tqtdi catalog show X16-1 | head`): stop quietly, as Unix tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except OSError as exc:
        if exc.filename is None:
            return _internal(exc)
        print(f"tqtdi: error: {exc.strerror or exc}: {exc.filename}", file=sys.stderr)
        return 2
    except RecursionError:
        print("tqtdi: error: input nested or repeated too deeply to process", file=sys.stderr)
        return 2
    except MemoryError:
        print("tqtdi: error: input too large for this machine's memory", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - the last line of defence: a bug, still one line
        interrupt = _interrupt_after_signal(exc)
        if interrupt is not None:  # Ctrl-C or SIGTERM inside a compiled kernel or a C extension
            raise interrupt from None
        return _internal(exc)


def interrupt_in_chain(exc, depth=20):
    """The KeyboardInterrupt (or :class:`Terminated`) that ``exc`` was raised from or during, if any.

    A signal that arrives while a numba-compiled kernel or a C extension runs is raised by the handler when the
    extension calls back into Python; the extension then fails with an exception of its own (numba's
    dispatcher: ``SystemError: CPUDispatcher(...) returned a result with an exception set``) whose cause or
    context is the interrupt. The front door looks through that chain, so such an interrupt still ends with
    exit status 130 (143 for SIGTERM), not as an internal error.
    """
    for _ in range(depth):
        if exc is None:
            return None
        if isinstance(exc, KeyboardInterrupt):
            return exc
        exc = exc.__cause__ or exc.__context__
    return None


def _one_line(exc):
    return " ".join(str(exc).split()) or type(exc).__name__


def _internal(exc):
    if os.environ.get("TQTDI_DEBUG"):
        raise exc
    print(f"tqtdi: internal error: {type(exc).__name__}: {_one_line(exc)[:300]} (a bug; TQTDI_DEBUG=1 shows "
          "the traceback)", file=sys.stderr)
    return 70


if __name__ == "__main__":
    console()
