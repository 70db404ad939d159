"""Prints table.md's tables from measure.py's outputs (run from the repository root)."""
import json
from collections import Counter
from pathlib import Path

HERE = Path(__file__).parent
REASONS = ("success", "dropped", "off_goal", "empty_grasp", "blocked", "unreachable", "collision")


def rows(name: str) -> list:
    p = HERE / name
    return json.load(open(p)) if p.exists() else []


def line(label: str, rs: list) -> str:
    c = Counter(r["reason"] for r in rs)
    other = sum(v for k, v in c.items() if k not in REASONS)
    art = sum(r["artefact"] for r in rs)
    return f"| {label} | {len(rs)} | " + " | ".join(str(c.get(k, 0)) for k in REASONS) + f" | {other} | {art} |"


def main() -> None:
    head = "| rollouts | n | " + " | ".join(REASONS) + " | other | artefact |"
    print(head)
    print("|" + "---|" * (len(REASONS) + 4))
    train = rows("g41_train_gt.json")
    test, mv, non = rows("test_gt.json"), rows("test_multiview.json"), rows("nonplate_test_gt.json")
    print(line("g41, train plates (all upright), ground truth", train))
    for b, short in (("g41_under_rim_side_el42_c3", "g41"), ("g29_side_+y_el45_yaw0_d04_in20", "g29"),
                     ("g36_band_top_+y_el90_yaw0_t06", "g36")):
        for src, rs in (("ground truth", test), ("multiview", mv)):
            for flip, what in (("none", "upright"), ("x180", "upside down")):
                sel = [r for r in rs if r["behavior"] == b and r["flip"] == flip]
                if sel:
                    print(line(f"{short}, test plates {what}, {src}", sel))
    print(line("g41, test non-plates (first upright config of each category), ground truth", non))
    print()
    print("| non-plate | reason | max lift (m) |")
    print("|---|---|---|")
    for r in non:
        print(f"| {r['category']} ({r['config']}) | {r['reason']} | {r['max_lift']:.3f} |")


if __name__ == "__main__":
    main()
