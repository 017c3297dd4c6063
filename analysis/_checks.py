"""Argument checks shared by the analysis modules: errors that name the parameter and
its allowed range."""

from __future__ import annotations

import numpy as np

from .readers import Events


def positive(name, value):
    """``float(value)``, or ValueError unless it is finite and > 0."""
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} = {value!r} is out of range: need a finite {name} > 0")
    return value


def nonneg(name, value):
    """``float(value)``, or ValueError unless it is finite and >= 0."""
    value = float(value)
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"{name} = {value!r} is out of range: need a finite {name} >= 0")
    return value


def check_events(events):
    """``events``, or TypeError unless it is an :class:`~viscocrack.analysis.readers.Events`."""
    if not isinstance(events, Events):
        raise TypeError(f"need an Events (from read_events), got {type(events).__name__}")
    return events
