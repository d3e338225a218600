"""The editor's gestures and the rest/pose model in words: one table for Help ▸ Gestures, the
canvas docstring and the ring's tooltip (no Qt here).

Why Ctrl+Shift-drag rotates: window managers take Alt-drag (openbox's default, Xfce, many GNOME
and KDE setups move or resize windows with Alt or Super + a mouse button), so Alt-drag may never
reach the editor. No common window manager binds Ctrl+Shift + a mouse button (openbox, Mutter,
KWin, xfwm4, i3, Windows and macOS leave it to the application), and it needs only the left
button, so it works on touchpads and tablets too. Alt-drag is kept for those whose desktop lets
it through. Scale (Shift-drag) never clashed.
"""
from __future__ import annotations

ROTATE = "Ctrl+Shift-drag (or Alt-drag)"
SCALE = "Shift-drag"

#: (section, [(gesture, what it does), ...]) in the order Help shows them.
GESTURES: list[tuple[str, list[tuple[str, str]]]] = [
    ("Handle tool (H)", [
        ("Click on empty canvas", "add a handle (and keep dragging it)"),
        ("Click a handle", "select it"),
        ("Shift-click a handle", "add it to / remove it from the selection"),
        ("Shift-drag on empty canvas", "rubber band: add the handles inside to the selection"),
        ("Drag a pin", "move the selection; under automatic rotations the art bends around "
                       "the other pins as rigidly as it can (puppet)"),
        (ROTATE + " a handle", "rotate the selection about its centre (a pin becomes posed)"),
        (SCALE + " a handle", "scale the selection about its centre (a pin becomes posed)"),
        ("Right-click a handle", "its kind: Auto-rotate (pin), Posed, Starch; Delete"),
        ("Ctrl-drag a handle", "move its rest position (re-rigs; the art stays)"),
        ("Ring knobs", "round knob rotates, square knob scales the selection"),
    ]),
    ("Select tool (V)", [
        ("Drag on empty canvas", "rubber band: select the handles inside (Shift adds)"),
        ("Click on empty canvas", "deselect"),
        ("Handles", "as with the handle tool; never adds a handle"),
    ]),
    ("Selection", [
        ("Ctrl+A", "select every handle"),
        ("Esc", "deselect (during a drag: cancel it)"),
        ("Delete / Backspace", "remove the selected handles (also during a drag)"),
        ("Right-click during a drag", "cancel it"),
    ]),
    ("View (as in Inkscape)", [
        ("1", "zoom 1:1"),
        ("3", "zoom to the selection (or all handles)"),
        ("4", "zoom to the drawing"),
        ("5", "zoom to the page"),
        ("+ / -", "zoom in / out"),
        ("F or Ctrl+0", "fit the drawing"),
        ("Wheel", "zoom about the cursor"),
        ("Middle-drag or Space+drag", "pan"),
    ]),
    ("Joint tool (J)", [
        ("Click a badge", "menu of joint kinds and Pinned"),
    ]),
    ("Timeline (Animation menu)", [
        ("Ctrl+T", "show / hide the timeline (it opens by itself once there is a key)"),
        ("K", "set a key at the current frame from the handles' transforms"),
        ("Shift+K", "delete the key at the current frame"),
        ("Space (tap)", "play / pause (Space held with a drag still pans)"),
        ("L", "loop playback on / off"),
        ("Home / End", "first / last frame"),
        ("[ / ]", "previous / next key"),
        (", / .", "previous / next frame"),
        ("Click or drag on the ruler", "scrub: the handles take the frame's pose"),
        ("Drag a key's diamond", "retime the key (the whole pose moves to the new frame)"),
        ("O", "onion skin: the frames before (red) and after (green) drawn faintly"),
        ("Ctrl+Shift+E", "export the animation (SVG, Lottie, GIF, WebP, frames)"),
    ]),
]

PINS = (
    "Settings ▸ Rotations ▸ Automatic (new drawings start so): every handle is a pin, drawn as "
    "a disc; drag one and the others hold their place while the art between them bends as "
    "rigidly as it can, each handle's rotation solved (as Puppet Warp does). Rotating or "
    "scaling a handle makes it posed (a square): it keeps the rotation and scale you gave it. "
    "Starch (a dashed diamond) pins nothing and stiffens the art around it. Auto-rotate, in "
    "the inspector or a handle's right-click menu, makes it a pin again. A pin added to a bent "
    "drawing keeps the rest drawing: the art does not jump. Manual rotations: a handle turns "
    "only when you rotate it, and dragging it stretches the art between the handles.")

REST_AND_POSE = (
    "A handle's transform bends the rest drawing. Reset Pose (Ctrl+R) sets every transform back "
    "to the identity: the rest drawing again. Removing or re-placing a handle on a bent drawing "
    "(or, under manual rotations, adding one) keeps the art where it is: the bent drawing "
    "becomes the new rest drawing and every "
    "handle starts again from the identity there, so Reset Pose then returns to that bent "
    "shape. File ▸ Revert to Original goes back to the drawing as in its file, in one undoable "
    "step, with every handle (those added since too) at its place on the original art. "
    "Keys store poses about the rest drawing: when it changes that way, every key follows, so "
    "each handle keeps its path through the keys.")

EXPORT_SETTINGS = (
    "File ▸ Export Settings… (keyboard: Alt+F, N) sets how the bent drawing is written. "
    "Pictures that bend are resampled at each picture's own resolution, or at N pixels per inch "
    "of the page (1–10000; 96 is one pixel per CSS pixel, 300 for print) — in every SVG written, "
    "the settled view, and animation frames and movies (as the command line's --image-dpi). "
    "Text as outlines (the same switch as File ▸ Text as Outlines on Export) writes text as its "
    "glyph outlines bent with the art in Export Deformed and Export Plain SVG (--text-to-paths), "
    "and the settled view shows it so; animations keep text as text. The settings are kept "
    "for the next session.")

RING_TOOLTIP = (f"Round knob: rotate · square knob: scale\n"
                f"On a handle: {ROTATE} rotates, {SCALE} scales")


def gestures_html() -> str:
    """Help ▸ Gestures as an HTML table (no wrapping inside the gesture column)."""
    rows = []
    for section, items in GESTURES:
        rows.append(f"<tr><td colspan='2'><h3>{section}</h3></td></tr>")
        rows += [f"<tr><td style='white-space:nowrap; padding-right:16px'><b>{g}</b></td>"
                 f"<td>{w}</td></tr>" for g, w in items]
    return ("<table cellspacing='2'>" + "".join(rows) + "</table>"
            f"<h3>Pins, posed and starch</h3><p>{PINS}</p>"
            f"<h3>Rest and pose</h3><p>{REST_AND_POSE}</p>"
            f"<h3>Export settings</h3><p>{EXPORT_SETTINGS}</p>")


def gestures_text() -> str:
    """The same table as plain text (the canvas docstring, terminals)."""
    out = []
    for section, items in GESTURES:
        out.append(section + ":")
        out += [f"  {g:<32} {w}" for g, w in items]
    return "\n".join(out)
