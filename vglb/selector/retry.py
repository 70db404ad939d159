"""Choosing again after a failure, from what the failure showed.

A failed try is evidence about the object: that behavior `a` failed, and how (the reflex
fired, the object did not move, it ended off the goal). On the training labels, given that
`a` failed with reason `r` on a config, how often does behavior `b` succeed there? If the
answer is far from `b`'s overall rate, the failure says something about `b` too. The informed
retry adds that evidence to the selector's own score of the new view, by Bayes' rule in
log-odds (a naive-Bayes update, one term per failed try):

    logit P(b | view, a failed by r) = score_b / T + logit P(b | a failed by r) - logit P(b)

with T the selector's calibrated temperature. The blind retry takes the best score of the new
view among the behaviors not yet tried. Every reason here is one a robot observes for itself.
"""
from __future__ import annotations

import numpy as np

SMOOTHING = 5.0  # configs' worth of the overall rate mixed into each conditional (few failures: little evidence)
CLIP = 0.02      # probabilities kept in [CLIP, 1 - CLIP] before the log-odds


def failure_evidence(rates: np.ndarray, fractions: dict, names: list[str]) -> dict:
    """From training labels (rates [configs, behaviors]; fractions: LabelDataset.failure_fractions): each
    behavior's overall rate and, per failed behavior and reason seen at least once, every
    behavior's rate on the configs where that failure happened (weighted by how often, and
    smoothed toward the overall rate). Stored in a selector's train_args."""
    overall = rates.mean(0)
    given: dict = {}
    for reason, f in fractions.items():
        for a, name in enumerate(names):
            w = f[:, a]
            if w.sum() <= 0:
                continue
            cond = (w @ rates + SMOOTHING * overall) / (w.sum() + SMOOTHING)
            given.setdefault(name, {})[reason] = {"weight": round(float(w.sum()), 3),
                                                  "rates": [round(float(v), 4) for v in cond]}
    return {"behaviors": list(names), "overall": [round(float(v), 4) for v in overall], "given_failure": given,
            "smoothing": SMOOTHING}


def _logit(p) -> np.ndarray:
    p = np.clip(np.asarray(p, float), CLIP, 1 - CLIP)
    return np.log(p / (1 - p))


def retry_scores(scores, names: list[str], failures: list[tuple], evidence: dict | None,
                 temperature: float = 1.0) -> np.ndarray:
    """Log-odds of each behavior succeeding from the new view: the selector's scores (logits)
    over `temperature`, plus, where `evidence` is given, each failed try's (behavior, reason)
    evidence. Without evidence (or for a failure it has no record of) the scores alone."""
    z = np.asarray(scores, float) / temperature
    if not evidence:
        return z
    index = [evidence["behaviors"].index(n) for n in names]
    base = _logit(np.asarray(evidence["overall"])[index])
    for behavior, reason in failures:
        cond = evidence["given_failure"].get(behavior, {}).get(reason)
        if cond is not None:
            z = z + _logit(np.asarray(cond["rates"])[index]) - base
    return z


def next_behavior(scores, names: list[str], failures: list[tuple], evidence: dict | None,
                  temperature: float = 1.0) -> str | None:
    """The best behavior not yet tried (None when all were): blind without `evidence`."""
    tried = {b for b, _ in failures}
    z = retry_scores(scores, names, failures, evidence, temperature)
    for i in np.argsort(-z, kind="stable"):
        if names[int(i)] not in tried:
            return names[int(i)]
    return None
