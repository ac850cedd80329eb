"""Helpers for result records (internal)."""

from dataclasses import field
from typing import Any


def unit(unit: str, doc: str = "") -> Any:
    """A dataclass field whose metadata carries its unit and a short description."""
    return field(metadata={"unit": unit, "doc": doc})
