"""How the document shows the parts it owns: read-only views and forwarded methods (no state).

The document owns its parts (the solver, the animation track, the rest drawing, the rest
editor); other rooms talk to the document only, so it exposes a part's state as a read-only
:func:`view` and a part's method as a :func:`forward` that keeps its docstring. :func:`frozen`
is the read-only copy an undo snapshot keeps.
"""
from __future__ import annotations

import numpy as np


def frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64, copy=True)
    a.setflags(write=False)
    return a


def view(owner: str, name: str, doc: str) -> property:
    """A read-only view of ``self.<owner>.<name>``: the owned part holds that state."""
    return property(lambda self: getattr(getattr(self, owner), name), doc=doc)


def forward(owner: str, fn):
    """A document method that calls ``fn`` (a method of the owned part ``self.<owner>``, whose
    docstring it takes) with its arguments: the part holds the state, the document is the one
    other rooms talk to."""
    name = fn.__name__

    def method(self, *args, **kwargs):
        return getattr(getattr(self, owner), name)(*args, **kwargs)
    method.__name__, method.__qualname__, method.__doc__ = name, name, fn.__doc__
    return method
