# Probe of the push library on the push test split (not yet a vglb evaluate run): writes test_split_probe.txt
# Run: .venv/bin/python results/push_library/test_split_probe.py
import time, collections, json
import numpy as np
from vglb.behaviors.base import behavior_names, make_behavior
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.objects.catalogue import catalogue
from vglb.tasks.tabletop import PushEnv
env = PushEnv(split="test", control="pose", render_views=False)
cfgs = catalogue("push", "test")
t = time.time()
gen = [run_rollout(env, make_behavior("push", "p24_general"), c, rollout_seed(c.id, "p24_general", 0)).success for c in cfgs]
print("p24_general on", len(cfgs), "push test configs:", np.mean(gen), "in", round(time.time() - t, 1), "s")
sub = cfgs[::10]
t = time.time()
mat = np.array([[run_rollout(env, make_behavior("push", n), c, rollout_seed(c.id, n, 0)).success for n in behavior_names("push")] for c in sub])
print("on", len(sub), "test configs (every 10th): best per config (1 rollout each)", mat.max(1).mean(), "best single", mat.mean(0).max(), behavior_names("push")[int(mat.mean(0).argmax())], "general", mat[:, -1].mean(), round(time.time() - t, 1), "s")
