"""The Inkscape extension: ``.inx`` files and a launcher that run this SplineSkin on a document.

:mod:`.install` writes and removes them (``splineskin inkscape install|uninstall``);
:mod:`.extension` is what the launcher runs: Inkscape's options and document in, the deformed
document out on stdout (Inkscape's effect protocol, 1.0 and later).
"""
