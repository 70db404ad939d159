"""The Dex-Net grasp planner (vglb.baselines.gqcnn): the hand it models is the simulated one, its
analytic labels prefer the narrow side of a box, the network learns to rank an antipodal grasp
above one off the object, CEM never loses its best sample, and its grasps run as planned."""
import numpy as np
import pytest
import torch

from vglb.baselines import gqcnn as G

BOX = (0.05, 0.12, 0.06)  # m: across 5 cm (inside the 8 cm stroke), along 12 cm (beyond it)


@pytest.fixture(scope="module")
def box(tmp_path_factory):
    """An env holding the box upright (flip none), its config, and its narrow axis' angle."""
    import trimesh

    from vglb.objects.user_meshes import mesh_configs
    from vglb.perception.geometry import oriented_box
    from vglb.tasks.tabletop import GraspEnv

    root = tmp_path_factory.mktemp("box")
    trimesh.creation.box(BOX).export(root / "box.obj")
    configs, skipped = mesh_configs("grasp", root, scale=1.0, mass=0.2, poses=8)
    cfg = next(c for c in configs if c.flip == "none")
    env = GraspEnv(split="test", render_views=False, control="pose")
    env.reset(seed=0, options={"config": cfg})
    centre, half, yaw = oriented_box(env.object_points())
    assert half[0] == pytest.approx(0.06, abs=2e-3) and half[1] == pytest.approx(0.025, abs=2e-3)
    yield env, cfg, centre, yaw + np.pi / 2  # the narrow side: across u
    env.close()


def test_the_modelled_hand_is_the_simulated_franka_hand(grasp_env):
    import mujoco

    env = grasp_env
    env.reset(seed=0)
    m, d = env.model, env.data
    tcp = d.site("tcp")
    R, p = tcp.xmat.reshape(3, 3), tcp.xpos

    def extent(body):
        pts = []
        for g in range(m.ngeom):
            if m.geom_bodyid[g] == m.body(body).id and m.geom_contype[g] and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
                mid = m.geom_dataid[g]
                v = m.mesh_vert[m.mesh_vertadr[mid]:m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
                pts.append((v @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g] - p) @ R)
        return np.concatenate(pts)

    finger, hand = extent("panda_leftfinger"), extent("panda_hand")
    tip = finger[:, 2].max()  # the TCP frame's z points along the approach, down
    assert env.controller.finger_widths().min() == pytest.approx(G.FINGER_OPEN, abs=1e-3)  # fully open at reset
    assert (finger[:, 1].min(), finger[:, 1].max()) == pytest.approx(G.FINGER_SPAN, abs=1.5e-3)
    assert np.abs(finger[:, 0]).max() == pytest.approx(G.FINGER_HALF_WIDTH, abs=1e-3)
    assert np.abs(hand[:, 1]).max() == pytest.approx(G.HAND_HALF[0], abs=1.5e-3)
    assert np.abs(hand[:, 0]).max() == pytest.approx(G.HAND_HALF[1], abs=1.5e-3)
    assert tip - hand[:, 2].max() == pytest.approx(G.HAND_ABOVE_TIP, abs=1.5e-3)
    from vglb.baselines.graspnet import HAND_HEIGHT

    assert np.ptp(hand[:, 2]) == pytest.approx(HAND_HEIGHT, abs=1.5e-3)


def test_analytic_labels_prefer_grasps_across_a_boxs_narrow_side(box):
    env, cfg, centre, narrow = box
    ray, rng = G.RayCaster(env), np.random.default_rng(0)
    across = np.array([[centre[0], centre[1], narrow, 0.02]])
    along = np.array([[centre[0], centre[1], narrow + np.pi / 2, 0.02]])
    assert G.robust_quality(ray, across, rng)[0] >= 0.9
    assert G.robust_quality(ray, along, rng)[0] == 0.0  # 12 cm: the open hand lands on it
    # and the sampled candidates: those closing across the narrow side are the robust ones
    from vglb.perception.views import TRAINING_RANGES, sample_views

    hm = G.HeightMap.from_views(env.observe_views(sample_views(rng, 3, **TRAINING_RANGES)))
    assert hm.heights.max() == pytest.approx(BOX[2], abs=0.006)
    g = G.antipodal_candidates(hm, rng, 100)
    q = G.robust_quality(ray, g, rng)
    off = np.abs(np.mod(g[:, 2] - narrow + np.pi / 2, np.pi) - np.pi / 2)  # angle to the narrow axis
    assert len(g) >= 50 and q[off < np.deg2rad(15)].mean() > 0.6 > q[off > np.deg2rad(45)].mean()


