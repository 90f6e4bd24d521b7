"""Component fields by kind, for coercing plain values and checking state: the numbers
(`float`) and fixed-length vectors (`tuple[float, ...]`, kept as float64 numpy arrays) a
dataclass declares. `plain_values` makes a class turn lists and tuples into those arrays
when it is built, in scenes and in plugin code alike."""

from __future__ import annotations

import dataclasses
import functools
import numbers
import typing
from typing import get_args, get_origin

import numpy as np


@functools.cache
def field_kinds(cls: type) -> tuple[tuple[str, ...], tuple[tuple[str, int], ...]]:
    """(float fields, (vector field, length) pairs) of a dataclass; others are left alone."""
    if not dataclasses.is_dataclass(cls):
        return (), ()
    try:
        hints = typing.get_type_hints(cls)
    except Exception:  # an unresolvable annotation: nothing to coerce or check
        return (), ()
    floats, vectors = [], []
    for f in dataclasses.fields(cls):
        tp = hints.get(f.name)
        if tp is float:
            floats.append(f.name)
        elif get_origin(tp) is tuple and get_args(tp) and Ellipsis not in get_args(tp) \
                and all(a is float for a in get_args(tp)):
            vectors.append((f.name, len(get_args(tp))))
    return tuple(floats), tuple(vectors)


def _describe(value) -> str:
    if isinstance(value, list | tuple):
        return f"a {type(value).__name__} of {len(value)}"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    return f"{type(value).__name__} {value!r}"


def coerce_fields(obj) -> None:
    """Turn `obj`'s list / tuple vector fields into float64 arrays; a wrong length or a
    value that is not a number is a ValueError naming the field."""
    floats, vectors = field_kinds(type(obj))
    for name, n in vectors:
        value = getattr(obj, name)
        if type(value) is np.ndarray and value.shape == (n,) and value.dtype == np.float64:
            continue
        try:
            arr = np.array(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected {n} numbers, got {_describe(value)}") from None
        if arr.shape != (n,):
            raise ValueError(f"{name}: expected {n} numbers, got {_describe(value)}")
        object.__setattr__(obj, name, arr)
    for name in floats:
        value = getattr(obj, name)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ValueError(f"{name}: expected a number, got {_describe(value)}")


def plain_values(cls: type) -> type:
    """Class decorator (also applied to every registered component): coerce fields after
    `__init__` sets them, before the class's own `__post_init__` checks run."""
    if cls.__dict__.get("__plain_values__"):
        return cls
    post = getattr(cls, "__post_init__", None)
    if post is not None:
        @functools.wraps(post)
        def __post_init__(self, *args):
            coerce_fields(self)
            post(self, *args)

        cls.__post_init__ = __post_init__
    else:
        init = cls.__init__

        @functools.wraps(init)
        def __init__(self, *args, **kwargs):
            init(self, *args, **kwargs)
            coerce_fields(self)

        cls.__init__ = __init__
    cls.__plain_values__ = True
    return cls
