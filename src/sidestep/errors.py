"""Errors raised by sidestep.

Bad input (a scenario file, a robot description, a command-line value) raises `ScenarioError`, which
names the file, the field and what is wrong; the command line turns it into exit code 2 without a
traceback. A planning *failure* (collision, stall, step limit) is not an error: it is a status
on the `Trajectory`.
"""

from __future__ import annotations

import errno
import reprlib


class SidestepError(Exception):
    """Base class of every error sidestep raises on purpose."""


class ScenarioError(SidestepError):
    """Invalid input, located by file and field.

    Attributes:
        source: the file (or other source, e.g. ``"<dict>"``) the input came from.
        field: dotted path of the offending field, e.g. ``"obstacles[1].radius"``; empty if the
            problem concerns the whole input.
        reason: what is wrong, in words.
    """

    def __init__(self, source: str, field: str, reason: str) -> None:
        self.source = source
        self.field = field
        self.reason = reason
        where = f"{source}: {field}" if field else source
        super().__init__(f"{where}: {reason}")


class ShapeUnsupportedError(ScenarioError):
    """A method asked to plan around an obstacle shape it cannot take (a box or a plane given
    to a peer or to the global planner), raised where the method is chosen for the problem.

    Attributes:
        method: the method's name.
        shape: the obstacle in words, e.g. ``"box 0"``.
    """

    def __init__(self, method: str, shape: str, methods: str) -> None:
        self.method = method
        self.shape = shape
        self.methods = methods
        super().__init__(
            f"method {method!r}",
            "",
            f"cannot avoid {shape}: boxes and planes are avoided by the methods of sidestep's "
            f"own kernel ({methods}); choose one of those, or give the obstacle as spheres",
        )

    def __reduce__(self) -> tuple[type, tuple[str, str, str]]:
        return type(self), (self.method, self.shape, self.methods)


class RobotModelError(SidestepError, ValueError):
    """A robot description that cannot be used (a URDF file, its links, a rail).

    Attributes:
        field: the offending field of the robot's description, e.g. ``"tip_link"``.
        reason: what is wrong, in words.
    """

    def __init__(self, field: str, reason: str) -> None:
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")


class ControllerInputError(SidestepError, ValueError):
    """A value the online `Controller` cannot use (NaN or inf, a radius <= 0, a period < 0),
    named with its argument and row."""


class OutputError(SidestepError):
    """An output folder that cannot be written, or that holds something sidestep did not write."""

    @classmethod
    def writing(cls, path: object, error: OSError) -> OutputError:
        """The error for an `OSError` raised while writing ``path``: "no space left writing
        PATH" for a full disk or quota, else "PATH: cannot be written (REASON)"."""
        if error.errno in (errno.ENOSPC, errno.EDQUOT):
            return cls(f"no space left writing {path}")
        return cls(f"{path}: cannot be written ({error.strerror or error})")


class SidestepWarning(UserWarning):
    """Base class of sidestep's own warnings; the command line prints each as one line."""


class OutputWarning(SidestepWarning):
    """Something about outputs the user should know that does not stop the run (a folder kept
    because it holds files sidestep did not write, a benchmark record skipped)."""


class RobotModelWarning(SidestepWarning):
    """A robot description that loads but may not be what the user meant (a URDF link with no
    collision geometry sidestep reads, so it gets the default segment)."""


class BenchError(SidestepError):
    """A benchmark that cannot run: its output folder cannot be written, or its cluster cannot
    be reached."""


def _short_repr() -> reprlib.Repr:
    short = reprlib.Repr()
    short.maxstring = short.maxother = 40
    short.maxlist = short.maxtuple = short.maxset = 6
    short.maxdict = 4
    short.maxlevel = 3
    return short


_SHORT = _short_repr()


def brief(value: object, limit: int = 60) -> str:
    """``value`` for an error message, never longer than about ``limit`` characters: a string as
    it is, anything else as its ``repr``; cut with ``...`` (input is echoed, and input may be
    huge, or an alias bomb whose full ``repr`` would not fit in memory)."""
    text = value if isinstance(value, str) else _SHORT.repr(value)
    return text if len(text) <= limit else text[: max(limit - 3, 1)] + "..."


def brief_repr(value: object, limit: int = 100) -> str:
    """``repr(value)`` cut as `brief` cuts, for quoting input (``'abc'``, ``[1, 2, ...]``)."""
    return brief(_SHORT.repr(value), limit)


class ExtraUnavailableError(SidestepError):
    """A feature whose optional extra is not installed (exports, servo playback).

    Attributes:
        feature: what needs it, e.g. ``"time-optimal timing"``.
        reason: the import error.
        install: the pip requirement that provides it.
    """

    def __init__(self, feature: str, reason: str, install: str) -> None:
        self.feature = feature
        self.reason = reason
        self.install = install
        super().__init__(
            f"{feature} needs a library that is missing ({reason}): pip install '{install}'"
        )


class MethodUnavailableError(ExtraUnavailableError):
    """A registered method whose library is not installed.

    Attributes:
        method: the method's name.
        reason: the import error.
        install: the pip requirement that provides it.
    """

    def __init__(self, method: str, reason: str, install: str) -> None:
        self.method = method
        super().__init__(f"method {method!r}", reason, install)
