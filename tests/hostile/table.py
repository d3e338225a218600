"""Run the hostile suite's cases and print the per-class table (``python -m tests.hostile.table``)."""
from __future__ import annotations

import sys
import tempfile
from collections import Counter, defaultdict
from pathlib import Path

from tests.hostile.case import outcome_class, problems, run_case
from tests.hostile.test_hostile import CASES


def main(argv=None) -> int:
    only = list(argv or sys.argv[1:])
    verbose = "-v" in only
    only = [o for o in only if o != "-v"]
    counts: dict = defaultdict(Counter)
    fails = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, case in enumerate(CASES):
            if only and not any(o in case.id for o in only):
                continue
            o = run_case(case, Path(tmp) / str(i))
            kind = outcome_class(case, o)
            if verbose:
                print(f"{o.seconds:7.2f}s {kind:12s} {case.id}", file=sys.stderr, flush=True)
            counts[case.cls][kind] += 1
            if kind == "other":
                fails.append((case.id, problems(case, o)))
    print("| class | cases | clear error | ok | other |\n|---|---|---|---|---|")
    total = Counter()
    for cls, c in counts.items():
        n = sum(c.values())
        total.update(c)
        print(f"| {cls} | {n} | {c['clear error']} | {c['ok']} | {c['other']} |")
    print(f"| all | {sum(total.values())} | {total['clear error']} | {total['ok']} | "
          f"{total['other']} |")
    for cid, bad in fails:
        print(f"\n--- {cid}")
        for b in bad:
            print("   ", b[-1500:].replace("\n", "\n    "))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
