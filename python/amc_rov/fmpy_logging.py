"""FMU log messages into Python callbacks through fmpy, without a dangling pointer.

fmpy formats the printf arguments of an FMU's log message in a small C proxy (``fmpy.logging``)
that keeps ONE global pointer to the Python function it forwards to: the logger of the last
callbacks struct given to ``addLoggerProxy``. Handing it a per-instance closure leaves that
pointer dangling once the closure is garbage collected, and the next FMU that logs anything in
the process (through fmpy's default callbacks too) jumps into freed memory: a segmentation fault
or an illegal instruction far from the cause. Here the proxy is pointed once at a dispatcher that
lives as long as the module, and each instance's messages are routed to its own function by the
``componentEnvironment`` key it is instantiated with; messages with no registered key go to
fmpy's own ``printLogMessage``, as before.

Use::

    callbacks, key = logging_callbacks(lambda status, category, message: ...)
    slave.instantiate(callbacks=callbacks)
    ...
    slave.freeInstance(); release(key)
"""

from __future__ import annotations

import itertools
from ctypes import byref
from typing import Callable

#: key -> function(status: int, category: str, message: str)
_LOGGERS: dict[int, Callable[[int, str, str], None]] = {}
_KEYS = itertools.count(1)
#: the dispatcher's ctypes callback and the C proxy's function pointer (kept alive)
_PROXY: dict = {}


def _dispatcher():
    """The module's one Python logger callback, made once and never freed."""
    if "dispatch" not in _PROXY:
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE, printLogMessage

        def dispatch(env, instance, status, category, message):
            log = _LOGGERS.get(env or 0)
            if log is None:
                printLogMessage(env, instance, status, category, message)
            else:
                log(status, (category or b"").decode(errors="replace"),
                    (message or b"").decode(errors="replace"))

        _PROXY["function"] = dispatch
        _PROXY["dispatch"] = fmi2CallbackLoggerTYPE(dispatch)
    return _PROXY["dispatch"]


def rearm():
    """Points fmpy's C proxy at the dispatcher again and returns the proxy's logger pointer.

    Anything that handed the proxy a short-lived callback since (``fmpy.simulate_fmu(logger=...)``
    does) left it dangling; after this call every FMU that logs through the proxy, also with
    fmpy's default callbacks, reaches the dispatcher."""
    from fmpy.fmi2 import fmi2CallbackFunctions

    struct = fmi2CallbackFunctions()
    struct.logger = _dispatcher()
    try:
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(struct))  # the proxy now forwards to the dispatcher
    except Exception:  # pragma: no cover - without the proxy library: the dispatcher itself
        pass
    _PROXY["logger"] = struct.logger
    return struct.logger


def logging_callbacks(log: Callable[[int, str, str], None]):
    """An ``fmi2CallbackFunctions`` whose log messages reach ``log(status, category, message)``,
    and the key to :func:`release` when the instance is freed."""
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, calloc, free)

    key = next(_KEYS)
    _LOGGERS[key] = log
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = rearm()
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    callbacks.componentEnvironment = key
    return callbacks, key


def release(key: int) -> None:
    """Stops routing messages to the function registered under ``key``."""
    _LOGGERS.pop(key, None)
