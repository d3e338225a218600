"""core.fileio: atomic writes."""
from __future__ import annotations

import os

import pytest

from splineskin.core.fileio import write_atomic


def test_write_atomic_keeps_the_old_file_on_failure(tmp_path, monkeypatch):
    f = tmp_path / "a.txt"
    write_atomic(f, b"old")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        write_atomic(f, b"new")
    assert f.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["a.txt"]
    with pytest.raises(TypeError, match="bytes"):
        write_atomic(f, "text")
