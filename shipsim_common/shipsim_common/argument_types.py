"""argparse types the project's commands share: one wording for a refused number.

NaN and infinity are refused with the rest (float() accepts 'nan' and 'inf').
"""

import argparse
import math
from collections.abc import Callable


def finite_number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def positive_number(unit: str = "") -> Callable[[str], float]:
    """A type for a finite number > 0; `unit` ('seconds') goes into the message."""
    what = f"a finite number of {unit} > 0" if unit else "a finite number > 0"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}")
        return value

    return parse


def positive_count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return value
