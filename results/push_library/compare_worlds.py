# Per push behavior: test-label success in world 1 vs world 2, and which lose more than 0.05
# (issue 11: those are retrained by CEM). Run: .venv/bin/python results/push_library/compare_worlds.py W1.json W2.json
# with W1/W2 the `vglb dataset info --json` of the push test labels of each world.
import json
import sys

w1, w2 = (json.load(open(p))["behaviors"] for p in sys.argv[1:3])
print("| behavior | world 1 | world 2 | change | retrain |")
print("|---|---|---|---|---|")
lose = []
for n in w1:
    a, b = w1[n]["success_rate"], w2[n]["success_rate"]
    if a - b > 0.05:
        lose.append(n)
    print(f"| {n} | {a:.3f} | {b:.3f} | {b - a:+.3f} | {'yes' if a - b > 0.05 else ''} |")
print(f"\nlosing more than 0.05: {len(lose)} of {len(w1)}: {' '.join(lose)}")
