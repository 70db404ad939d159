"""Does the image policy use what its image shows? Evaluate it, on the same configs, seeds and
cameras as `vglb evaluate --policies-only`, with its camera frames replaced:

    python results/push_bc_curve/blank_image.py CKPT OUT --mode blank|other [--spread 50] [--split test]

blank: every frame zeros (RGB and depth): a constant input the policy never saw.
other: the image features the policy computed, at the same step, in the previous config's
episode under the same camera protocol (protocols alternate front, random per config): real
frames of the right kind, of another object, pose and goal (the first config keeps its own).
If success barely changes under `other`, the policy acts from its state input (object pose and
goal) and a front-trained policy cannot lose much on other views: no Table 3 drop can appear.
One process (the patch lives in it; worker processes are spawned and would not see it).
"""
import argparse
import sys

import torch

import vglb.baselines.policies as policies
from vglb.evaluation.evaluate import EvaluateJob, evaluate
from vglb.evaluation.protocols import spread_indices
from vglb.jobs import Runner

PROTOCOLS = ("front", "random")
_seen = policies.image_tensor
_reset, _act = policies.ImitationPolicy.reset, policies.ImitationPolicy.act
_episodes: list = []  # per episode: the image features it computed, in step order


def _blank(rgb, depth):
    return torch.zeros_like(_seen(rgb, depth))


def _reset_other(self, state, cameras):
    _episodes.append([])
    _reset(self, state, cameras)


def _act_other(self, state, cameras):
    if self.kind == "image" and self.t % policies.IMAGE_EVERY == 0:
        o = cameras(policies.IMAGE_SIZE, 1)[0]
        with torch.no_grad():
            own = self.model.keypoints(policies.image_tensor(o["rgb"], o["depth"])[None])
        _episodes[-1].append(own)
        donor = _episodes[-1 - len(PROTOCOLS)] if len(_episodes) > len(PROTOCOLS) else _episodes[-1]
        k = len(_episodes[-1]) - 1
        feature = donor[min(k, len(donor) - 1)]
        self.t += 1  # act's own image step is skipped below: it keeps the donor's feature
        with torch.no_grad():
            self.feature = feature
            a = self.model(torch.as_tensor(policies.policy_input(state))[None], self.feature)[0].numpy()
        return policies.to_pose(a, state, self.scale)
    return _act(self, state, cameras)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("ckpt")
    ap.add_argument("out")
    ap.add_argument("--mode", choices=("blank", "other"), required=True)
    ap.add_argument("--spread", type=int, default=50)
    ap.add_argument("--split", choices=("train", "test"), default="test")
    a = ap.parse_args()
    if a.mode == "blank":
        policies.image_tensor = _blank
    else:
        policies.ImitationPolicy.reset, policies.ImitationPolicy.act = _reset_other, _act_other
    job = EvaluateJob(a.out, {}, task="push", split=a.split, policies={"abstract_3d_image": a.ckpt},
                      protocols=PROTOCOLS, indices=tuple(spread_indices("push", a.split, a.spread)),
                      videos=0, runner=Runner(workers=1), policies_only=True,
                      command="python " + " ".join(sys.argv) + f"  # camera frames: {a.mode}")
    res = evaluate(job)
    for p, r in res["protocols"].items():
        print(p, r["methods"]["abstract_3d_image"]["success_rate"], r["methods"]["abstract_3d_image"]["outcomes"])


if __name__ == "__main__":
    main()
