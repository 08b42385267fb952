"""The on-disk kernel cache is stamped with every kernel layer's sources, not only the file
that defines a kernel (an edit to a table or callee in another module once left stale machine
code in the cache)."""

from __future__ import annotations

from pathlib import Path

from numba.core import caching

from inprofundis_tui.core import jitconfig as J
from inprofundis_tui.simulation import water


def _impl():
    return getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")


def test_package_locators_come_first_and_only_take_our_files(tmp_path):
    classes = _impl()._locator_classes
    ours = [c for c in classes if c.__name__.startswith("PackageStamped")]
    assert len(ours) == 2 and classes[:2] == ours  # installed once, ahead of numba's own
    outside = tmp_path / "elsewhere.py"
    outside.write_text("def f():\n    return 1\n")
    ns: dict = {}
    exec(compile(outside.read_text(), str(outside), "exec"), ns)
    assert all(c.from_function(ns["f"], str(outside)) is None for c in ours)


def test_a_package_kernel_is_stamped_with_the_sources_digest():
    fn = getattr(water.water_tick_level, "py_func", water.water_tick_level)
    path = fn.__code__.co_filename
    loc = next(loc for c in _impl()._locator_classes
               if (loc := c.from_function(fn, path)) is not None)
    assert loc.__class__.__name__.startswith("PackageStamped")
    own, digest = loc.get_source_stamp()
    assert digest == J.sources_digest()
    assert own == caching.InTreeCacheLocator(fn, path).get_source_stamp()


def test_the_digest_changes_with_any_kernel_layer_file(tmp_path, monkeypatch):
    for layer in ("core", "simulation", "generation", "tui"):
        (tmp_path / layer).mkdir()
        (tmp_path / layer / "a.py").write_text("X = 1\n")
    monkeypatch.setattr(J, "_PACKAGE_DIR", str(tmp_path))

    def digest():
        monkeypatch.setattr(J, "_DIGEST", [])
        return J.sources_digest()

    first = digest()
    assert digest() == first  # stable
    (tmp_path / "tui" / "a.py").write_text("X = 2\n")  # not a kernel layer
    assert digest() == first
    (tmp_path / "core" / "a.py").write_text("X = 2\n")  # a table a kernel folds in
    second = digest()
    assert second != first
    Path(tmp_path / "generation" / "b.py").write_text("")  # a new module
    assert digest() != second
