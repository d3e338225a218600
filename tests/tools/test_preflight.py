"""tools/preflight.py: what `make run` checks before opening a window (no Qt involved)."""
from __future__ import annotations

import subprocess
from pathlib import Path

import importlib.util

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("preflight", ROOT / "tools" / "preflight.py")
preflight = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(preflight)


def test_missing_libraries_are_read_from_ldd(monkeypatch):
    out = ("\tlibGL.so.1 => /lib/libGL.so.1 (0x1)\n"
           "\tlibxcb-cursor.so.0 => not found\n"
           "\tlibxcb-icccm.so.4 => not found\n")
    monkeypatch.setattr(subprocess, "run",
                        lambda *a, **k: subprocess.CompletedProcess(a, 0, stdout=out, stderr=""))
    assert preflight.missing_libraries(Path("/x/libqxcb.so")) == ["libxcb-cursor.so.0",
                                                                  "libxcb-icccm.so.4"]
    assert {preflight.PACKAGES[lib] for lib in ("libxcb-cursor.so.0", "libxcb-icccm.so.4")} == \
        {"libxcb-cursor0", "libxcb-icccm4"}


def test_no_display_is_a_clear_message(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setenv("QT_QPA_PLATFORM", "xcb")
    assert preflight.main() == 1
    assert "no display" in capsys.readouterr().err


def test_offscreen_needs_nothing(monkeypatch):
    monkeypatch.setenv("QT_QPA_PLATFORM", "offscreen")
    assert preflight.main() == 0
