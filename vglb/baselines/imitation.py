"""Single-policy push baselines learned by imitating the push library (supplement E.4, E.5):
the job `vglb train-policy` runs. The expert and action space are in experts.py, the networks
and checkpoints in policies.py, behavior cloning (Abstract 3D + Image) in bc.py and DAgger
(Contextual 3D) in dagger.py.
"""
from __future__ import annotations

from dataclasses import dataclass

from vglb.baselines.bc import VIEW_KINDS, train_bc
from vglb.baselines.experts import check_state_kind
from vglb.baselines.policies import HEADS, MAX_WIDTH
from vglb.baselines.dagger import train_dagger
from vglb.errors import VglbError, check_float, check_int
from vglb.jobs import DEVICES
from vglb.objects.catalogue import catalogue
from vglb.settings import POLICY_KINDS as KINDS
from vglb.settings import TrainPolicySettings


@dataclass(frozen=True)
class TrainPolicyJob(TrainPolicySettings):
    """What `vglb train-policy` does. bc: Abstract 3D + Image from `demos` (the camera `view`),
    `epochs` epochs, `limit` demos (drawn with `seed`), training images moved by up to `shift`
    pixels, reading `state` of the state input (experts.STATE_KINDS); dagger: Contextual 3D on
    `selector`'s 3D code, `iterations` x `episodes` rollouts on the first `limit` training
    configs, the expert acting with probability `mix`^iteration, an MLP of `hidden` widths;
    either with the paper's or the phased `head`. `device`: where BC's image network trains;
    DAgger's small MLP trains on the CPU between its rollouts. Its fields and their defaults:
    vglb.settings.TrainPolicySettings."""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise VglbError(f"unknown policy kind {self.kind!r}; choose one of: {', '.join(KINDS)}")
        if self.kind == "bc" and not self.demos:
            raise VglbError("--kind bc needs --demos DIR (vglb demos --task push --out DIR)")
        if self.kind == "dagger" and not self.selector:
            raise VglbError("--kind dagger needs --selector CKPT (a push selector: vglb train --task push)")
        if self.view not in VIEW_KINDS:
            raise VglbError(f"unknown demo view {self.view!r}; choose one of: {', '.join(VIEW_KINDS)}")
        if self.head not in HEADS:
            raise VglbError(f"unknown policy head {self.head!r}; choose one of: {', '.join(HEADS)}")
        check_state_kind(self.state)
        if self.state != "full" and self.kind != "bc":
            raise VglbError("--state is behavior cloning's (--kind bc)")
        check_int("--epochs", self.epochs, 1)
        check_int("--shift", self.shift, 0, 32)
        check_int("--iterations", self.iterations, 1)
        check_int("--episodes", self.episodes, 1)
        check_float("--mix", self.mix, 0.0, 1.0)
        if len(self.hidden) != 2 or any(not isinstance(h, int) or not 1 <= h <= MAX_WIDTH for h in self.hidden):
            raise VglbError(f"--hidden must be the MLP's two layer widths in 1..{MAX_WIDTH}, got {self.hidden!r}")
        check_int("--seed", self.seed, 0, 2**32 - 1)
        if self.limit is not None:
            check_int("--limit", self.limit, 1)
        if self.device not in DEVICES:
            raise VglbError(f"unknown device {self.device!r}; choose one of: {', '.join(DEVICES)}")


def train_policy(job: TrainPolicyJob, log=print) -> dict:
    if job.kind == "bc":
        return train_bc(job.demos, job.out, view=job.view, epochs=job.epochs, seed=job.seed, max_demos=job.limit,
                        device=job.device, head=job.head, shift=job.shift, state=job.state, log=log)
    return train_dagger(job.selector, job.out, catalogue("push", "train")[:job.limit], iterations=job.iterations,
                        episodes=job.episodes, seed=job.seed, head=job.head, mix=job.mix, hidden=job.hidden, log=log)
