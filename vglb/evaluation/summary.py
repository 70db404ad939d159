"""From evaluation records to results: per-method success with intervals, per category, outcomes,
calibration of the selectors' probabilities, paired comparisons against the 3D selector, view
invariance and supplement Table 3's cells."""
from __future__ import annotations

import numpy as np

from vglb.evaluation.statistics import code_invariance, mcnemar, wilson
from vglb.perception.views import TRAINING_RANGES, UNSEEN_RANGES
from vglb.selector.calibration import expected_calibration_error, reliability, risk_coverage


def _calibration(rows: list[dict], name: str, abstain_below: float | None) -> dict:
    """How well the selector's calibrated probability of its choice predicts the executed outcome."""
    p = [r["methods"][name]["p_success"] for r in rows]
    y = [float(r["methods"][name]["success"]) for r in rows]
    c = {"ece": round(expected_calibration_error(p, y), 4), "mean_probability": round(float(np.mean(p)), 4),
         "reliability": reliability(p, y), "risk_coverage": risk_coverage(p, y)}
    if abstain_below is not None:
        acted = [h for q, h in zip(p, y) if q >= abstain_below]
        c["abstain"] = {"below": abstain_below, "coverage": round(len(acted) / len(p), 4),
                        "success_rate_acted": round(float(np.mean(acted)), 4) if acted else None}
    return c


def _method_summary(rows: list[dict], name: str, oracle_rate: float | None, abstain_below: float | None = None,
                    tries: int = 1) -> dict:
    hits = [r["methods"][name]["success"] for r in rows]
    cats: dict = {}
    for r, h in zip(rows, hits):
        cats.setdefault(r["category"], []).append(h)
    s = {"success_rate": round(float(np.mean(hits)), 4), "ci95": wilson(int(sum(hits)), len(hits)),
         "n_configs": len(hits), "successes": int(sum(hits)),
         "per_category": {c: {"success_rate": round(float(np.mean(v)), 4), "n_configs": len(v)}
                          for c, v in sorted(cats.items())}}
    if oracle_rate:
        s["fraction_of_oracle"] = round(float(np.mean(hits)) / oracle_rate, 4)
    offline = [r["methods"][name].get("offline") for r in rows]
    if all(o is not None for o in offline):
        s["offline_success"] = round(float(np.mean(offline)), 4)
    reasons: dict = {}
    for r in rows:
        reasons[r["methods"][name]["reason"]] = reasons.get(r["methods"][name]["reason"], 0) + 1
    s["outcomes"] = dict(sorted(reasons.items(), key=lambda kv: -kv[1]))
    for key, out in (("tries", "retry"), ("tries_informed", "retry_informed")):
        if all(key in r["methods"][name] for r in rows):  # success within k tries
            s[out] = {str(k): round(float(np.mean([any(t["success"] for t in r["methods"][name][key][:k])
                                                   for r in rows])), 4) for k in range(1, tries + 1)}
    if "retry_informed" in s:  # the two retries side by side, on the configs whose first try failed
        failed = [r["methods"][name] for r in rows if not r["methods"][name]["success"]]
        within = lambda t: any(x["success"] for x in t)  # noqa: E731
        s["retry_informed_vs_blind"] = {
            "first_failures": len(failed),
            "second_choice_differs": sum(len(m["tries"]) > 1 and len(m["tries_informed"]) > 1
                                         and m["tries"][1]["behavior"] != m["tries_informed"][1]["behavior"]
                                         for m in failed),
            "only_informed": sum(within(m["tries_informed"]) and not within(m["tries"]) for m in failed),
            "only_blind": sum(within(m["tries"]) and not within(m["tries_informed"]) for m in failed)}
    if "retry" in s:
        s["retry_replayed_same"] = round(float(np.mean([r["methods"][name]["tries"][0].get("replayed_same", True)
                                                         for r in rows])), 4)
    if all("p_success" in r["methods"][name] for r in rows):
        s["calibration"] = _calibration(rows, name, abstain_below)
    ms = [r["decision_ms"][name] for r in rows if name in r.get("decision_ms", {})]
    if ms:
        s["decision_ms_median"] = round(float(np.median(ms)), 2)
    return s


GOOD_LABEL = 0.8  # a choice whose label rate is at least this is a good one (issue 48's agreement)


def _choice_agreement(pairs: list) -> dict:
    """pairs: (row under the main protocol, the same config's row under the other) of one selector."""
    out = {"n_configs": len(pairs),
           "same_choice": round(float(np.mean([a["behavior"] == b["behavior"] for a, b in pairs])), 4)}
    rated = [(a["offline"], b["offline"]) for a, b in pairs if a.get("offline") is not None and b.get("offline") is not None]
    if rated:  # both choices good or both not: the choice is the same in what it does
        out["label_agreement"] = round(float(np.mean([(x >= GOOD_LABEL) == (y >= GOOD_LABEL) for x, y in rated])), 4)
    return out


