"""Run the hostile suite's cases and print the per-class table (``python -m tests.hostile.table``)."""
from __future__ import annotations

import sys
import tempfile
from collections import Counter, defaultdict
from pathlib import Path

from tests.hostile.case import FAILURES, failures, outcome_class, problems, run_case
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
            for f in failures(case, o):
                counts[case.cls][f] += 1
            if kind == "other":
                fails.append((case.id, problems(case, o)))
    cols = ("clear error", "ok", "other") + FAILURES
    print("| class | cases | " + " | ".join(cols) + " |\n" + "|---" * (len(cols) + 2) + "|")
    total = Counter()
    for cls, c in counts.items():
        total.update(c)
        print(f"| {cls} | {sum(c[k] for k in cols[:3])} | " + " | ".join(str(c[k]) for k in cols)
              + " |")
    print(f"| all | {sum(total[k] for k in cols[:3])} | "
          + " | ".join(str(total[k]) for k in cols) + " |")
    for cid, bad in fails:
        print(f"\n--- {cid}")
        for b in bad:
            print("   ", b[-1500:].replace("\n", "\n    "))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
