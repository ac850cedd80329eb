"""Compile-or-interpret switch for the kernel modules (internal).

Kernel modules decorate their functions with ``jit(globals())``. Imported normally they are
compiled with numba and cached on disk. :func:`load_pure` executes a second copy of the same
source file with the decorator set to the identity, giving the plain-Python reference path
of exactly the same algorithm (used by tests to check compiled == interpreted).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
from pathlib import Path

from numba import njit

_PURE_MODULES: dict[str, object] = {}
_HERE = Path(__file__).resolve().parent


def _guard_disk_cache() -> None:
    """Drop numba's on-disk cache of the kernel modules when any kernel source changed.

    numba keys a cached function on its own file only, but the kernel inlines helpers from
    sibling modules; after editing one of those (a git pull in an editable install) the old
    machine code would otherwise be reused. The cache lives in __pycache__ next to the
    sources; where that folder is not writable numba uses its own location and this guard
    does nothing (a reinstall rewrites every file, which invalidates numba's cache anyway).
    """
    sources = sorted(_HERE.glob("*.py")) + [_HERE.parent / "laws" / "base.py"]
    digest = hashlib.sha256(b"".join(path.read_bytes() for path in sources)).hexdigest()
    cache = _HERE / "__pycache__"
    stamp = cache / "fricdamp-kernel-sources.sha256"
    try:
        if stamp.exists() and stamp.read_text() == digest:
            return
        cache.mkdir(exist_ok=True)
        for path in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            path.unlink(missing_ok=True)
        stamp.write_text(digest)
    except OSError:
        return


_guard_disk_cache()


def is_pure(module_globals: dict) -> bool:
    """True in the plain-Python copy of a kernel module."""
    return bool(module_globals.get("_FRICDAMP_PURE", False))


def jit(module_globals: dict):
    """Decorator: numba.njit(cache=True), or the identity in the plain-Python copy.

    Variants loaded with :func:`load_variant` compile without the disk cache. Division by
    zero gives inf or nan as in numpy (caught by the loop's finiteness check) instead of
    raising: a function that can raise pays reference-count updates on every call.
    """
    if is_pure(module_globals):
        return lambda function: function
    return njit(cache=not module_globals.get("_FRICDAMP_VARIANT", False), error_model="numpy")


def jit_inline(module_globals: dict):
    """Like :func:`jit`, for small hot helpers inlined into their callers."""
    if is_pure(module_globals):
        return lambda function: function
    return njit(
        cache=not module_globals.get("_FRICDAMP_VARIANT", False),
        inline="always",
        error_model="numpy",
    )


def jit_plain(module_globals: dict, inline: bool = False):
    """Like :func:`jit`, for functions that allocate nothing, compiled without numba's
    reference counting.

    numba copies array arguments (of inlined functions too) with atomic reference-count
    updates and removes them only in simple control flow; in the stepping loop they cost
    more than the arithmetic (measured: 2/3 of a step). Without the runtime there are none,
    and such a function cannot allocate (no ``np.empty``, no ``a[:] = b`` slice copies).
    """
    if is_pure(module_globals):
        return lambda function: function
    return njit(
        cache=not module_globals.get("_FRICDAMP_VARIANT", False),
        error_model="numpy",
        _nrt=False,
        inline="always" if inline else "never",
    )


def sibling(module_globals: dict, name: str):
    """The kernel module `name` of the same flavour (compiled or plain Python)."""
    if is_pure(module_globals):
        return load_pure(name)
    return importlib.import_module(f"fricdamp.sim.{name}")


def load_pure(name: str):
    """Load (once) the plain-Python copy of kernel module `name`."""
    if name not in _PURE_MODULES:
        path = Path(__file__).with_name(f"{name}.py")
        spec = importlib.util.spec_from_file_location(f"fricdamp.sim._pure_{name}", path)
        module = importlib.util.module_from_spec(spec)
        module._FRICDAMP_PURE = True
        _PURE_MODULES[name] = module
        spec.loader.exec_module(module)
    return _PURE_MODULES[name]


_VARIANT_COUNT = 0


def load_variant(name: str, overrides: dict):
    """Load a fresh copy of kernel module `name` whose globals start with `overrides`.

    Used to compile the stepping loop around a user's compiled control law.
    """
    global _VARIANT_COUNT
    _VARIANT_COUNT += 1
    path = Path(__file__).with_name(f"{name}.py")
    spec = importlib.util.spec_from_file_location(
        f"fricdamp.sim._variant_{name}_{_VARIANT_COUNT}", path
    )
    module = importlib.util.module_from_spec(spec)
    for key, value in overrides.items():
        setattr(module, key, value)
    module._FRICDAMP_VARIANT = True
    spec.loader.exec_module(module)
    return module