def test_a_planned_grasp_across_the_narrow_side_lifts_the_box(box):
    from vglb.behaviors.rollout import run_rollout

    env, cfg, centre, narrow = box
    r = run_rollout(env, G.TopDownGrasp([centre[0], centre[1], narrow, 0.02]), cfg, seed=3)
    assert r.success, r.reason
    r = run_rollout(env, G.TopDownGrasp([centre[0], centre[1], narrow + np.pi / 2, 0.02]), cfg, seed=3)
    assert not r.success and r.max_lift < 0.01


@pytest.fixture(scope="module")
def trained(box):
    """A GQ-CNN trained on the box's analytic labels from 6 camera sets (a few seconds)."""
    from vglb.baselines.planner_train import fit
    from vglb.perception.views import TRAINING_RANGES, sample_views

    env, cfg, centre, narrow = box
    torch.manual_seed(0)
    rng, ray = np.random.default_rng(1), G.RayCaster(env)
    crops, tips, labels = [], [], []
    for _ in range(6):
        hm = G.HeightMap.from_views(env.observe_views(sample_views(rng, 3, **TRAINING_RANGES)))
        g = G.antipodal_candidates(hm, rng, 60)
        off = np.column_stack([centre[:2] + rng.uniform(-0.12, 0.12, (20, 2)), rng.uniform(0, np.pi, 20),
                               rng.uniform(0.002, 0.05, 20)])
        g = np.concatenate([g, off])
        crops.append(hm.crops(g)), tips.append(g[:, 3]), labels.append(G.robust_quality(ray, g, rng) >= G.ROBUST)
    crops, tips, labels = np.concatenate(crops), np.concatenate(tips).astype(np.float32), np.concatenate(labels)
    assert 0.1 < labels.mean() < 0.9
    model = G.GQCNN()
    model.norm.copy_(torch.tensor([crops.mean(), crops.std(), tips.mean(), tips.std()]))
    fit(model, crops, tips, labels.astype(float), epochs=4, lr=1e-3, rng=rng, batch=32)
    return model


def test_the_trained_planner_ranks_an_antipodal_grasp_above_one_off_the_object(box, trained):
    from vglb.perception.views import TRAINING_RANGES, sample_views

    env, cfg, centre, narrow = box
    hm = G.HeightMap.from_views(env.observe_views(sample_views(np.random.default_rng(9), 3, **TRAINING_RANGES)))
    side = np.array([np.cos(narrow - np.pi / 2), np.sin(narrow - np.pi / 2)])  # along the box's long side
    grasps = np.array([[centre[0], centre[1], narrow, 0.02],
                       [*(centre[:2] + 0.15 * side), narrow, 0.02],     # beyond its end, on the table
                       [*(centre[:2] + 0.09 * side), narrow, 0.02]])    # 3 cm past its end
    p = trained.success(hm, grasps)
    assert p[0] > 0.5 and p[0] > p[1] and p[0] > p[2]


def test_cem_never_loses_its_best_initial_sample(box, trained):
    from vglb.perception.views import TRAINING_RANGES, sample_views

    env, cfg, centre, narrow = box
    hm = G.HeightMap.from_views(env.observe_views(sample_views(np.random.default_rng(4), 3, **TRAINING_RANGES)))
    initial = G.antipodal_candidates(hm, np.random.default_rng(5), G.CEM["initial"])
    best, p = G.cem_plan(trained, hm, np.random.default_rng(5))
    assert p >= trained.success(hm, initial).max() - 1e-6 and p == pytest.approx(trained.success(hm, best[None])[0])
    empty = G.HeightMap(np.zeros((G.HM_CELLS, G.HM_CELLS)), hm.origin)  # nothing on the table: no grasp
    assert G.cem_plan(trained, empty, np.random.default_rng(5)) == (None, 0.0)


