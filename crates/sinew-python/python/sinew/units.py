"""Unit conversions between SI (what sinew uses everywhere) and the paper's inches, pounds
(force) and degrees. Each function takes a float or a numpy array and returns the same kind.

The factors are the Rust crate's (``sinew_core::units``): exact by definition
(1 in = 0.0254 m, 1 lbf = 4.4482216152605 N)."""

from __future__ import annotations

from typing import Union

import numpy as np

from . import _sinew

METRES_PER_INCH: float = _sinew.METRES_PER_INCH
NEWTONS_PER_LBF: float = _sinew.NEWTONS_PER_LBF
NEWTON_METRES_PER_INCH_LBF: float = _sinew.NEWTON_METRES_PER_INCH_LBF
RADIANS_PER_DEGREE: float = _sinew.RADIANS_PER_DEGREE
#: Standard gravity g, m/s² (the one g the simulator uses).
STANDARD_GRAVITY: float = _sinew.STANDARD_GRAVITY

Value = Union[float, np.ndarray]


def _scale(x: Value, k: float) -> Value:
    if isinstance(x, np.ndarray):
        return x * k
    return float(x) * k


def _divide(x: Value, k: float) -> Value:
    if isinstance(x, np.ndarray):
        return x / k
    return float(x) / k


def inches_to_metres(x: Value) -> Value:
    """in → m."""
    return _scale(x, METRES_PER_INCH)


def metres_to_inches(x: Value) -> Value:
    """m → in."""
    return _divide(x, METRES_PER_INCH)


def lbf_to_newtons(x: Value) -> Value:
    """lbf → N."""
    return _scale(x, NEWTONS_PER_LBF)


def newtons_to_lbf(x: Value) -> Value:
    """N → lbf."""
    return _divide(x, NEWTONS_PER_LBF)


def inch_lbf_to_newton_metres(x: Value) -> Value:
    """in·lbf → N·m."""
    return _scale(x, NEWTON_METRES_PER_INCH_LBF)


def newton_metres_to_inch_lbf(x: Value) -> Value:
    """N·m → in·lbf."""
    return _divide(x, NEWTON_METRES_PER_INCH_LBF)


def degrees_to_radians(x: Value) -> Value:
    """deg → rad."""
    return _scale(x, RADIANS_PER_DEGREE)


def radians_to_degrees(x: Value) -> Value:
    """rad → deg."""
    return _divide(x, RADIANS_PER_DEGREE)


__all__ = [
    "METRES_PER_INCH",
    "NEWTONS_PER_LBF",
    "NEWTON_METRES_PER_INCH_LBF",
    "RADIANS_PER_DEGREE",
    "STANDARD_GRAVITY",
    "inches_to_metres",
    "metres_to_inches",
    "lbf_to_newtons",
    "newtons_to_lbf",
    "inch_lbf_to_newton_metres",
    "newton_metres_to_inch_lbf",
    "degrees_to_radians",
    "radians_to_degrees",
]
