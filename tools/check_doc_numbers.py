"""Check that no number of an old README was lost when its text moved into docs/.

    python tools/check_doc_numbers.py [OLD_REV]      (default OLD_REV: 416e1a9, the 602-line README)

Every number token (``\\d+`` with ``.``/``,`` groups: ``1.860``, ``100,006``) of ``README.md`` at
OLD_REV must occur at least as often in the working tree's README.md and the docs/ pages that
took its text over (for docs/ pages that existed at OLD_REV, only the occurrences they gained
count). Prints the tokens that fall short and exits 1 when there are any. A documentation
helper, not a test: it reads git history.
"""
from __future__ import annotations

import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOKEN = re.compile(r"\d+(?:[.,]\d+)*")
PAGES = ("README.md", "docs/BENCHMARKS.md", "docs/CLI.md", "docs/RIG.md", "docs/METHOD.md",
         "docs/API.md", "docs/3D.md")


def old_text(rev: str, path: str) -> str:
    """``path`` at ``rev`` ('' when it did not exist there)."""
    run = subprocess.run(["git", "show", f"{rev}:{path}"], cwd=ROOT, capture_output=True,
                         text=True)
    return run.stdout if run.returncode == 0 else ""


def numbers(text: str) -> Counter:
    return Counter(TOKEN.findall(text))


def main(argv: list[str]) -> int:
    rev = argv[0] if argv else "416e1a9"
    want = numbers(old_text(rev, "README.md"))
    have = Counter()
    for page in PAGES:
        now = ROOT / page
        gained = numbers(now.read_text(encoding="utf-8")) if now.exists() else Counter()
        if page != "README.md":
            gained.subtract(numbers(old_text(rev, page)))
        have.update({k: v for k, v in gained.items() if v > 0})
    short = {tok: (n, have[tok]) for tok, n in want.items() if have[tok] < n}
    distinct_missing = [tok for tok in want if have[tok] == 0]
    print(f"{sum(want.values())} number tokens ({len(want)} distinct) in README.md at {rev}")
    print(f"distinct tokens found nowhere in the new pages: {len(distinct_missing)} {distinct_missing}")
    print(f"tokens with fewer occurrences than before: {len(short)}")
    for tok, (n, h) in sorted(short.items()):
        print(f"  {tok!r}: {n} before, {h} now")
    return 1 if short else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
