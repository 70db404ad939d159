"""Table 3 of results/push_table3/run.sh's runs, with paired tests:

    python results/push_table3/table.py [--json results/push_table3/table.json]

For each head and split: trained front / multi-view, tested front / random cameras (the
paper's 0.75 / 0.13 / 0.70 are single/single, single/multi, multi/multi), then two paired
exact McNemar tests on the same configs: the front-trained model from the front against from
random cameras (Table 3's drop), and on random cameras the front-trained model against the
multi-view one.
"""
import argparse
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "push_bc_curve"))
from curve_table import outcomes, paired_test  # noqa: E402

TRAINED = {"front": "abstract_3d_image", "multi": "abstract_3d_image_multi"}  # run.sh's --policy names
TESTED = {"front": "front", "multi": "random"}  # protocol of each test camera kind


def paired(x: dict, y: dict) -> dict:
    test = paired_test(x, y)
    return {**test, "p": round(test["p"], 4)}


def cell_table(folder: Path) -> dict:
    runs = {trained: outcomes(folder, name) for trained, name in TRAINED.items()}
    cells = {f"train_{t}_test_{s}": round(sum(runs[t][p].values()) / len(runs[t][p]), 3)
             for t in TRAINED for s, p in TESTED.items()}
    return {"configs": len(runs["front"]["front"]), **cells,
            "drop_front_trained": paired(runs["front"]["front"], runs["front"]["random"]),
            "random_cameras_front_vs_multi_trained": paired(runs["front"]["random"], runs["multi"]["random"])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, help="write the table here too")
    args = parser.parse_args()
    table = {}
    for folder in sorted(HERE.glob("*_*/")):
        if (folder / "results.json").exists():
            table[folder.name] = cell_table(folder)
    print("| run | configs | front/front | front/random | multi/random | multi/front | drop (only front / only random, p) |"
          " random: front- vs multi-trained |")
    print("|---|---|---|---|---|---|---|---|")
    for name, t in table.items():
        d, r = t["drop_front_trained"], t["random_cameras_front_vs_multi_trained"]
        print(f"| {name} | {t['configs']} | {t['train_front_test_front']} | {t['train_front_test_multi']} | "
              f"{t['train_multi_test_multi']} | {t['train_multi_test_front']} | {d['only_first']} / {d['only_second']}, "
              f"{d['p']} | {r['only_first']} / {r['only_second']}, {r['p']} |")
    print("paper (Abstract 3D + Image): 0.75 / 0.13 / 0.70 (single/single, single/multi, multi/multi)")
    if args.json:
        args.json.write_text(json.dumps(table, indent=1) + "\n")


if __name__ == "__main__":
    main()
