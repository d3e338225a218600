"""Writing files safely: atomic writes, and never over the file a command read.

:func:`write_atomic`: a reader never sees a half-written file, a crash never truncates one.
:func:`refuse_overwrite`: the one rule that an output may not replace its input (the CLI's
``deform`` and ``deform3d``, OBJ saving and the editor's export all ask it).
"""
from __future__ import annotations

import os
import tempfile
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
