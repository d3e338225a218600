"""Font faces for text outlines: the files fontconfig resolves, read with fontTools.

:func:`resolve` turns a CSS ``font-family`` list with a weight and a style into a
:class:`Face` — the file ``fc-match`` names for the first family of the list that fontconfig
has (a generic family, ``sans-serif`` …, takes whatever fontconfig picks for it, as the
editor's exact view does: ``app/graphics/render.py`` asks Qt, which asks fontconfig). A face
gives glyph names, advances, pair kerning (the ``kern`` feature's GPOS pair adjustments, else
the legacy ``kern`` table) and outlines in font units (components decomposed).

Thread: any (a lock guards the caches; fontTools reads tables lazily). Cost: one ``fc-match``
process per distinct (family, weight, style), cached; a face's tables are read on first use.

Example
-------
>>> face = resolve("DejaVu Sans", 400, "normal")                       # doctest: +SKIP
>>> face.glyph("A"), face.units_per_em                                 # doctest: +SKIP
('A', 2048)
"""
from __future__ import annotations

import io
import shutil
import subprocess
import threading
from dataclasses import dataclass, field
from functools import lru_cache

#: Families fontconfig resolves to a configured default (any installed face is right).
GENERIC = frozenset({"serif", "sans-serif", "monospace", "cursive", "fantasy", "system-ui"})
#: CSS weights → fontconfig weight names.
_FC_WEIGHTS = {100: "thin", 200: "extralight", 300: "light", 400: "regular", 500: "medium",
               600: "demibold", 700: "bold", 800: "extrabold", 900: "black"}
_LOCK = threading.RLock()


@dataclass(eq=False)
class Face:
    """One font face: ``path`` and ``index`` (in a collection) of its file, ``family`` as
    fontconfig names it. Tables are read on first use (see the module docstring)."""

    path: str
    index: int
    family: str
    _cache: dict = field(default_factory=dict, repr=False)

    def _font(self):
        font = self._cache.get("font")
        if font is None:
            from fontTools.ttLib import TTFont
            # read into memory: a lazy font on a file would hold it open for the session
            with open(self.path, "rb") as f:
                font = TTFont(io.BytesIO(f.read()), fontNumber=self.index, lazy=True)
            self._cache["font"] = font
            self._cache["cmap"] = font.getBestCmap() or {}
            self._cache["glyphs"] = font.getGlyphSet()
            self._cache["outlines"] = {}
        return font

    def usable(self) -> bool:
        """Whether the file reads as a font with the tables text needs (cached)."""
        with _LOCK:
            if "usable" not in self._cache:
                try:
                    font = self._font()
                    ok = all(t in font for t in ("head", "hmtx", "cmap"))
                # a broken or truncated file fails in many ways inside fontTools (struct,
                # key, assertion, TTLibError …): any of them means "no face here"
                except Exception:   # noqa: BLE001
                    ok = False
                self._cache["usable"] = ok
            return self._cache["usable"]

    @property
    def units_per_em(self) -> int:
        with _LOCK:
            return int(self._font()["head"].unitsPerEm)

    def glyph(self, char: str) -> str | None:
        """The glyph name of ``char`` (one code point), None when the face has none."""
        with _LOCK:
            self._font()
            return self._cache["cmap"].get(ord(char))

    def advance(self, glyph: str) -> float:
        """Horizontal advance of ``glyph`` in font units."""
        with _LOCK:
            return float(self._font()["hmtx"][glyph][0])

    def kerning(self, left: str, right: str) -> float:
        """Pair kerning of ``left`` then ``right`` in font units (0 when none)."""
        with _LOCK:
            if "kern" not in self._cache:
                self._cache["kern"] = _pair_tables(self._font())
            for table in self._cache["kern"]:
                value = table(left, right)
                if value is not None:
                    return float(value)
            return 0.0

    def outline(self, glyph: str):
        """The glyph's drawing (a fontTools recording, font units, y up; components
        decomposed): replay it with ``recording.replay(pen)``."""
        with _LOCK:
            self._font()
            rec = self._cache["outlines"].get(glyph)
            if rec is None:
                from fontTools.pens.recordingPen import DecomposingRecordingPen
                rec = DecomposingRecordingPen(self._cache["glyphs"])
                self._cache["glyphs"][glyph].draw(rec)
                self._cache["outlines"][glyph] = rec
            return rec


