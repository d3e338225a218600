"""Animation, Qt-free: keyframed poses, all frames solved at once, animated exports.

- :mod:`.easing` — per-key easing: linear, hold, CSS/Lottie cubic-Bézier ease curves
- :mod:`.keys` — poses and keyframes, the rig's ``animation`` block, decomposed interpolation
- :mod:`.solve` — every frame of an animation in one matrix product (flexible per frame,
  adaptive refinement over all frames)
- :mod:`.svganim` — animated SVG (``<animate attributeName="d">`` and the paint alongside)
- :mod:`.lottie` — Lottie (bodymovin) JSON: shape layers with path keyframes
- :mod:`.lottiepaint` — its paint following the deformation: strokes, fills, gradients
- :mod:`.lottievalues` — its property values: static, animated, keyframes, rounding
- :mod:`.lottieimages` — its pictures: image layers moved by each picture's affine map
- :mod:`.lottiedrops` — what it leaves out, announced one line per kind
- :mod:`.frames` — frame sequences (SVG, PNG), GIF and WebP, rendered in worker processes
"""
