"""SVG in and out, Qt-free: every SVG rule the project uses lives once in here.

- :mod:`.numbers` — the number grammar, comma-wsp lists, lengths and their units, number text
- :mod:`.xmltree` — safe XML reading (entities, limits) with byte offsets, namespaces
- :mod:`.pathdata` — path data ``d`` → cubic sub-paths (what each command means), cubics → ``d``
- :mod:`.pathtokens` — the path-data tokenizer: command letters, number runs, its errors
- :mod:`.subpaths` — sub-paths as cubics (``SubPath``, ``ParsedPath``) and the closing rules
- :mod:`.arcs` — elliptical arcs → cubics within a tolerance (SVG 1.1 F.6)
- :mod:`.shapes` — rect, circle, ellipse, line, polyline, polygon → cubic sub-paths
- :mod:`.transform` — the ``transform`` and ``viewBox`` / ``preserveAspectRatio`` grammars
- :mod:`.style` — the presentation-style cascade (attributes, ``<style>`` rules, ``style``)
- :mod:`.paint` — colours, opacity, gradients, strokes: what an element is painted with
- :mod:`.document` — the document model and its reader (:func:`~.document.load`)
- :mod:`.writer` — the splice writer (:func:`~.writer.save`, :func:`~.writer.export`)
- :mod:`.tags` — byte edits of start tags: attributes as written, escaping, :func:`~.tags.splice`
"""
