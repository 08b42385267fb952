"""numba options in one place (STUMPY style).

Every kernel is written once as plain Python and compiled with ``kernel()``; ``rebind`` runs
the same source with plain-Python callees for the ``--engine python`` engine.
``NUMBA_DISABLE_JIT=1`` turns every kernel into its Python source (used for coverage).
"""

from __future__ import annotations

import numba

#: cache=True: a warm process has its kernels ready ~0.2 s after import instead of 1-3.5 s.
#: nogil=True: kernels release the GIL so the UI thread keeps drawing while a tick runs.
#: boundscheck stays off: tests compare against the Python engine, which does check bounds.
JIT_OPTIONS = dict(cache=True, nogil=True, fastmath=False, boundscheck=False, error_model="numpy")


# ---------------------------------------------------------------- a cache that cannot go stale
# numba stamps a cached kernel with the content of the ONE file that defines it.  Our kernels
# fold constants and callees from other modules (materials tables, the hash, rebind's
# specialisations), so an edit there left kernels loading stale machine code from the cache:
# it was seen as a stress "rerun" violation that vanished with the cache.  Every kernel of the
# package is therefore stamped with its file's stamp AND a digest of every source file of the
# layers kernels live in (core, simulation, generation): any edit there recompiles them all.
# Installed copies never change, so this costs nothing but a ~ms digest at the first compile.
_PACKAGE_DIR = __file__.rsplit("/", 2)[0] if "/" in __file__ else "."
_KERNEL_LAYERS = ("core", "simulation", "generation")
_DIGEST: list[str] = []


def sources_digest() -> str:
    """sha256 over the kernel layers' .py files (names and contents, in sorted order)."""
    if not _DIGEST:
        import hashlib
        import os

        h = hashlib.sha256()
        for layer in _KERNEL_LAYERS:
            d = os.path.join(_PACKAGE_DIR, layer)
            for name in sorted(os.listdir(d)) if os.path.isdir(d) else ():
                if name.endswith(".py"):
                    h.update(f"{layer}/{name}\0".encode())
                    with open(os.path.join(d, name), "rb") as f:
                        h.update(f.read())
        _DIGEST.append(h.hexdigest())
    return _DIGEST[0]


def _install_package_stamp() -> None:
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - another numba layout: keep numba's own stamps
        return
    import os

    root = os.path.abspath(_PACKAGE_DIR) + os.sep

    def stamped(base):
        class Locator(base):
            def get_source_stamp(self):
                return (super().get_source_stamp(), sources_digest())

            @classmethod
            def from_function(cls, py_func, py_file):
                if not os.path.abspath(py_file).startswith(root):
                    return None  # not ours: numba's own locators decide
                return super().from_function(py_func, py_file)

        Locator.__name__ = Locator.__qualname__ = "PackageStamped" + base.__name__
        return Locator

    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    if impl is None:  # pragma: no cover - another numba layout: keep numba's own stamps
        return
    classes = impl._locator_classes
    if not any(c.__name__.startswith("PackageStamped") for c in classes):
        ours = [stamped(caching.UserProvidedCacheLocator), stamped(caching.InTreeCacheLocator)]
        classes[0:0] = ours


_install_package_stamp()


def kernel(fn):
    """Compile ``fn`` with the project's options (lazily, on first call)."""
    return numba.njit(**JIT_OPTIONS)(fn)


def rebind(fn, name=None, **overrides):
    """A copy of the plain function ``fn`` whose named globals are replaced.

    Used three ways: to compile a scalar helper whose callees are compiled helpers; to
    specialise one kernel source into several compiled loops (numba folds module globals into
    constants, so ``rebind(k, "k_classic", RULES=0)`` compiles a loop with the other ruleset's
    branches removed); and to run a kernel's source with plain-Python callees (``python``
    engine).  ``name`` must differ between specialisations that are compiled: numba's on-disk
    cache is keyed by the qualified name, not by the globals.
    """
    import types

    src = getattr(fn, "py_func", fn)
    g = dict(src.__globals__)
    g.update(overrides)
    out = types.FunctionType(src.__code__, g, name or src.__name__, src.__defaults__, src.__closure__)
    out.__qualname__ = name or src.__qualname__
    return out
