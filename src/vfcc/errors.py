"""Typed exceptions of vfcc.

Every error raised for bad user input is a :class:`VfccError`. Messages name the offending field, the
value received and the valid range, so that a user knows what to change without reading a traceback.

The classes also derive from the matching built-in exception (``ValueError``, ``LookupError``) so that
generic ``except ValueError`` code keeps working.
"""

from __future__ import annotations

from typing import Any


class VfccError(Exception):
    """Base class of all vfcc errors."""


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class InvalidInputError(VfccError, ValueError):
    """A parameter is outside its valid range or of the wrong kind.

    Attributes
    ----------
    field:
        Name of the offending parameter, e.g. ``"story_heights[3]"``.
    value:
        The value received.
    valid:
        Human-readable description of what is accepted, e.g. ``"> 0 m"``.
    """

    def __init__(self, field: str, value: Any, valid: str, hint: str | None = None) -> None:
        self.field = field
        self.value = value
        self.valid = valid
        self.hint = hint
        message = f"{field} = {_short(value)} is invalid; valid: {valid}"
        if hint:
            message += f". {hint}"
        super().__init__(message)


class ShapeMismatchError(InvalidInputError):
    """Two inputs that must agree in length or shape do not."""


class NonFiniteInputError(InvalidInputError):
    """An input contains NaN or infinity."""


class OutOfRangeError(InvalidInputError):
    """A model is asked for a value outside its published validity range (no extrapolation)."""


class UnknownPresetError(VfccError, LookupError):
    """A preset name (building, blast, hazard, case) is not known."""

    def __init__(self, kind: str, name: str, known: list[str] | tuple[str, ...]) -> None:
        self.kind = kind
        self.name = name
        self.known = tuple(known)
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(self.known)}")

    def __str__(self) -> str:  # LookupError would otherwise quote the message
        return str(self.args[0])


class ConfigError(VfccError, ValueError):
    """A configuration file (TOML) is malformed or has unknown or missing keys."""

    def __init__(self, source: str, message: str) -> None:
        self.source = source
        super().__init__(f"{source}: {message}")


class RecordFormatError(VfccError, ValueError):
    """A ground-motion file (PEER AT2 or similar) cannot be parsed."""

    def __init__(self, path: str, message: str, line: int | None = None) -> None:
        self.path = path
        self.line = line
        where = f"{path}, line {line}" if line is not None else path
        super().__init__(f"{where}: {message}")


class HelperProcessError(VfccError, RuntimeError):
    """A helper process (figures, histories) ended before its work was done: killed, e.g. by the system when
    it ran short of memory, or crashed.

    Attributes
    ----------
    task:
        What the helper was doing, e.g. ``"drawing figure 'figure5_spectra_sac9'"``.
    pid:
        Its process id.
    returncode:
        Its exit status (negative: the number of the signal that ended it; None: not known).
    hint:
        What to do, or None.
    """

    def __init__(self, task: str, pid: int, returncode: int | None, hint: str | None = None) -> None:
        self.task = task
        self.pid = pid
        self.returncode = returncode
        self.hint = hint
        message = f"the helper process {task} stopped (process {pid}, {_how_it_ended(returncode)})"
        if hint:
            message += f"; {hint}"
        super().__init__(message)


def _how_it_ended(returncode: int | None) -> str:
    """A process' exit status in words (``subprocess.Popen.returncode``)."""
    import signal

    if returncode is None:
        return "its pipe closed"
    if returncode >= 0:
        return f"exit status {returncode}"
    try:
        name = signal.Signals(-returncode).name
    except ValueError:
        name = "an unknown signal"
    killed = -returncode == getattr(signal, "SIGKILL", 9)
    oom = ": killed, e.g. by the system when it ran short of memory" if killed else ""
    return f"signal {-returncode}, {name}{oom}"


class SimulationError(VfccError, RuntimeError):
    """A simulation diverged or produced non-finite values."""


class InvalidResultError(SimulationError):
    """A simulation ran but its result is not valid (diverged, under-resolved or out of model range).

    Attributes
    ----------
    status:
        ``"diverged"``, ``"under-resolved"`` or ``"out of model range"``
        (see :mod:`vfcc.simulate.validity`).
    reason:
        Why, in one line.
    """

    def __init__(self, status: str, reason: str) -> None:
        self.status = status
        self.reason = reason
        super().__init__(f"the run is not valid ({status}): {reason}")
