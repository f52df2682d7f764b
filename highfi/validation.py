"""The error of a refused input and the one check every number goes through.

Unhashed on purpose (not in :data:`highfi.version.PHYSICS_MODULES`): a message's wording
may change without changing a run's identity. Below every other module of ``highfi`` in
the import contract (``pyproject.toml``): the parameter model, the domain table and the
file protocol all raise :class:`ParameterError` from here.
"""
from __future__ import annotations

import math
import numbers
from typing import Any


class ParameterError(ValueError):
    """A user-supplied parameter is missing, unknown, non-finite or out of range."""


def _short(value: Any, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters: a message never echoes a huge input."""
    r = repr(value)
    return r if len(r) <= limit else r[:limit - 1] + "…"


def check_range(name: str, value: Any, low: float | None = None, high: float | None = None,
                *, low_inclusive: bool = True, high_inclusive: bool = True,
                unit: str = "") -> float:
    """Return ``value`` as float after checking it is a real number, finite and inside
    [low, high].

    The one place where user numbers are validated: the message names the field, the
    value and the allowed range. Strings (``"1.25e-5"``) and booleans are refused, not
    converted: a config that says ``true`` for a mass is a mistake.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a number, got {_short(value)}")
    x = float(value)
    u = f" {unit}" if unit else ""
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be finite, got {_short(value)}")
    lo_ok = low is None or (x >= low if low_inclusive else x > low)
    hi_ok = high is None or (x <= high if high_inclusive else x < high)
    if not (lo_ok and hi_ok):
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        lb = "[" if low_inclusive else "("
        hb = "]" if high_inclusive else ")"
        raise ParameterError(f"{name} = {x:g}{u} is outside the allowed range {lb}{lo}, {hi}{hb}{u}")
    return x
