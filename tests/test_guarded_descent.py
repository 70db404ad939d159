"""The guarded descent (issue 42): the last centimetres of a grasp's approach run slowly and
stop on a force against the approach, as a real Panda's motion reaction does; a stop is no
failure, the 20 N / 40 ms collision reflex stays as it is."""
import numpy as np
import pytest

from vglb.behaviors.base import make_behavior
from vglb.behaviors.grasp import GraspController
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.objects.catalogue import Config, get_config
from vglb.sim.physics import COLLISION_FORCE, GUARD_DISTANCE, GUARD_FORCE, GUARD_SPEED, STROKE
from vglb.tasks.tabletop import GraspEnv

TOP_CENTRE = "g03_top_centre_el90_yaw0_d10"


def _box_obj(path, half) -> None:
    """A closed box mesh of half extents `half` (m), as an OBJ file."""
    hx, hy, hz = half
    v = [(sx * hx, sy * hy, sz * hz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    quads = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    lines = [f"v {x} {y} {z}" for x, y, z in v] + [f"f {a} {b} {c}\nf {a} {c} {d}" for a, b, c, d in quads]
    path.write_text("\n".join(lines) + "\n")


class Unguarded(GraspController):
    """The same grasp with its guard withheld: the slow descent, no stop on contact."""

    guard = None


@pytest.fixture(scope="module")
def env():
    e = GraspEnv(split="test", control="pose", render_views=False)
    yield e
    e.close()


def test_a_guarded_descent_onto_a_box_wider_than_the_stroke_is_blocked_not_a_collision(env, tmp_path):
    """A 12 x 12 x 6 cm box does not fit the 80 mm stroke any way: the top-centre grasp's open
    fingertips land on its top. Guarded, the arm stops there with the reflex's estimate between
    the guard's 5 N and the reflex's 20 N (the reflex, armed every physics step, never fires),
    and the grasp ends `blocked`; withheld, the same slow descent presses on to a collision."""
    path = tmp_path / "wide_box.obj"
    _box_obj(path, (0.06, 0.06, 0.03))
    cfg = Config(task="grasp", split="test", category="custom", shape_seed=0, mesh_index=0, copy=0,
                 mesh={"path": str(path), "scale": 1.0, "mass": 0.3})
    guarded = make_behavior("grasp", TOP_CENTRE)
    r = run_rollout(env, guarded, cfg, seed=0)
    lo, hi = env.object_box()
    assert min((hi - lo)[:2]) > STROKE + 0.03  # wider than the stroke in every direction
    assert r.reason == "blocked" and env.failure is None, r
    assert GUARD_FORCE < env.guard_stop < COLLISION_FORCE, env.guard_stop
    assert guarded.notes["blocked"] == ["descend"] and guarded.phase == "carry"  # it closed and went on
    assert r.max_lift < 0.01  # nothing was taken
    r = run_rollout(env, Unguarded(3), cfg, seed=0)
    assert r.reason == "collision" and env.guard_stop is None, r


def test_a_planners_grasp_is_guarded_too(env, tmp_path):
    """A planned grasp run by an evaluated planner (PlannerPolicy, as Dex-Net's and GraspNet's)
    passes its phase machine's guard on: a top-down grasp at the wide box's centre stops on it."""
    from vglb.baselines.gqcnn import PlannerPolicy, TopDownGrasp

    path = tmp_path / "wide_box.obj"
    _box_obj(path, (0.06, 0.06, 0.03))
    cfg = Config(task="grasp", split="test", category="custom", shape_seed=0, mesh_index=0, copy=0,
                 mesh={"path": str(path), "scale": 1.0, "mass": 0.3}, views=[])

    class AtTheCentre(PlannerPolicy):
        name, seed = "at_the_centre", 0

        def params(self):
            return {}

        def plan_grasp(self, views, rng):
            lo, hi = env.object_box()
            g = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, np.pi / 2, hi[2] - lo[2] - 0.03])  # tips 3 cm in
            return g, TopDownGrasp(g), 1.0

    r = run_rollout(env, AtTheCentre(), cfg, seed=0, views=[])
    assert r.reason == "blocked" and GUARD_FORCE < env.guard_stop < COLLISION_FORCE, (r, env.guard_stop)


