"""The package's own errors for bad input, and the range check that raises them.

Every layer validates its inputs with :func:`check_number` so that an out-of-range value
is reported the same way everywhere: the field's name, the value, the allowed range.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Iterable, Mapping


class SpecError(ValueError):
    """A specification field has a value outside its allowed range."""

    def __init__(self, field_name: str, value: Any, allowed: str):
        self.field_name = field_name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field_name} = {value!r} is out of range: allowed {allowed}")

    def __reduce__(self):   # picklable, so that a worker process's SpecError reaches the parent whole
        return type(self), (self.field_name, self.value, self.allowed)


def check_number(name: str, value: Any, low: float | None = None, high: float | None = None,
                 *, low_open: bool = False, high_open: bool = False, unit: str = "") -> float:
    """Return ``value`` as a float, or raise SpecError if it is not finite or outside the range."""
    lo_br = "(" if low_open or low is None else "["   # an unbounded side is open: [0, inf), not [0, inf]
    hi_br = ")" if high_open or high is None else "]"
    lo_txt = "-inf" if low is None else f"{low:g}"
    hi_txt = "inf" if high is None else f"{high:g}"
    allowed = ("a finite number" if low is None and high is None else
               f"{lo_br}{lo_txt}, {hi_txt}{hi_br}") + (f" {unit}" if unit else "")
    if isinstance(value, bool):
        raise SpecError(name, value, allowed)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise SpecError(name, value, allowed) from None
    if not math.isfinite(x):
        raise SpecError(name, value, allowed)
    if low is not None and (x < low or (low_open and x == low)):
        raise SpecError(name, value, allowed)
    if high is not None and (x > high or (high_open and x == high)):
        raise SpecError(name, value, allowed)
    return x


def check_instance(name: str, value: Any, kind: type | tuple[type, ...], allowed: str | None = None) -> Any:
    """Return ``value`` if it is a ``kind`` (a spec, a rule, ...), else raise SpecError naming ``name``."""
    if not isinstance(value, kind):
        kinds = kind if isinstance(kind, tuple) else (kind,)
        raise SpecError(name, value, allowed or " or ".join(f"a {k.__name__}" for k in kinds))
    return value


def is_sequence(value: Any) -> bool:
    """Whether ``value`` is an ordered collection of items (a tuple, list, 1-d array, generator), as an
    argument of several values must be: not a string, a mapping, a set or a number."""
    return (isinstance(value, Iterable) and not isinstance(value, (str, bytes, Mapping, set, frozenset))
            and getattr(value, "ndim", 1) != 0)


def spec_from_mapping(cls, data: Mapping[str, Any]):
    """Build a spec from a mapping, rejecting unknown keys by name."""
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise SpecError(f"{cls.__name__}.{unknown[0]}", data[unknown[0]],
                        "one of the keys " + ", ".join(names))
    return cls(**dict(data))
