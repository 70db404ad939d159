# Per push behavior: test-label success in one world vs the next, and which lose more than 0.05
# (issue 11: those are retrained by CEM). Run:
#   .venv/bin/python results/push_library/compare_worlds.py BEFORE.json AFTER.json ["world 1" "world 2"]
# with BEFORE/AFTER the `vglb dataset info --json` of the push test labels of each world, and
# the two column names (default: world 1, world 2).
import json
import sys

w1, w2 = (json.load(open(p))["behaviors"] for p in sys.argv[1:3])
names = sys.argv[3:5] if len(sys.argv) >= 5 else ["world 1", "world 2"]
print(f"| behavior | {names[0]} | {names[1]} | change | retrain |")
print("|---|---|---|---|---|")
lose = []
for n in w1:
    a, b = w1[n]["success_rate"], w2[n]["success_rate"]
    if a - b > 0.05:
        lose.append(n)
    print(f"| {n} | {a:.3f} | {b:.3f} | {b - a:+.3f} | {'yes' if a - b > 0.05 else ''} |")
print(f"\nlosing more than 0.05: {len(lose)} of {len(w1)}: {' '.join(lose)}")