def test_the_planner_is_an_evaluated_grasp_method(box, trained, tmp_path):
    from vglb.evaluation.evaluate import EvaluateJob, evaluate
    from vglb.jobs import Runner
    from vglb.selector.checkpoint import PRETRAINED_DIR

    shipped = PRETRAINED_DIR / "selector_grasp.pt"  # the 3D selector every evaluation runs beside

    env, cfg, centre, narrow = box
    from vglb.baselines import graspnet as N

    G.save_planner(tmp_path / "dexnet.pt", trained, {"test": True})
    torch.manual_seed(0)  # an untrained 6-DoF planner: this checks the plumbing, not its success
    N.save_planner(tmp_path / "graspnet.pt", N.GraspVAE().eval(), N.GraspEvaluator().eval(), {"test": True})
    res = evaluate(EvaluateJob(str(tmp_path / "ev"), {"selector_3d": shipped},
                               policies={"dexnet": tmp_path / "dexnet.pt", "graspnet_6dof": tmp_path / "graspnet.pt"},
                               protocols=("random",), n_views=3,
                               configs=(cfg,), objects="box", videos=0, runner=Runner(workers=1)), progress=False)
    m = res["methods"]["dexnet"]
    assert m["n_configs"] == 1 and m["decision_ms_median"] > 0 and sum(m["outcomes"].values()) == 1
    assert res["methods"]["graspnet_6dof"]["decision_ms_median"] > 0
    report = (tmp_path / "ev" / "report.md").read_text()
    assert "| dexnet |" in report and "graspnet_6dof" in report.split("Decision time")[1].splitlines()[0]
    with pytest.raises(Exception, match="not a vglb dexnet grasp planner"):
        G.load_planner(shipped)


def test_farthest_point_sampling_and_ball_query_match_brute_force():
    from vglb.baselines.pointnet2 import SetAbstraction, ball_query, farthest_point_sample

    gen = torch.Generator().manual_seed(0)
    xyz = torch.rand(3, 200, 3, generator=gen)
    idx = farthest_point_sample(xyz, 16)
    for b in range(3):
        chosen = [0]
        for _ in range(15):  # the reference: the point whose nearest chosen point is farthest
            far = max(range(200), key=lambda i: min(float(((xyz[b, i] - xyz[b, j]) ** 2).sum()) for j in chosen))
            chosen.append(far)
        assert idx[b].tolist() == chosen
    centres = xyz[torch.arange(3)[:, None], idx]
    got = ball_query(xyz, centres, 0.2, 8)
    for b in range(3):
        for m in range(16):
            inside = [i for i in range(200) if float(((xyz[b, i] - centres[b, m]) ** 2).sum()) <= 0.04][:8]
            assert got[b, m].tolist() == inside + [inside[0]] * (8 - len(inside))
    far = torch.full((1, 1, 3), 5.0)
    assert ball_query(xyz[:1], far, 0.1, 4).tolist() == [[[0, 0, 0, 0]]]  # none within: point 0
    c, f = SetAbstraction(16, 0.2, 8, 0, (32, 64))(xyz, None)
    assert c.shape == (3, 16, 3) and f.shape == (3, 16, 64)
    _, g = SetAbstraction(None, 0.0, 0, 64, (128,))(c, f)
    assert g.shape == (3, 1, 128)


def test_6dof_analytic_labels_and_pose_algebra(box):
    from vglb.baselines import graspnet as N
    from vglb.sim.robot import hand_rotation

    env, cfg, centre, narrow = box
    ray, pieces = G.RayCaster(env), N.ObjectPieces(env)
    top = centre[2] + BOX[2] / 2
    t = np.array([centre[0], centre[1], top - 0.02 - N.PAD_Z])  # pads 2 cm under the top
    across = hand_rotation(np.array([0.0, 1.0, 0.0]), 90.0, np.rad2deg(narrow) - 90.0)
    along = hand_rotation(np.array([0.0, 1.0, 0.0]), 90.0, np.rad2deg(narrow))
    assert np.allclose(across[:2, 1], [np.cos(narrow), np.sin(narrow)], atol=1e-6)  # closes across the narrow side
    assert N.pose_holds(ray, pieces, across, t) and not N.pose_holds(ray, pieces, along, t)
    assert not N.pose_holds(ray, pieces, across, t - np.array([0.0, 0.0, 0.05]))  # the hand's body in the box
    assert N.robust_quality(ray, pieces, [(across, t)], np.random.default_rng(0))[0] >= 0.9
    R = torch.as_tensor(across[None])
    q = torch.as_tensor(N.matrix_to_quat(across)[None])
    assert torch.allclose(N.quat_to_matrix(q), R, atol=1e-6)
    v = torch.tensor([[0.1, -0.2, 0.3]], dtype=torch.float64)
    turn = N.axis_angle(v)[0].numpy()
    assert np.allclose(turn @ turn.T, np.eye(3), atol=1e-9) and np.isclose(np.arccos((np.trace(turn) - 1) / 2),
                                                                          np.linalg.norm(v.numpy()))
    cp = N.control_points(R, torch.as_tensor(t[None]))[0].numpy()
    assert np.isclose(np.linalg.norm(cp[0] - cp[1]), 2 * N.FINGER_OPEN) and cp[5, 2] > cp[4, 2] > cp[0, 2]
    poses = N.sample_poses(ray, env.object_points().mean(0), np.random.default_rng(1), 40)
    assert len(poses) == 40 and all(R[2, 2] <= N.APPROACH_MAX_Z for R, _ in poses)


