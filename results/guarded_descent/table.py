"""The before/after table of measure.py's two outputs: per behavior successes, collisions,
blocked, empty grasps (and the other failures), the reflex estimate's peak, and for the
successes the steps the object was held at the goal at the end.

    .venv/bin/python results/guarded_descent/table.py before.json after.json > table.md
"""
import json
import sys
from collections import Counter, defaultdict

import numpy as np


def main(before_path: str, after_path: str) -> None:
    runs = [json.load(open(p)) for p in (before_path, after_path)]
    keys = [{(r["config"], r["behavior"]): r for r in rows} for rows in runs]
    assert keys[0].keys() == keys[1].keys(), "the two runs must cover the same rollouts"
    by = [defaultdict(list) for _ in runs]
    for k, rows in zip(by, runs):
        for r in rows:
            k[r["behavior"]].append(r)
    print("| behavior | success | collision | blocked | empty_grasp | other | peak estimate N (median, max) |")
    print("|---|---|---|---|---|---|---|")
    total = [Counter(), Counter()]
    for name in by[0]:
        cells = []
        counts = []
        for i in (0, 1):
            c = Counter(r["reason"] for r in by[i][name])
            total[i].update(c)
            counts.append(c)
        for reason in ("success", "collision", "blocked", "empty_grasp"):
            a, b = counts[0][reason], counts[1][reason]
            cells.append(f"{a} -> {b}" if a != b else f"{a}")
        other = [sum(v for k, v in c.items() if k not in ("success", "collision", "blocked", "empty_grasp"))
                 for c in counts]
        cells.append(f"{other[0]} -> {other[1]}" if other[0] != other[1] else f"{other[0]}")
        peaks = [[r["peak_estimate"] for r in by[i][name]] for i in (0, 1)]
        cells.append(" -> ".join(f"{np.median(p):.1f}, {max(p):.0f}" for p in peaks))
        print(f"| {name} | " + " | ".join(cells) + " |")
    reasons = sorted(set(total[0]) | set(total[1]))
    print()
    print("All rollouts, before -> after: " + ", ".join(f"{k} {total[0][k]} -> {total[1][k]}" for k in reasons))
    # Which outcomes changed into which.
    moves = Counter((keys[0][k]["reason"], keys[1][k]["reason"]) for k in keys[0]
                    if keys[0][k]["reason"] != keys[1][k]["reason"])
    print()
    print("Changed outcomes (before -> after: rollouts): " + ", ".join(f"{a} -> {b}: {n}" for (a, b), n in moves.most_common()))
    for i, label in ((0, "before"), (1, "after")):
        holds = [r["hold_steps"] for r in runs[i] if r["success"]]
        carry = [r["carry_from"] for r in runs[i] if r["success"] and r["carry_from"]]
        peaks = [r["peak_estimate"] for r in runs[i]]
        print()
        print(f"{label}: successes held at the goal for the last {min(holds)}-{max(holds)} steps "
              f"(median {int(np.median(holds))}), the carry beginning at step {min(carry)}-{max(carry)} "
              f"(median {int(np.median(carry))}); reflex estimate peak over all rollouts: median "
              f"{np.median(peaks):.1f} N, {np.mean(np.array(peaks) > 20)*100:.0f} % above 20 N")
    stops = [r for r in runs[1] if r["guard_stop"] is not None]
    if stops:
        print()
        print(f"after: {len(stops)} guard stops, force at the stop median {np.median([r['guard_stop'] for r in stops]):.1f} N "
              f"(max {max(r['guard_stop'] for r in stops):.1f}); their outcomes: "
              + ", ".join(f"{k} {v}" for k, v in Counter(r["reason"] for r in stops).most_common()))


if __name__ == "__main__":
    main(*sys.argv[1:3])
