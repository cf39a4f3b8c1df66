"""``argparse`` types that check a value's range at parse time, naming the range and unit."""

from __future__ import annotations

import argparse
import math

__all__ = ["integer_in", "float_in"]


def integer_in(low: int, high: int, what: str = "value"):
    """A ``type`` accepting integers in ``[low, high]``, with the range in the error."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be an integer, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{what} must be in [{low}, {high}], got {value}")
        return value

    return parse


def float_in(low: float, high: float, what: str = "value", unit: str = ""):
    """A ``type`` accepting finite numbers in ``[low, high]`` (in ``unit``)."""
    suffix = f" {unit}" if unit else ""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a number, got {text!r}") from None
        if not math.isfinite(value) or not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"{what} must be a finite number in [{low:g}, {high:g}]{suffix}, got {text}"
            )
        return value

    return parse
