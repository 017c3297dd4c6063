"""Argument checks, written once for the whole package: every error names the
parameter, the value it got and the range it needs, before any work starts.

``owner`` is the record or function the parameter belongs to ("CrackParams",
"StripParams", ...); it prefixes the name in the message ("CrackParams.W = 3 is out
of range: need an integer W >= 4").  An empty owner gives the bare name.

Examples
--------
>>> as_int("CrackParams", "W", 50, lo=4)
50
>>> as_float("CrackParams", "strain", float("inf"), lo=0.0, lo_open=True)
Traceback (most recent call last):
...
ValueError: CrackParams.strain = inf is not finite: need a finite strain > 0
"""

from __future__ import annotations

import math
import numbers

__all__ = ["fail", "require", "as_int", "as_float", "one_of", "positive", "nonneg"]


def _label(owner: str, name: str) -> str:
    return f"{owner}.{name}" if owner else name


def fail(owner: str, name: str, value, need: str, what: str = "is out of range") -> ValueError:
    """The ValueError of a bad parameter (returned, for ``raise fail(...)``)."""
    return ValueError(f"{_label(owner, name)} = {value!r} {what}: need {need}")


def require(owner: str, name: str, value, ok: bool, need: str) -> None:
    """Raise :func:`fail` unless ``ok``."""
    if not ok:
        raise fail(owner, name, value, need)


def _range_text(name, lo, hi, lo_open, hi_open, kind):
    parts = []
    if lo is not None:
        parts.append(f"{name} {'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{name} {'<' if hi_open else '<='} {hi:g}")
    if len(parts) == 2:
        return f"{kind} {lo:g} {'<' if lo_open else '<='} {name} {'<' if hi_open else '<='} {hi:g}"
    return f"{kind} {parts[0]}" if parts else f"{kind} {name}"


def _in_range(v, lo, hi, lo_open, hi_open):
    if lo is not None and (v <= lo if lo_open else v < lo):
        return False
    if hi is not None and (v >= hi if hi_open else v > hi):
        return False
    return True


def as_int(owner: str, name: str, value, lo: int | None = None, hi: int | None = None,
           need: str | None = None) -> int:
    """``int(value)`` if it is an integer (not a bool) in ``[lo, hi]``."""
    need = need or _range_text(name, lo, hi, False, False, "an integer")
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise fail(owner, name, value, need, "is not an integer")
    value = int(value)
    require(owner, name, value, _in_range(value, lo, hi, False, False), need)
    return value


def as_float(owner: str, name: str, value, lo: float | None = None, hi: float | None = None,
             *, lo_open: bool = False, hi_open: bool = False, need: str | None = None) -> float:
    """``float(value)`` if it is a finite real number in the range (bounds open or
    closed as asked)."""
    need = need or _range_text(name, lo, hi, lo_open, hi_open, "a finite")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise fail(owner, name, value, need, "is not a number")
    value = float(value)
    if not math.isfinite(value):
        raise fail(owner, name, value, need, "is not finite")
    require(owner, name, value, _in_range(value, lo, hi, lo_open, hi_open), need)
    return value


def one_of(owner: str, name: str, value, allowed: tuple) -> None:
    """Raise unless ``value`` is one of ``allowed``."""
    require(owner, name, value, value in allowed, " or ".join(repr(a) for a in allowed))


def positive(name, value):
    """``float(value)``, or ValueError unless it is finite and > 0."""
    return as_float("", name, value, 0.0, lo_open=True)


def nonneg(name, value):
    """``float(value)``, or ValueError unless it is finite and >= 0."""
    return as_float("", name, value, 0.0)

