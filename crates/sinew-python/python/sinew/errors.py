"""The exceptions sinew raises. Each derives from ``SinewError`` and from the built-in
exception a Python user would expect (``ValueError`` for bad input)."""

from __future__ import annotations

from typing import List, Optional, Tuple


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


__all__ = [
    "SinewError",
    "HandError",
    "ModelError",
    "DistributionError",
    "ControlError",
    "ScenarioError",
    "SimulationError",
]