def _pair_tables(font) -> list:
    """Callables (left, right) → kerning in font units or None (the pair is not theirs), in
    lookup order: the GPOS ``kern`` feature's pair adjustments, then the ``kern`` table."""
    out = []
    if "GPOS" in font and font["GPOS"].table.LookupList is not None:
        gpos = font["GPOS"].table
        wanted = sorted({i for rec in gpos.FeatureList.FeatureRecord
                         if rec.FeatureTag == "kern" for i in rec.Feature.LookupListIndex})
        for i in wanted:
            lookup = gpos.LookupList.Lookup[i]
            for sub in lookup.SubTable:
                kind = lookup.LookupType
                if kind == 9:   # an extension: the real subtable inside
                    kind, sub = sub.ExtensionLookupType, sub.ExtSubTable
                if kind == 2 and sub.Format in (1, 2):
                    out.append(_pair_pos(sub))
    if not out and "kern" in font:
        for sub in getattr(font["kern"], "kernTables", []):
            pairs = getattr(sub, "kernTable", None)
            if pairs:
                out.append(lambda a, b, p=pairs: p.get((a, b)))
    return out


def _pair_pos(sub):
    """A GPOS PairPos subtable (format 1: glyph pairs, 2: class pairs) as a callable."""
    covered = set(sub.Coverage.glyphs)

    def xadvance(record):
        return getattr(record, "XAdvance", 0) if record is not None else 0

    if sub.Format == 1:
        sets = {g: {r.SecondGlyph: r.Value1 for r in ps.PairValueRecord}
                for g, ps in zip(sub.Coverage.glyphs, sub.PairSet)}

        def pair(left, right):
            hit = sets.get(left, {})
            return xadvance(hit[right]) if right in hit else None
        return pair
    c1, c2 = sub.ClassDef1.classDefs, sub.ClassDef2.classDefs

    def pair(left, right):
        if left not in covered:
            return None
        return xadvance(sub.Class1Record[c1.get(left, 0)].Class2Record[c2.get(right, 0)].Value1)
    return pair


def css_weight(value: str | None, parent: int = 400) -> int:
    """A CSS ``font-weight`` (``normal``, ``bold``, ``bolder``, ``lighter``, 100–900) as a
    number; ``parent`` is the inherited weight that ``bolder``/``lighter`` are relative to."""
    v = (value or "").strip().lower()
    if v in ("", "inherit"):
        return parent
    if v == "normal":
        return 400
    if v == "bold":
        return 700
    if v == "bolder":
        return 400 if parent < 400 else 700 if parent < 600 else 900
    if v == "lighter":
        return 100 if parent < 600 else 400 if parent < 800 else 700
    try:
        return min(900, max(100, int(round(float(v) / 100.0)) * 100))
    except ValueError:
        return parent


def families(value: str | None) -> list[str]:
    """The names of a CSS ``font-family`` list, quotes removed (``'"A B", serif'`` → two)."""
    out = []
    for part in (value or "").split(","):
        name = part.strip().strip("'\"").strip()
        if name:
            out.append(name)
    return out


def _escape(name: str) -> str:
    """A family name as a fontconfig pattern element (``-``, ``:``, ``,``, ``\\`` escaped)."""
    return "".join("\\" + c if c in "\\-:," else c for c in name)


@lru_cache(maxsize=512)
def fc_match(family: str, weight: int = 400, style: str = "normal") -> Face | None:
    """The face fontconfig picks for one family (None without ``fc-match`` or a font file)."""
    exe = shutil.which("fc-match")
    if exe is None:
        return None
    slant = {"italic": ":slant=italic", "oblique": ":slant=oblique"}.get(style, "")
    pattern = f"{_escape(family)}:weight={_FC_WEIGHTS.get(weight, 'regular')}{slant}"
    try:
        res = subprocess.run([exe, "-f", "%{file}\\t%{index}\\t%{family}", pattern],
                             capture_output=True, text=True, timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    parts = res.stdout.strip().split("\t")
    if res.returncode != 0 or len(parts) != 3 or not parts[0]:
        return None
    try:
        index = int(parts[1] or 0)
    except ValueError:
        index = 0
    return Face(parts[0], index, parts[2])


@lru_cache(maxsize=512)
def resolve(family_list: str, weight: int = 400, style: str = "normal") -> Face | None:
    """The face of CSS ``font-family`` ``family_list`` at ``weight`` (100–900) and ``style``
    (``normal``, ``italic``, ``oblique``): the first family fontconfig has by that name, or the
    first generic family's face; None when neither (the text then stays text)."""
    for name in families(family_list):
        face = fc_match(name, weight, style)
        if face is None:
            continue
        if name.lower() in GENERIC:
            return face
        names = {n.strip().lower() for n in face.family.split(",")}
        if name.lower() in names:
            return face
    return None
