"""The README's Python examples run and print what the README says they print."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _examples():
    """(code, printed) for each ```python block followed by a plain ``` block."""
    text = README.read_text()
    # a block's code holds no fence: a python block without an output block is skipped,
    # not run together with the prose and the next block up to that one's output
    pairs = re.findall(r"```python\n((?:(?!```).)*?)```\s*\n```\n(.*?)```", text, re.S)
    assert len(pairs) >= 2, "the README's examples were not found"
    return pairs


def _same(printed: str, expected: str) -> bool:
    """Equal word for word, numbers to 1e-6 relative (rounding-level ones, below 1e-9, as
    'tiny' on both sides: they differ from machine to machine)."""
    got, want = printed.split(), expected.split()
    if len(got) != len(want):
        return False
    for a, b in zip(got, want, strict=True):
        a, b = a.strip(",%()"), b.strip(",%()")
        a, b = a.removesuffix("x"), b.removesuffix("x")
        if NUMBER.match(a) and NUMBER.match(b):
            x, y = float(a), float(b)
            if abs(x) < 1e-9 and abs(y) < 1e-9:
                continue
            if abs(x - y) > 1e-6 * max(abs(x), abs(y)):
                return False
        elif a != b:
            return False
    return True


@pytest.mark.slow
def test_readme_examples_print_what_the_readme_shows(tmp_path):
    prelude = ""
    for code, expected in _examples():
        # later examples use the names the first one imported
        program = prelude + code
        done = subprocess.run(
            [sys.executable, "-c", program],
            capture_output=True,
            text=True,
            cwd=tmp_path,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr[-2000:]
        assert _same(done.stdout, expected), f"printed:\n{done.stdout}\nREADME:\n{expected}"
        if not prelude:
            prelude = "\n".join(
                line for line in code.splitlines() if line.startswith(("import ", "from "))
            )
            prelude += "\n"
