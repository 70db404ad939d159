"""The BC learning curve's table: every 50-config point in results/push_bc_curve/.

    python results/push_bc_curve/curve_table.py [--json results/push_bc_curve/curve.json]

One row per run named VIEW_HEAD_DEMOS[_sSEED]: top level, the fifth session's runs (drawn
from its up to 2,392 demos; pool "fifth"); demosN/, those of curve.sh on a pool of N demos
(pool "N"; its training logs beside the runs).
Each row gives its success tested front and from random cameras on
the 50 spread test configs, the configs solved from one protocol only, the exact two-sided
McNemar p of the two protocols' paired outcomes, and the training CPU seconds. Rows are read
from the runs' records.jsonl; a run still going is left out.
"""

import argparse
import json
import re
from pathlib import Path

from vglb.evaluation.statistics import mcnemar

HERE = Path(__file__).resolve().parent
# The fifth session's training logs, named before this table.
FIFTH_SESSION_LOGS = {"front_phased_500": "ml500_front_phased", "front_phased_500_s1": "ml500_front_phased_s1",
                      "front_phased_500_s2": "ml500_front_phased_s2", "front_phased_1500": "ml1500_front_phased",
                      "front_phased_2392": "ml2392_front_phased", "random_phased_1500": "ml1500_random_phased"}
NAME = re.compile(r"^(front|random)_(paper|phased)_(\d+|all)(?:_s(\d+))?$")


def outcomes(folder: Path, method: str = "abstract_3d_image") -> dict:
    """{protocol: {config_id: success}} of one method in a run's records.jsonl."""
    success = {}
    for line in (folder / "records.jsonl").read_text().splitlines():
        record = json.loads(line)
        success.setdefault(record["protocol"], {})[record["config_id"]] = bool(record["methods"][method]["success"])
    return success


def paired_test(first: dict, second: dict) -> dict:
    """Exact McNemar of two {config_id: success} on the same configs: configs solved by the
    first only, by the second only, and the two-sided p."""
    configs = sorted(first)
    if sorted(second) != configs:
        raise ValueError("the two outcome sets cover other configs")
    # Each config's two outcomes as one paired row, the shape statistics.mcnemar reads.
    test = mcnemar([{"methods": {"a": {"success": first[c]}, "b": {"success": second[c]}}} for c in configs], "a", "b")
    return {"only_first": test["only_a"], "only_second": test["only_b"], "p": test["p_value"]}


def read_run(folder: Path) -> dict | None:
    if not (folder / "results.json").exists():
        return None
    success = outcomes(folder)
    configs = sorted(success["front"])
    try:
        test = paired_test(success["front"], success["random"])
    except ValueError:
        raise ValueError(f"{folder}: front and random runs cover other configs") from None
    return {
        "n_configs": len(configs),
        "front": sum(success["front"].values()) / len(configs),
        "random": sum(success["random"].values()) / len(configs),
        "only_front": test["only_first"],
        "only_random": test["only_second"],
        "mcnemar_p": test["p"],
    }


def train_cpu_seconds(log: Path) -> float | None:
    if not log.exists():
        return None
    found = re.search(r"\(bc, ([\d.]+) CPU-s\)", log.read_text())
    return float(found.group(1)) if found else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, help="also write the rows here")
    args = parser.parse_args()
    rows = []
    folders = [("fifth", f) for f in HERE.iterdir()]
    for pool in HERE.glob("demos*"):
        folders += [(pool.name.removeprefix("demos"), f) for f in pool.iterdir()]
    for pool, folder in sorted(folders):
        match = NAME.match(folder.name)
        if not folder.is_dir() or not match:
            continue
        run = read_run(folder)
        if run is None:
            continue
        view, head, demos, seed = match.groups()
        if demos == "all":  # every demo of its pool
            demos = pool
        if pool == "fifth":
            log = HERE.parent / "push_bc" / f"train_{FIFTH_SESSION_LOGS.get(folder.name, folder.name)}.log"
        else:
            log = folder.parent / f"train_{folder.name}.log"
        rows.append({"run": str(folder.relative_to(HERE)), "pool": pool, "trained_on": view, "head": head, "demos": int(demos),
                     "seed": int(seed or 0), "train_cpu_s": train_cpu_seconds(log), **run})
    rows.sort(key=lambda r: (0 if r["pool"] == "fifth" else int(r["pool"]), r["head"], r["trained_on"],
                             r["demos"], r["seed"]))
    print("| pool | head | trained on | demos | seed | front | random | only front / only random | McNemar p | train CPU-s | run |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['pool']} | {r['head']} | {r['trained_on']} | {r['demos']} | {r['seed']} | {r['front']:.2f} | "
              f"{r['random']:.2f} | {r['only_front']} / {r['only_random']} | {r['mcnemar_p']:.2f} | "
              f"{r['train_cpu_s'] or ''} | `{r['run']}` |")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
