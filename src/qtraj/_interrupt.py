"""Ctrl-C inside compiled kernels: give the caller a plain ``KeyboardInterrupt``.

A SIGINT that arrives while a numba kernel runs (or while numba loads it from its cache)
is raised inside numba's dispatcher, which then reports ``SystemError: CPUDispatcher(...)
returned a result with an exception set``, the ``KeyboardInterrupt`` only in its
``__cause__`` / ``__context__`` chain. :func:`interruptible` (a context manager and a
decorator) turns any such exception back into ``KeyboardInterrupt``;
:func:`caused_by_interrupt` tells whether an exception is one.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["caused_by_interrupt", "interruptible", "Terminated", "terminate_as_interrupt", "interrupt_of",
           "received_signal"]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C (a ``KeyboardInterrupt``) so that every ``finally`` and
    cleanup runs: temporary files and staging folders are removed, nothing half-written stays."""


#: the signals the command's handlers received (SIGINT, SIGTERM), in order
_RECEIVED: list[int] = []


def _on_signal(signum: int, frame: object) -> None:
    import signal

    _RECEIVED.append(signum)
    raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def terminate_as_interrupt() -> None:
    """Make SIGTERM raise :class:`Terminated` and SIGINT ``KeyboardInterrupt`` in the main thread,
    and remember that they came (the ``qtraj`` command only): an exception that a library
    makes of the interrupt (Qiskit's transpiler reports a ``TranspilerError`` without the
    ``KeyboardInterrupt`` in its chain) is still recognised by :func:`received_signal`.
    A SIGINT that the process was started with ignored stays ignored."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return
    signal.signal(signal.SIGTERM, _on_signal)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _on_signal)


def received_signal() -> KeyboardInterrupt | None:
    """The interrupt the command's handlers received, if any (:class:`Terminated` for SIGTERM)."""
    import signal

    if not _RECEIVED:
        return None
    return Terminated() if signal.SIGTERM in _RECEIVED else KeyboardInterrupt()


def interrupt_of(exc: BaseException) -> KeyboardInterrupt | None:
    """The ``KeyboardInterrupt`` (or :class:`Terminated`) behind ``exc``, if any (see :func:`caused_by_interrupt`)."""
    stack: list[BaseException] = [exc]
    seen: set[int] = set()
    while stack:
        e = stack.pop()
        if id(e) in seen:
            continue
        seen.add(id(e))
        if isinstance(e, KeyboardInterrupt):
            return e
        stack.extend(x for x in (e.__cause__, e.__context__) if x is not None)
    return None


def caused_by_interrupt(exc: BaseException) -> bool:
    """Whether ``exc`` is a ``KeyboardInterrupt`` or has one in its cause / context chain."""
    return interrupt_of(exc) is not None


@contextmanager
def interruptible() -> Iterator[None]:
    """Re-raise an exception caused by Ctrl-C (numba's ``SystemError`` form) as ``KeyboardInterrupt``.

    Use as ``with interruptible(): kernel(...)`` or as the decorator ``@interruptible()``.
    Every other exception passes unchanged.
    """
    try:
        yield
    except KeyboardInterrupt:
        raise
    except Exception as exc:
        kb = interrupt_of(exc)
        if kb is not None:
            raise (Terminated() if isinstance(kb, Terminated) else KeyboardInterrupt()) from None
        raise
