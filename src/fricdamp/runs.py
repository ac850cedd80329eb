"""Run folders: what every command-line run leaves behind.

A run folder holds the resolved config (``config.toml``), ``run.json`` (package and library
versions, the command, the seed, start and end times), the results (CSV tables, NPZ time
series, ``summary.json``), the figures (PNG and SVG) and a self-contained ``report.html``
that embeds the figures and tables. Every file is written to a temporary name and renamed,
so none is ever left half-written.
"""

from __future__ import annotations

import base64
import csv
import datetime
import html
import io
import json
import math
import platform
import sys
from pathlib import Path

import numpy as np

from . import __version__
from ._files import atomic_write, write_table  # noqa: F401 (re-exported: run folders write tables)


def jsonable(value):
    """Plain JSON types for numpy values, complex numbers and non-finite floats (null)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, complex):
        return {"real": jsonable(value.real), "imag": jsonable(value.imag)}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Path):
        return str(value)
    return value


def write_json(path: Path, value) -> Path:
    """Write ``value`` as indented JSON, atomically."""
    return atomic_write(path, json.dumps(jsonable(value), indent=2) + "\n")


def write_npz(path: Path, **arrays) -> Path:
    """Write arrays to a compressed .npz file atomically."""
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return atomic_write(path, buffer.getvalue())


def write_config(path: Path, resolved: dict) -> Path:
    """Write the resolved config as TOML (tomli-w), atomically."""
    import tomli_w

    return atomic_write(path, tomli_w.dumps(resolved))


def save_figure(figure, folder: Path, name: str) -> list[Path]:
    """Save a matplotlib figure as ``name``.png and ``name``.svg; closes it."""
    from .plotting import _pyplot

    paths = []
    for suffix in ("png", "svg"):
        buffer = io.BytesIO()
        figure.savefig(buffer, format=suffix, dpi=120)
        paths.append(atomic_write(folder / f"{name}.{suffix}", buffer.getvalue()))
    _pyplot().close(figure)
    return paths


class RunRecord:
    """Start and finish a run folder: ``run.json`` before and after, ``report.html`` last."""

    def __init__(self, folder: Path, command: str, seed: int | None, title: str = "") -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.info = {
            "fricdamp_version": __version__,
            "command": command,
            "argv": sys.argv,
            "seed": seed,
            "title": title,
            "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "python": platform.python_version(),
            "platform": platform.platform(),
            "libraries": _library_versions(),
            "status": "running",
        }
        write_json(self.folder / "run.json", self.info)

    def finish(self, summary: dict, tables: dict[str, Path] | None = None, status="finished"):
        """Record the end and write the report; returns the report's path."""
        self.info["finished"] = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
        self.info["status"] = status
        write_json(self.folder / "run.json", self.info)
        return write_report(self.folder, self.info, summary, tables or {})


def _library_versions() -> dict:
    versions = {}
    for name in ("numpy", "scipy", "numba", "matplotlib", "pydantic"):
        module = sys.modules.get(name)
        if module is not None:
            versions[name] = getattr(module, "__version__", "?")
    return versions


def _table_html(path: Path, limit: int = 60) -> str:
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        return ""
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = []
    for row in rows[1 : limit + 1]:
        cells = []
        for cell in row:
            try:
                number = float(cell)
                text = f"{number:.6g}"
            except ValueError:
                text = cell
            cells.append(f"<td>{html.escape(text)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    more = len(rows) - 1 - limit
    note = f"<p>({more} more rows in {html.escape(path.name)})</p>" if more > 0 else ""
    return f"<table><tr>{head}</tr>{''.join(body)}</table>{note}"


def _summary_html(value, depth: int = 0) -> str:
    if isinstance(value, dict):
        items = "".join(
            f"<li><b>{html.escape(str(k))}</b>: {_summary_html(v, depth + 1)}</li>"
            for k, v in value.items()
        )
        return f"<ul>{items}</ul>"
    if isinstance(value, list):
        if len(value) > 12 and all(not isinstance(v, (dict, list)) for v in value):
            shown = ", ".join(_scalar(v) for v in value[:12])
            return html.escape(f"[{shown}, ... ({len(value)} values)]")
        return "<ol>" + "".join(f"<li>{_summary_html(v, depth + 1)}</li>" for v in value) + "</ol>"
    return html.escape(_scalar(value))


def _scalar(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def write_report(folder: Path, info: dict, summary: dict, tables: dict[str, Path]) -> Path:
    """A self-contained HTML report: run information, every PNG figure of the folder
    (embedded), the tables and the summary."""
    folder = Path(folder)
    figures = []
    for path in sorted(folder.rglob("*.png")):
        data = base64.b64encode(path.read_bytes()).decode()
        name = html.escape(str(path.relative_to(folder)))
        figures.append(
            f'<figure><img alt="{name}" src="data:image/png;base64,{data}">'
            f"<figcaption>{name}</figcaption></figure>"
        )
    table_html = "".join(
        f"<h3>{html.escape(title)}</h3>{_table_html(path)}" for title, path in tables.items()
    )
    title = html.escape(info.get("title") or f"fricdamp {info['command']}")
    run_items = "".join(
        f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>"
        for k, v in info.items()
        if k != "libraries"
    )
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }}
table {{ border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }}
td, th {{ border: 1px solid #ccc; padding: 2px 6px; text-align: left; }}
figure {{ margin: 1em 0; }} img {{ max-width: 100%; }}
figcaption {{ color: #666; font-size: 0.85em; }}
</style></head><body>
<h1>{title}</h1>
<h2>Run</h2><table>{run_items}</table>
<p>Repeat it with <code>{html.escape(" ".join(str(a) for a in info.get("argv", [])))}</code>
(the resolved config is <code>config.toml</code> where the command takes one).</p>
<h2>Figures</h2>{"".join(figures) or "<p>none</p>"}
<h2>Tables</h2>{table_html or "<p>none</p>"}
<h2>Summary</h2>{_summary_html(jsonable(summary))}
</body></html>
"""
    return atomic_write(folder / "report.html", page)
