"""Writing files safely: atomic writes, and never over the file a command read.

:func:`write_atomic`: a reader never sees a half-written file, a crash never truncates one.
:func:`refuse_overwrite`: the one rule that an output may not replace its input (the CLI's
``deform`` and ``deform3d``, OBJ saving and the editor's export all ask it).
"""
from __future__ import annotations

import os
import re
import tempfile
import time
from pathlib import Path

from splineskin.core.errors import SplineSkinError


def same_file(a, b) -> bool:
    """True when paths ``a`` and ``b`` name the same file (an existing one: by inode; else by
    resolved path)."""
    a, b = Path(a), Path(b)
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return a.resolve() == b.resolve()


def refuse_overwrite(output, source, *, error: type[SplineSkinError] = SplineSkinError,
                     what: str = "input file", hint: str = "choose another output path") -> None:
    """Raise ``error`` when writing ``output`` would replace ``source`` (``None``: nothing to
    protect).

    Example
    -------
    >>> refuse_overwrite("out.svg", "in.svg")
    >>> refuse_overwrite("in.svg", "in.svg")
    Traceback (most recent call last):
    splineskin.core.errors.SplineSkinError: refusing to overwrite the input file 'in.svg'; choose another output path
    """
    if source is not None and same_file(output, source):
        raise error(f"refusing to overwrite the {what} {str(source)!r}; {hint}")


#: A temporary file of :func:`write_atomic`'s naming older than this (seconds) was left by a
#: killed write; the next write to the same target removes it.
STALE_TEMP_SECONDS = 600


def _temp_pattern(name: str) -> "re.Pattern":
    return re.compile(r"\." + re.escape(name) + r"\.[A-Za-z0-9_]{8}\.tmp\Z")


def remove_stale_temps(path) -> list[Path]:
    """Remove the temporary files a killed :func:`write_atomic` of ``path`` left behind
    (our naming ``.NAME.XXXXXXXX.tmp``, older than :data:`STALE_TEMP_SECONDS`); the removed
    paths."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    pattern, now, gone = _temp_pattern(path.name), time.time(), []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return gone
    for entry in entries:
        if not pattern.match(entry.name):
            continue
        try:
            if entry.is_file(follow_symlinks=False) and \
                    now - entry.stat(follow_symlinks=False).st_mtime > STALE_TEMP_SECONDS:
                os.unlink(entry.path)
                gone.append(Path(entry.path))
        except OSError:
            pass  # another process removed or replaced it: not ours to worry about
    return gone


def check_writable(path, error: type[Exception] = SplineSkinError) -> None:
    """Raise ``error`` when ``path`` is a folder or an existing file without write permission
    (checked on the mode bits, so that root does not replace a read-only file silently)."""
    p = Path(path)
    if p.is_dir():
        raise error(f"{str(p)!r} is a folder; give a file name to write")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise error(f"cannot write {str(p)!r}: the folder {str(parent)!r} does not exist")
    try:
        mode = p.stat().st_mode
    except FileNotFoundError:
        return
    except OSError as err:
        raise error(f"cannot write {str(p)!r}: {err.strerror or err}") from None
    if not mode & 0o222:
        raise error(f"refusing to replace the read-only file {str(p)!r}; make it writable "
                    "or choose another output path")


def write_atomic(path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically.

    The bytes go to a temporary file in the same folder (so the final rename cannot cross file
    systems), are flushed and fsync'ed, then ``os.replace`` moves them over ``path``. The
    folder entry is fsync'ed too where the platform allows. Permissions of an existing target
    are kept; a new file gets the usual umask-based mode. On failure the temporary file is
    removed and the exception (``OSError``) propagates; the target is untouched.

    Example
    -------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> write_atomic(p, b"hello"); p.read_bytes()
    b'hello'
    """
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise TypeError(f"data must be bytes, got {type(data).__name__}")
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    check_writable(path, PermissionError)
    remove_stale_temps(path)
    try:
        mode = os.stat(path).st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    try:
        dir_fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(dir_fd)
    except OSError:
        pass  # some file systems do not support fsync on folders; the data itself is safe
    finally:
        os.close(dir_fd)
