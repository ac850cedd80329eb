"""Atomic file writers shared by result records and run folders (internal)."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

import numpy as np


def partial_path(path: Path, suffix: str = "") -> Path:
    """The temporary file an atomic write of ``path`` goes through (``<name>.partial``, or
    ``<stem>.partial<suffix>`` where a writer appends ``suffix`` itself); a missing folder
    is an error that names it (not one about the temporary file)."""
    path = Path(path)
    if not path.parent.is_dir():
        raise FileNotFoundError(
            f"cannot write {path}: the folder {path.parent} does not exist; create it first"
        )
    if suffix:
        return path.with_name(path.name[: -len(suffix)] + ".partial" + suffix)
    return path.with_name(path.name + ".partial")


def atomic_write(path: Path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    partial = partial_path(path)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(partial, mode) as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(partial, path)
    return path


def write_table(path: Path, header: list[str], rows) -> Path:
    """Write a CSV table atomically (floats with full precision)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(header)
    for row in rows:
        writer.writerow([repr(float(v)) if isinstance(v, (float, np.floating)) else v for v in row])
    return atomic_write(path, buffer.getvalue())
