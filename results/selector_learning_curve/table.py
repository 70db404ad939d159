"""The learning curve's table from the training logs beside this file (one `vglb train ...
--test-data` log per point, named xl<configs>_sel3d.log): run
`.venv/bin/python results/selector_learning_curve/table.py` to print it (Markdown)."""
import json
import re
import sys
from pathlib import Path

HERE = Path(__file__).parent


def point(log: Path) -> dict:
    epochs, offline, wrote, calibration = [], None, None, None
    for line in log.read_text().splitlines():
        if line.startswith("{"):
            d = json.loads(line)
            if "epoch" in d:
                epochs.append(d)
            elif "offline_test" in d:
                offline = d["offline_test"]
            elif "calibration" in d:
                calibration = d["calibration"]
        elif line.startswith("wrote "):
            wrote = line
    if offline is None or wrote is None:
        raise SystemExit(f"{log} is not a finished `vglb train --test-data` log")
    trained, held = (int(x) for x in re.search(r"\((\d+) training configs, (\d+) held out", wrote).groups())
    best = max(epochs, key=lambda e: e.get("val_selected_success", -1))
    return {"configs": trained + held, "trained": trained, "held_out": held, "best_epoch": best["epoch"],
            "val_selected_success": best.get("val_selected_success"), "seconds": epochs[-1]["seconds"],
            "test_selected_success": offline["selected_success"], "test_oracle": offline["oracle"],
            "test_best_fixed": offline["best_fixed_on_these_labels"],
            "temperature": calibration and calibration["temperature"]}


def main() -> None:
    logs = sorted(HERE.glob("*_sel3d.log"), key=lambda p: int(re.search(r"(\d+)", p.name).group(1)))
    rows = [dict(name=p.stem, **point(p)) for p in logs]
    print("| training labels | configs (= meshes) | trained / held out | best epoch | validation selected | "
          "test selected (offline) | of the oracle | test oracle | test best fixed | training time |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['name']} | {r['configs']} | {r['trained']} / {r['held_out']} | {r['best_epoch']} | "
              f"{r['val_selected_success']:.3f} | **{r['test_selected_success']:.3f}** | "
              f"{r['test_selected_success'] / r['test_oracle']:.2f} | {r['test_oracle']:.3f} | "
              f"{r['test_best_fixed']:.3f} | {r['seconds'] / 60:.0f} min |")
    if "--json" in sys.argv:
        print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