def test_refinement_never_lowers_the_evaluators_score():
    from vglb.baselines import graspnet as N

    torch.manual_seed(0)
    ev = N.GraspEvaluator().eval()
    cloud = torch.randn(6, N.N_POINTS, 3) * 0.04
    R = N.axis_angle(torch.randn(6, 3))
    t = torch.randn(6, 3) * 0.05
    with torch.no_grad():
        before = torch.sigmoid(ev(cloud, R, t))
    R2, t2, after = N.refine(ev, cloud, R, t, before, steps=3)
    with torch.no_grad():
        again = torch.sigmoid(ev(cloud, R2, t2))
    assert torch.all(after >= before) and torch.allclose(again, after, atol=1e-5)


def test_the_6dof_samplers_grasps_on_a_training_mesh_are_mostly_collision_free_and_within_the_opening():
    """The sampler trained on one training config's robust poses (as vglb train-planner labels
    them): poses drawn from its prior, on that config's cloud, are mostly free of the object
    and the table, and both jaws meet the object within the stroke."""
    from vglb.baselines import graspnet as N
    from vglb.baselines import planner_train as P
    from vglb.objects.catalogue import catalogue

    cfg = catalogue("grasp", "train-xl")[22]  # a bus: one with robust poses in each round (world 4)
    labelled = [P.analytic6_config({"config": cfg.to_dict(), "seed": 0, "round": r}) for r in range(P.POSE_ROUNDS)]
    R = np.concatenate([d["R"][d["q"] >= N.ROBUST] for d in labelled])
    t = np.concatenate([d["t"][d["q"] >= N.ROBUST] for d in labelled])
    assert len(R) >= 20
    cloud = labelled[0]["cloud"]
    rng = np.random.default_rng(0)
    torch.manual_seed(0)
    vae = N.GraspVAE()
    opt = torch.optim.Adam(vae.parameters(), 1e-3)
    steps = 300
    for step in range(steps):
        cl = cloud[rng.choice(len(cloud), N.N_POINTS, replace=False)]
        k = rng.integers(len(R), size=16)
        loss, _, _ = N.vae_loss(vae, torch.as_tensor(cl - cl.mean(0))[None], torch.zeros(16, dtype=torch.long),
                                torch.as_tensor(R[k], dtype=torch.float32),
                                torch.as_tensor(t[k] - cl.mean(0), dtype=torch.float32),
                                N.KL_WEIGHT * min(1.0, step / (N.KL_WARMUP * steps)))
        opt.zero_grad()
        loss.backward()
        opt.step()
    vae.eval()
    env, _, _ = P._scene(cfg, np.random.default_rng(0))
    ray, pieces = G.RayCaster(env), N.ObjectPieces(env)
    cl = cloud[rng.choice(len(cloud), N.N_POINTS, replace=False)]
    with torch.no_grad():
        q, ts = vae.decode(vae.features(torch.as_tensor(cl - cl.mean(0))[None]).expand(40, -1),
                           torch.randn(40, N.LATENT))
    Rs, ts = N.quat_to_matrix(q).numpy().astype(float), ts.numpy().astype(float) + cl.mean(0)
    free = np.array([not N.collides(pieces, a, b) for a, b in zip(Rs, ts)])
    within = np.array([N.pose_jaw_contacts(ray, a, b) is not None for a, b in zip(Rs, ts)])
    assert (free & within).mean() >= 0.5