def view_invariance(rows_main: list[dict], rows_other: list[dict], name: str, protocols=("main", "other")) -> dict:
    """One selector under two camera protocols, config by config: its code distance ratio
    (statistics.code_invariance), how often it chooses the same behavior, how often its two
    choices agree in label rate (both at least GOOD_LABEL or both below), and executed success
    under each; overall and per category."""
    other = {r["config_id"]: r for r in rows_other}
    pairs = [(r, other[r["config_id"]]) for r in rows_main if r["config_id"] in other]
    inv = dict(code_invariance(rows_main, rows_other, name) or {})
    inv.update(_choice_agreement([(a["methods"][name], b["methods"][name]) for a, b in pairs]))
    inv["success"] = {protocols[k]: round(float(np.mean([p[k]["methods"][name]["success"] for p in pairs])), 4)
                      for k in (0, 1) if pairs}
    cats: dict = {}
    for a, b in pairs:
        cats.setdefault(a["category"], []).append((a["methods"][name], b["methods"][name]))
    inv["per_category"] = {c: _choice_agreement(v) for c, v in sorted(cats.items())}
    return inv


def _best_fixed_from(settings: dict, loaded: dict) -> str:
    """Where the best fixed behavior was chosen: the run's --train-labels, else the 3D selector's
    training data (evaluate takes it from the checkpoint then)."""
    if settings.get("train_labels"):
        return f"train labels {settings['train_labels']}"
    data = loaded["selector_3d"][1]["train_args"].get("data") if "selector_3d" in loaded else None
    if not data:
        return "the 3D selector's checkpoint"
    return f"the 3D selector's training labels ({', '.join(map(str, np.atleast_1d(data)))})"


def summarise(records: list[dict], settings: dict, loaded: dict, command: str | None = None,
              abstain_below: float | None = None, policy_views: dict | None = None) -> dict:
    """`abstain_below`: also say how often, and how well, each selector acts when it acts only
    where its calibrated probability of success is at least this. `policy_views`: each image
    policy's training cameras ("front" or "random", from its checkpoint), for Table 3."""
    policy_views = policy_views or {}
    by_protocol: dict = {}
    for r in records:
        if r["config_id"] in settings["config_ids"] and r["protocol"] in settings["protocols"]:
            by_protocol.setdefault(r["protocol"], []).append(r)
    protocols = {}
    for p, rows in by_protocol.items():
        names = list(rows[0]["methods"])
        oracle = float(np.mean([r["methods"]["oracle"]["success"] for r in rows])) if "oracle" in names else None
        protocols[p] = {"n_configs": len(rows), "methods": {n: _method_summary(rows, n, oracle, abstain_below, settings.get("tries", 1))
                                    for n in names},
                        "paired_vs_selector_3d": {n: mcnemar(rows, "selector_3d", n) for n in names if n != "selector_3d"}
                        if "selector_3d" in names else {}}
    main = "random" if "random" in protocols else next(iter(protocols))
    views = {"n_views": settings["n_views"], "main_protocol": main,
             "protocols": {"random": {"ranges": TRAINING_RANGES, "n_views": settings["n_views"]},
                           "unseen": {"ranges": UNSEEN_RANGES, "azimuth_sides": "both",
                                      "n_views": settings["n_views"]},
                           "front": {"views": [{"azimuth": 0.0, "elevation": 40.0, "distance": 0.65}]}}}
    views["protocols"] = {k: v for k, v in views["protocols"].items() if k in protocols}
    results = {"task": settings["task"], "split": settings["split"], "objects": settings.get("objects", "catalogue"),
               "n_configs": len(settings["config_ids"]),
               "state_source": settings["source"], "best_fixed_behavior": settings["best_fixed"],
               "methods": protocols[main]["methods"], "views": views, "protocols": protocols,
               "selectors": {k: {**settings["selectors"][k], "config": m[1]["config"],
                                 "train_args": m[1]["train_args"]} for k, m in loaded.items()},
               "policies": {k: {**v, **({"train_view": policy_views[k]} if k in policy_views else {})}
                            for k, v in settings.get("policies", {}).items()},
               "labels": settings["labels"], "command": command}
    if settings["best_fixed"]:
        results["best_fixed_from"] = _best_fixed_from(settings, loaded)
    inv = {}
    for name in loaded:
        for other in protocols:
            if other != main:
                inv[f"{name}:{main}_vs_{other}"] = view_invariance(by_protocol[main], by_protocol[other], name,
                                                                   (main, other))
    if inv:
        results["view_invariance"] = inv
    # Table 3: the selectors by name (selector_3d is trained on random views); the image policies
    # by the cameras their checkpoint says they were trained on, the first name of each kind.
    trained_on = {"selector": {"multi": "selector_3d", "single": "selector_3d_front"}, "abstract_3d_image": {}}
    for name, view in sorted(policy_views.items()):
        trained_on["abstract_3d_image"].setdefault("single" if view == "front" else "multi", name)
    t3 = {}
    for family, names in trained_on.items():
        for trained, name in sorted(names.items()):
            for tested, p in (("multi", "random"), ("single", "front")):
                m = protocols.get(p, {}).get("methods", {}).get(name)
                if m:
                    t3[f"{family}:train_{trained}_test_{tested}"] = {
                        "method": name, "protocol": p, "success_rate": m["success_rate"], "ci95": m["ci95"]}
    if t3:
        results["table3"] = t3
    return results
