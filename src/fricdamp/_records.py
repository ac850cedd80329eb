"""Helpers for result records (internal)."""

import dataclasses
from dataclasses import field
from pathlib import Path
from typing import Any

import numpy as np


def unit(unit: str, doc: str = "") -> Any:
    """A dataclass field whose metadata carries its unit and a short description."""
    return field(metadata={"unit": unit, "doc": doc})


def plain(value):
    """A record as JSON-ready values: a dataclass as {"type": its class, field: value, ...}
    (nested records and models alike), sequences and dicts entry by entry, numbers and
    arrays as they are (for runs.jsonable), any other object as its repr."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {"type": type(value).__name__} | {
            f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)
        }
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if value is None or isinstance(value, (str, int, float, complex, np.ndarray, np.generic, Path)):
        return value
    return repr(value)  # an object that is not a record (a law of the user's, say)


class SavesJson:
    """A result record that saves itself as JSON: every field, nested records and the
    fitted model included (arrays as lists, complex numbers as {"real", "imag"},
    non-finite numbers as null), with the package version."""

    def save(self, path) -> Path:
        """Write the record to ``path`` (.json); returns the path."""
        from . import __version__
        from .errors import ParameterError
        from .runs import write_json

        target = Path(path)
        if target.suffix != ".json":
            raise ParameterError(f"a fit saves as .json, got {target.name!r}")
        target.parent.mkdir(parents=True, exist_ok=True)
        return write_json(target, plain(self) | {"version": __version__})
