"""The exceptions sinew raises. Each derives from ``SinewError`` and from the built-in
exception a Python user would expect (``ValueError`` for bad input, ``TypeError`` for a wrong
type, ``OverflowError``, ``IndexError``, ``KeyError``), so ``except sinew.SinewError`` catches
every bad-input error and ``except ValueError`` still works."""

from __future__ import annotations

import functools
from typing import Any, Callable, List, Optional, Tuple, TypeVar


class SinewError(Exception):
    """Base class of every sinew exception."""


class HandError(SinewError, ValueError):
    """A hand file could not be loaded or validated.

    ``problems`` lists every problem found as ``(file, line, column, message)`` tuples
    (1-based line and column; empty when the file could not be read at all). ``str(err)`` is
    the text ``sinew check`` prints: one ``FILE:LINE:COL: error: …`` line per problem."""

    problems: List[Tuple[str, int, int, str]] = []


class ModelError(SinewError, ValueError):
    """A tendon map or tension bounds are not valid (rank, controllability, eq. 9, …), also at
    a posture given to ``Finger.P_inv_at`` or ``Distributor.distribute(…, q=…)``.

    ``row`` is the row of a ``distribute_batch`` whose posture failed, else None."""

    row: Optional[int] = None


class DistributionError(SinewError, ValueError):
    """Torques that cannot be distributed: a wrong length, or a NaN or infinite torque.

    ``row`` is the row of the batch (``distribute_batch``) or None; ``joint`` the joint of a
    non-finite torque, or None."""

    row: Optional[int] = None
    joint: Optional[int] = None


class ControlError(SinewError, ValueError):
    """A controller cannot be built, re-configured or ticked with these arguments (law or
    mode name, gains, bounds, array lengths)."""


class ScenarioError(SinewError, ValueError):
    """A scenario file could not be loaded. ``key`` is the TOML key path when known
    (``runs[0].gains.k_p``); ``problems`` the hand file's problems when the hand named by
    ``hand`` failed to load (else empty)."""

    key: Optional[str] = None
    problems: List[Tuple[str, int, int, str]] = []


class SimulationError(SinewError, RuntimeError):
    """The plant could not be built or stepped (for example a step that made the state
    non-finite), or a run produced nothing meaningful (every tick faulted)."""


class IdentifyError(SinewError, ValueError):
    """A log cannot be identified from (``sinew.identify``): a missing column, a column of
    the wrong length, a NaN, time that does not increase, too few rows, or nothing the log
    can determine. ``column`` names the column and ``row`` the 0-based row where known."""

    column: Optional[str] = None
    row: Optional[int] = None


class ArgumentError(SinewError, ValueError):
    """An argument with a value sinew does not accept that no class above covers: a NaN or
    an absurd magnitude (``Finger.apply``, ``Hand.bias``, ``required_f_max``, ``to_mjcf``'s
    gravity), a ``threads`` beyond the cap, a name with control characters, a string that is
    not valid UTF-8, an array numpy cannot convert. The message names the argument."""


class ArgumentTypeError(SinewError, TypeError):
    """An argument of the wrong type (a string for a number, None for an array, …)."""


class ArgumentOverflowError(SinewError, OverflowError):
    """An integer argument out of the range of its type (``tick(-1)``, ``threads=2**64``) or
    a Python int too large for a float (``10**400``)."""


class ArgumentIndexError(SinewError, IndexError):
    """A finger index out of range."""


class ArgumentKeyError(SinewError, KeyError):
    """No finger (or run) of that name."""


__all__ = [
    "SinewError",
    "ArgumentError",
    "ArgumentTypeError",
    "ArgumentOverflowError",
    "ArgumentIndexError",
    "ArgumentKeyError",
    "HandError",
    "ModelError",
    "DistributionError",
    "ControlError",
    "ScenarioError",
    "SimulationError",
    "IdentifyError",
]


# -- every entry point of the compiled module raises sinew's classes -----------------------

_PLAIN = (TypeError, ValueError, OverflowError, IndexError, KeyError)


def sinewify(e: BaseException) -> BaseException:
    """``e`` as the sinew subclass of its built-in class (same message, ``e`` as the cause);
    ``e`` itself when it is a sinew exception already or not a bad-input error."""
    if isinstance(e, SinewError) or not isinstance(e, _PLAIN):
        return e
    if isinstance(e, OverflowError):
        cls: type = ArgumentOverflowError
    elif isinstance(e, KeyError):
        cls = ArgumentKeyError
    elif isinstance(e, IndexError):
        cls = ArgumentIndexError
    elif isinstance(e, TypeError):
        cls = ArgumentTypeError
    else:
        cls = ArgumentError
    message = e.args[0] if isinstance(e, KeyError) and len(e.args) == 1 else str(e)
    new = cls(message)
    new.__cause__ = e
    return new


_F = TypeVar("_F", bound=Callable[..., Any])


def unguarded(cls: type, name: str) -> Any:
    """The compiled method ``name`` of ``cls`` without ``guarded``'s wrapper, for a hot loop
    whose arguments are known good (``sinew.mujoco.Bridge.step``)."""
    member = vars(cls)[name]
    return getattr(member, "__wrapped__", member)


def guarded(fn: _F) -> _F:
    """``fn`` with its plain ``TypeError``/``ValueError``/``OverflowError``/``IndexError``/
    ``KeyError`` (argument conversion by pyo3 or numpy, a bad string) raised as sinew's."""

    @functools.wraps(fn)
    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except _PLAIN as e:
            new = sinewify(e)
            if new is e:
                raise
            raise new from e

    call.__sinew_guarded__ = True  # type: ignore[attr-defined]
    return call  # type: ignore[return-value]


def guard_class(cls: type) -> type:
    """Wraps every public method, static method, ``__getitem__`` and ``__contains__`` of a
    compiled class with ``guarded`` (the classes are mutable types)."""
    for name, member in list(vars(cls).items()):
        # Constructors convert in Rust (`errors::construct`): a replaced `__new__` of a
        # compiled class cannot call the original.
        if name.startswith("_") and name not in ("__getitem__", "__contains__"):
            continue
        if isinstance(member, staticmethod):
            inner = member.__func__
            if not getattr(inner, "__sinew_guarded__", False):
                setattr(cls, name, staticmethod(guarded(inner)))
        elif getattr(member, "__sinew_guarded__", False):
            continue
        elif type(member).__name__ in ("method_descriptor", "wrapper_descriptor"):
            if getattr(member, "__text_signature__", None) == "($self)":
                continue  # no arguments, nothing to convert: no wrapper, no cost
            setattr(cls, name, guarded(member))
    return cls
