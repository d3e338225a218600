"""Check that this machine can open the editor's window before `make run` starts it.

PySide6 wheels carry Qt but not the X11/xcb system libraries its window plugin links against
(Qt ≥ 6.5 also needs ``libxcb-cursor0``); a fresh Debian machine often lacks some. Without
them Qt aborts with "could not load the Qt platform plugin xcb". This script lists what is
missing (``ldd`` on the plugin) and names the Debian packages; run as root with apt-get present
it installs them. It imports no Qt module, so it cannot crash the way Qt would.

    python tools/preflight.py         # exit 0: ready; 1: something is missing (message printed)
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

#: shared library → Debian package providing it
PACKAGES = {
    "libxcb-cursor.so.0": "libxcb-cursor0", "libxcb-icccm.so.4": "libxcb-icccm4",
    "libxcb-image.so.0": "libxcb-image0", "libxcb-keysyms.so.1": "libxcb-keysyms1",
    "libxcb-render-util.so.0": "libxcb-render-util0", "libxcb-randr.so.0": "libxcb-randr0",
    "libxcb-shape.so.0": "libxcb-shape0", "libxcb-xkb.so.1": "libxcb-xkb1",
    "libxcb-xfixes.so.0": "libxcb-xfixes0", "libxcb-sync.so.1": "libxcb-sync1",
    "libxcb-shm.so.0": "libxcb-shm0", "libxcb-render.so.0": "libxcb-render0",
    "libxcb-util.so.1": "libxcb-util1", "libxcb.so.1": "libxcb1",
    "libxkbcommon-x11.so.0": "libxkbcommon-x11-0", "libxkbcommon.so.0": "libxkbcommon0",
    "libX11-xcb.so.1": "libx11-xcb1", "libX11.so.6": "libx11-6", "libGL.so.1": "libgl1",
    "libEGL.so.1": "libegl1", "libfontconfig.so.1": "libfontconfig1",
    "libfreetype.so.6": "libfreetype6", "libdbus-1.so.3": "libdbus-1-3",
    "libglib-2.0.so.0": "libglib2.0-0",
}


def xcb_plugin() -> Path | None:
    """Path of PySide6's xcb platform plugin, found without importing Qt."""
    import importlib.util

    spec = importlib.util.find_spec("PySide6")
    if spec is None or not spec.submodule_search_locations:
        return None
    p = Path(list(spec.submodule_search_locations)[0]) / "Qt" / "plugins" / "platforms" / "libqxcb.so"
    return p if p.exists() else None


def missing_libraries(plugin: Path) -> list[str]:
    """Shared libraries ``ldd`` cannot find for ``plugin``."""
    try:
        out = subprocess.run(["ldd", str(plugin)], capture_output=True, text=True, check=False).stdout
    except OSError:
        return []
    return sorted({line.split()[0] for line in out.splitlines() if "not found" in line})


def main() -> int:
    if sys.platform != "linux" or os.environ.get("QT_QPA_PLATFORM", "").startswith(("offscreen", "wayland")):
        return 0
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        print("splineskin: no display (DISPLAY is not set). Run `make run` in a desktop session, "
              "or under Xvfb; headless: `.venv/bin/splineskin FILE.svg --screenshot out.png`.",
              file=sys.stderr)
        return 1
    plugin = xcb_plugin()
    if plugin is None:
        return 0
    missing = missing_libraries(plugin)
    if not missing:
        return 0
    pkgs = sorted({PACKAGES.get(lib, lib) for lib in missing})
    print(f"splineskin: Qt's window plugin needs {', '.join(missing)}", file=sys.stderr)
    if os.geteuid() == 0 and shutil.which("apt-get"):
        print(f"splineskin: installing {' '.join(pkgs)} with apt-get", file=sys.stderr)
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        ok = subprocess.run(["apt-get", "install", "-y", "-q", *pkgs], env=env).returncode == 0
        if not ok:
            ok = (subprocess.run(["apt-get", "update", "-q"], env=env).returncode == 0 and
                  subprocess.run(["apt-get", "install", "-y", "-q", *pkgs], env=env).returncode == 0)
        if ok and not missing_libraries(plugin):
            return 0
    print(f"splineskin: install them with: sudo apt-get install {' '.join(pkgs)}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
