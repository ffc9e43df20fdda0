"""Parameter specifications: one table per node, read by the node and by the pure API.

A node declares its ROS parameters from its table and the matching Python API
(`deck_motion(params, t)`, `load_arm(params)`, ...) validates a plain dict against the
same table, so a bad value gets the same one-line refusal in a terminal and in a script.

Integers are accepted where a float is expected, on purpose: ROS refuses `-p h:=3` for a
parameter declared as double, which surprises everyone; these parameters are declared
with dynamic typing and coerced here instead.
"""

import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence


class ParameterError(ValueError):
    """A parameter value outside its type, range or choices; the message names it."""

    def __init__(self, name, message):
        super().__init__(f"parameter '{name}': {message}")
        self.name = name


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: name, default (its type is the parameter's type), range, help."""

    name: str
    default: Any
    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    choices: Optional[Sequence[str]] = None
    min_exclusive: bool = False
    length: Optional[int] = None

    @property
    def kind(self):
        if isinstance(self.default, bool):
            return bool
        if isinstance(self.default, (list, tuple)):
            return list
        return type(self.default)

    def allowed(self):
        """The allowed values in words, for help text and errors."""
        parts = []
        if self.choices is not None:
            parts.append("one of " + ", ".join(repr(c) for c in self.choices))
        if self.minimum is not None or self.maximum is not None:
            low = "-inf" if self.minimum is None else f"{self.minimum:g}"
            high = "inf" if self.maximum is None else f"{self.maximum:g}"
            parts.append(f"{'(' if self.min_exclusive else '['}{low}, {high}]")
        if self.length is not None:
            parts.append(f"{self.length} numbers")
        kind = {bool: "bool", int: "integer", float: "number", str: "string", list: "list of numbers"}[
            self.kind
        ]
        return kind + (" " + ", ".join(parts) if parts else "")

    def coerce(self, value):
        """`value` converted to this parameter's type and checked, or ParameterError."""
        kind = self.kind
        try:
            if kind is bool:
                if not isinstance(value, bool):
                    raise TypeError
            elif kind is int:
                if isinstance(value, bool) or not float(value).is_integer():
                    raise TypeError
                value = int(value)
            elif kind is float:
                if isinstance(value, (bool, str)):
                    raise TypeError
                value = float(value)
            elif kind is str:
                if not isinstance(value, str):
                    raise TypeError
            else:
                if isinstance(value, str):
                    raise TypeError
                value = [float(v) for v in value]
        except (TypeError, ValueError):
            raise ParameterError(self.name, f"{value!r} is not a {self.allowed()}") from None
        self._check_range(value)
        return value

    def _check_range(self, value):
        numbers = (
            value
            if isinstance(value, list)
            else [value]
            if isinstance(value, (int, float)) and not isinstance(value, bool)
            else []
        )
        for number in numbers:
            if (
                math.isnan(number)
                or (
                    self.minimum is not None
                    and (number < self.minimum or (self.min_exclusive and number == self.minimum))
                )
                or (self.maximum is not None and number > self.maximum)
            ):
                raise ParameterError(self.name, f"{value!r} outside the allowed range: {self.allowed()}")
        if self.choices is not None and value not in self.choices:
            raise ParameterError(self.name, f"{value!r} is not {self.allowed()}")
        if self.length is not None and len(value) != self.length:
            raise ParameterError(self.name, f"{value!r} has {len(value)} values, needs {self.length}")


def resolve(specs, values=None):
    """Defaults overlaid with `values`, every entry checked; unknown names refused."""
    values = dict(values or {})
    by_name = {spec.name: spec for spec in specs}
    unknown = sorted(set(values) - set(by_name))
    if unknown:
        raise ParameterError(unknown[0], f"unknown; known parameters: {', '.join(sorted(by_name))}")
    return {name: spec.coerce(values.get(name, spec.default)) for name, spec in by_name.items()}