def test_the_guard_reads_only_the_force_against_the_approach(env, tmp_path):
    """On the same wide box, a guard along a horizontal direction feels none of the top's push
    back: the descent is not stopped and ends in the reflex, as unguarded."""
    path = tmp_path / "wide_box.obj"
    _box_obj(path, (0.06, 0.06, 0.03))
    cfg = Config(task="grasp", split="test", category="custom", shape_seed=0, mesh_index=0, copy=0,
                 mesh={"path": str(path), "scale": 1.0, "mass": 0.3})

    class Sideways(GraspController):
        @property
        def guard(self):
            g = GraspController.guard.fget(self)
            return None if g is None else (np.array([1.0, 0.0, 0.0]), g[1])

    r = run_rollout(env, Sideways(3), cfg, seed=0)
    assert r.reason == "collision" and env.guard_stop is None, r


# A side grasp that touches the object during its guarded descent (2.7 N in the reflex window,
# world 4: the first such test config and side grasp in catalogue order that also succeeds,
# found as results/guarded_descent/README.md says) and succeeds unstopped:
# (config index in the test split, behavior).
SWEEP = (122, "g25_side_+y_el81_yaw0_d10")


def test_the_guard_does_not_stop_a_side_grasp_that_touches_the_object_on_its_way_in(env):
    index, name = SWEEP
    cfg = get_config("grasp", "test", index)
    b = make_behavior("grasp", name)
    touched, step = [0.0], env.step

    def watched(action):
        out = step(action)
        if b.guard is not None:  # in the guarded part: the reflex window's mean force
            touched.append(float(np.linalg.norm(env.reflex.total)) / env.reflex.n)
        return out

    env.step = watched
    try:
        r = run_rollout(env, b, cfg, rollout_seed(cfg.id, name, 0))
    finally:
        del env.step
    assert max(touched) > 1.0, touched  # it did touch on the way in
    assert r.success and env.guard_stop is None and not b.notes["blocked"], r


def test_the_guarded_part_is_slow_and_as_long_as_stated(env):
    """The descent's last GUARD_DISTANCE is commanded at GUARD_SPEED, the guard armed only there."""
    cfg = get_config("grasp", "test", 2)
    b = make_behavior("grasp", TOP_CENTRE)
    env.reset(seed=0, options={"config": cfg})
    from vglb.behaviors.base import StateSource

    src = StateSource("ground_truth")
    state = src.reset(env)
    b.reset(state)
    cmds, armed = [], []
    for _ in range(120):
        a = b.act(state)
        if b.phase == "descend":
            cmds.append(a[:3].copy())
            armed.append(b.guard is not None)
        env.set_guard(*b.guard) if b.guard is not None else env.set_guard(None)
        _, _, done, _, info = env.step(a)
        if info["guard_stop"] is not None:
            b.guard_stopped(info["guard_stop"])
        if done or b.phase in ("lift", "carry"):
            break
        state = src.state(env)
    cmds, armed = np.array(cmds), np.array(armed)
    steps = np.linalg.norm(np.diff(cmds, axis=0), axis=1)
    slow = steps[armed[:-1]]  # the moves made from a guarded command on
    assert len(slow) and np.allclose(slow[:-1], GUARD_SPEED * 0.04, atol=1e-9), slow  # 2 mm per 40 ms step
    guarded_from = np.linalg.norm(cmds[armed][0] - b.grasp_point)
    assert abs(guarded_from - GUARD_DISTANCE) < 1e-9, guarded_from
    assert not armed[0] and b.guard is None  # fast before the guarded part; disarmed for the close
