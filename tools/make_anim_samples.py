"""Write the bundled animation rigs: ``sample_svgs/shell.anim.skin.json`` (the shell waving
over 48 frames at 24 fps: the fan opens and closes, the hinge stays, the whole shell bobs).

Run from the checkout: ``python tools/make_anim_samples.py``. The rig is made from our own
formulas (no randomness), so running it again gives the same file.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from splineskin.core.anim.keys import Animation, Key
from splineskin.core.geometry import affine
from splineskin.core.rig import Handle, Rig, save_rig
from splineskin.core.svg import document as svgdoc

ROOT = Path(__file__).resolve().parents[1]


def shell_rig() -> Rig:
    doc = svgdoc.load(str(ROOT / "sample_svgs" / "shell.svg"))
    # hinge (bottom centre), left and right wing tips, the top of the fan, the foot
    handles = np.array([[200.0, 262.0], [40.0, 208.0], [360.0, 208.0], [200.0, 140.0],
                        [200.0, 290.0]])
    k = len(handles)

    def pose(spread: float, lift: float, tilt: float) -> np.ndarray:
        """The fan opened by ``spread`` degrees per wing, lifted by ``lift`` px, tilted."""
        hinge = handles[0]
        wing = [affine.rotate(-spread, *hinge), affine.rotate(spread, *hinge)]
        top = affine.compose(affine.translate(0, -lift), affine.rotate(tilt, *handles[3]))
        T = [affine.IDENTITY, wing[0], wing[1], top, affine.IDENTITY]
        bob = affine.compose(affine.translate(0, -0.25 * lift), affine.rotate(tilt, *hinge))
        return np.array([affine.compose(bob, t) for t in T])

    keys = [Key(0, np.tile(affine.IDENTITY, (k, 1, 1)), "ease-in-out"),
            Key(12, pose(14.0, 30.0, -6.0), "ease-in-out"),
            Key(24, pose(-6.0, -8.0, 0.0), "ease-in-out"),
            Key(36, pose(10.0, 20.0, 8.0), "ease-in-out"),
            Key(47, np.tile(affine.IDENTITY, (k, 1, 1)), "linear")]
    anim = Animation(fps=24, frames=48, keys=keys,
                     poses={"open": pose(14.0, 30.0, -6.0), "closed": pose(-6.0, -8.0, 0.0)})
    return Rig(handles=[Handle(h) for h in handles], weights={"kind": "bbw", "region": "shape"},
               source={"name": "shell.svg", "sha256": doc.sha256}, animation=anim)


def main() -> int:
    out = ROOT / "sample_svgs" / "shell.anim.skin.json"
    save_rig(shell_rig(), out)
    print(f"wrote {out.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
