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
