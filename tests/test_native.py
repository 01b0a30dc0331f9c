"""Shared libraries from the package's sources: built once into the cache, or a reason why not."""

from __future__ import annotations

import shutil

import pytest

from anthro_stack import native

needs_cc = pytest.mark.skipif(
    shutil.which(native.compiler("c")) is None, reason="no C compiler on this machine"
)


@needs_cc
def test_a_library_is_built_once_then_loaded_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    source = tmp_path / "one.c"
    source.write_text("int one(void) { return 1; }\n")
    path, why = native.build("one", [source], "c", ["-O2"])
    assert path is not None and why == "" and path.parent == tmp_path / "cache" / "anthro_stack"
    monkeypatch.setenv("CC", "no-such-compiler")  # (a cached build needs no compiler)
    assert native.build("one", [source], "c", ["-O2"]) == (path, "")
    source.write_text("int one(void) { return 2; }\n")  # an edit builds anew: no compiler now
    again, why = native.build("one", [source], "c", ["-O2"])
    assert again is None and "no c compiler ('no-such-compiler' not found; set CC)" == why


@needs_cc
def test_a_failing_source_names_the_file_and_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    good, bad = tmp_path / "good.c", tmp_path / "bad.c"
    good.write_text("int good(void) { return 1; }\n")
    bad.write_text("int bad(void) { return }\n")
    path, why = native.build("two", [good, bad], "c", ["-O2"])
    assert path is None and "failed on bad.c" in why
    assert list((tmp_path / "cache" / "anthro_stack").iterdir()) == []


def test_an_unknown_language_is_refused():
    with pytest.raises(ValueError, match="language='fortran'; valid: c, c"):
        native.compiler("fortran")
