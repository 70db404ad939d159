"""Calibration of a selector on an executed evaluation's records, after the fact: each record
keeps the selector's object code, so its score for every behavior, and the calibrated
probability that its choice succeeds, can be recomputed and set against the executed outcome.

    .venv/bin/python results/selector_calibration.py EVAL_DIR CKPT [--abstain-below P]

Writes EVAL_DIR/calibration.json (per view protocol: ECE, reliability bins, risk-coverage).
For evaluations run before `vglb evaluate` recorded p_success itself."""
import argparse
import gzip
import json
from pathlib import Path

import torch
import torch.nn.functional as F

from vglb.selector.calibration import expected_calibration_error, reliability, risk_coverage, sigmoid
from vglb.selector.checkpoint import load_checkpoint

p = argparse.ArgumentParser()
p.add_argument("eval_dir")
p.add_argument("ckpt")
p.add_argument("--method", default="selector_3d")
p.add_argument("--abstain-below", type=float, default=0.5)
a = p.parse_args()
model, meta = load_checkpoint(a.ckpt)
t = meta["train_args"].get("calibration", {}).get("temperature", 1.0)
keys = F.normalize(model.keys.detach(), dim=1)
path = Path(a.eval_dir) / "records.jsonl"
lines = (gzip.open(str(path) + ".gz", "rt") if not path.exists() else open(path)).read().splitlines()
out = {"checkpoint": a.ckpt, "temperature": t, "method": a.method, "protocols": {}}
for protocol in ("random", "unseen", "front"):
    rows = [r for r in map(json.loads, lines) if r["protocol"] == protocol and a.method in r.get("codes", {})]
    if not rows:
        continue
    p_, y = [], []
    for r in rows:
        scores = torch.as_tensor(r["codes"][a.method]) @ keys.T / model.cfg.temperature
        chosen = meta["behaviors"][int(scores.argmax())]
        assert chosen == r["methods"][a.method]["behavior"], (r["config_id"], chosen)  # the same checkpoint
        p_.append(float(sigmoid(float(scores.max()) / t)))
        y.append(float(r["methods"][a.method]["success"]))
    acted = [h for q, h in zip(p_, y) if q >= a.abstain_below]
    out["protocols"][protocol] = {
        "n_configs": len(rows), "ece": round(expected_calibration_error(p_, y), 4),
        "mean_probability": round(sum(p_) / len(p_), 4), "success_rate": round(sum(y) / len(y), 4),
        "reliability": reliability(p_, y), "risk_coverage": risk_coverage(p_, y),
        "abstain": {"below": a.abstain_below, "coverage": round(len(acted) / len(y), 4),
                    "success_rate_acted": round(sum(acted) / len(acted), 4) if acted else None}}
    print(protocol, {k: v for k, v in out["protocols"][protocol].items() if k not in ("reliability", "risk_coverage")})
(Path(a.eval_dir) / "calibration.json").write_text(json.dumps(out, indent=1))
