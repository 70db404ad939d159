import subprocess
import sys

import mujoco
import numpy as np
import pytest

from vglb.errors import VglbError
from vglb.objects.catalogue import Config
from vglb.objects.generators import CATEGORIES, MASS_RANGES, SIZE_RANGES, generate, real_size_range, shape_mass
from vglb.objects.materials import MATERIALS
from vglb.objects.mesh_import import import_mesh
from vglb.objects.shapes import WALL_RAYS
from vglb.sim import scene
from vglb.sim.robot import PandaController


def _rest(shape, seconds=1.0):
    """Drop `shape` 2 mm above the table, let it settle 0.3 s, then watch it for `seconds`."""
    z = scene.TABLE_TOP - shape.vertices[:, 2].min() + 0.002
    model = scene.build_model(shape, [0.5, 0.0, z], [1, 0, 0, 0])
    data = mujoco.MjData(model)
    PandaController(model, data, scene.CONTROL_DT).reset()
    body = model.body("object").id
    mujoco.mj_forward(model, data)
    mujoco.mj_step(model, data, 150)
    p0, q0 = data.xpos[body].copy(), data.xquat[body].copy()
    mujoco.mj_step(model, data, int(seconds / scene.TIMESTEP))
    moved = np.linalg.norm(data.xpos[body] - p0)
    turned = 2 * np.degrees(np.arccos(min(1.0, abs(q0 @ data.xquat[body]))))
    return model, data, body, moved, turned


@pytest.mark.parametrize("category", CATEGORIES)
def test_generator_shapes_compile_fit_and_rest(category):
    lo, hi = (np.array(r) for r in SIZE_RANGES[category])
    shapes = [generate(category, 7000 + i) for i in range(20)]
    assert len({tuple(sorted(s.params.items())) for s in shapes}) == 20  # 20 distinct shapes
    for shape in shapes:
        ext = shape.extents
        assert np.all(ext >= lo - 1e-9) and np.all(ext <= hi + 1e-9), (category, ext)
        real_lo, real_hi = real_size_range(shape)  # and within the real objects' sizes (REAL_SIZES)
        assert np.all(ext >= real_lo - 1e-9) and np.all(ext <= real_hi + 1e-9), (category, shape.params, ext)
        model, data, body, moved, turned = _rest(shape)
        assert np.isfinite(data.qpos).all()
        assert moved < 0.005 and turned < 3.0, (category, shape.params, moved, turned)
        assert scene.on_table(data.xpos[body]) and data.xpos[body][2] > scene.TABLE_TOP
        mass = model.body_subtreemass[body]
        assert 0.02 < mass < 1.5, (category, mass)  # hand-held household objects
        assert mass == pytest.approx(shape_mass(shape), rel=1e-6)  # MuJoCo weighs it as MASS_RANGES does
        # Collision geometry is convex pieces: every object geom is a (convex) mesh.
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body]
        assert all(model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH for g in geoms)


def _inside_any_part(shape, point) -> bool:
    from scipy.spatial import Delaunay

    return any(Delaunay(p.vertices).find_simplex(point) >= 0 for p in shape.parts)


@pytest.mark.parametrize("category", ["bowl", "cup", "basket"])
def test_containers_are_hollow(category):
    for seed in range(5):
        shape = generate(category, seed)
        lo, hi = shape.vertices.min(0), shape.vertices.max(0)
        centre = (lo + hi) / 2
        if category == "cup":  # the handle is on +x: the body's axis is r in from its -x side
            centre[0] = lo[0] + shape.params["r"]
        foot, base_t = shape.params["foot"], shape.params["base_t"]
        # Above the base and below the rim, the centre line is empty space...
        rim = lo[2] + shape.params["h"]
        for z in np.linspace(lo[2] + foot + base_t + 0.003, rim - 0.005, 6):
            assert not _inside_any_part(shape, [centre[0], centre[1], z]), (category, seed, z)
        # ...the base is solid...
        assert _inside_any_part(shape, [centre[0], centre[1], lo[2] + foot + base_t / 2])
        # ...and a bowl stands on a foot ring, with air under the middle of its base.
        if category == "bowl":
            assert foot >= 0.005
            assert not _inside_any_part(shape, [centre[0], centre[1], lo[2] + foot / 2])


def _min_width(v: np.ndarray) -> float:
    """A convex piece's thinnest extent (over its faces' normals): a wall segment's thickness."""
    from scipy.spatial import ConvexHull

    n = ConvexHull(v).equations[:, :3]
    p = v @ n.T
    return float((p.max(0) - p.min(0)).min())


@pytest.mark.parametrize("category, walls", [("bowl", slice(-12, None)), ("cup", slice(1, 11)),
                                             ("plate", slice(9, 33)), ("basket", slice(0, 5))])
def test_walls_are_their_stated_thickness(category, walls):
    """The thickness a generator states (params["t"]) is what its wall pieces measure."""
    for seed in range(5):
        shape = generate(category, seed)
        t = shape.params["t"]
        widths = [_min_width(p.vertices) for p in shape.parts[walls]]
        assert len(widths) >= 5
        assert all(abs(w - t) <= 0.02 * t for w in widths), (category, seed, t, widths)


@pytest.mark.parametrize("category", CATEGORIES)
def test_generated_masses_are_real(category):
    """The canonical shape (before the catalogue's augmentation scales it) weighs what the real
    object does: MASS_RANGES, from the cited masses (vglb.objects.generators.SOURCES)."""
    lo, hi = MASS_RANGES[category]
    for seed in range(20):
        shape = generate(category, 3000 + seed)
        assert lo <= shape_mass(shape) <= hi, (category, seed, shape_mass(shape), (lo, hi))
        # Every piece says what it is made of (its friction comes from that).
        assert all(p.material in MATERIALS for p in shape.parts), (category, [p.material for p in shape.parts])
        assert all(p.density > 0 for p in shape.parts)


@pytest.mark.parametrize("category", ["bowl", "cup", "plate", "basket", "cap"])
def test_scaled_copies_keep_their_walls_and_their_box(category):
    """The catalogue's scaled copies: every wall piece as thick as the canonical one (a real
    bowl's wall does not thicken with its size), the box what the scale asked for."""
    from vglb.objects.catalogue import _shape, catalogue

    scaled = [c for c in catalogue("grasp", "test") if c.category == category and c.copy > 0]
    assert scaled
    for c in scaled:
        base, shape = _shape(category, c.shape_seed), c.shape()
        assert np.allclose(shape.extents, base.extents * np.asarray(c.scale), atol=5e-5)
        walls = [(p0, p) for p0, p in zip(base.parts, shape.parts) if p0.wall]
        assert len(walls) >= 5
        for p0, p in walls:
            n = np.asarray(p0.wall[1:4]) / np.asarray(c.scale)  # a plane's normal maps by the inverse scale
            assert np.allclose(p.wall[1:4], n / np.linalg.norm(n)) and p.wall[0] == p0.wall[0]
            assert np.ptp(p.vertices @ np.asarray(p.wall[1:4])) == pytest.approx(p0.wall[0], rel=1e-6)
            assert np.ptp(p0.vertices @ np.asarray(p0.wall[1:4])) == pytest.approx(p0.wall[0], rel=1e-9)
        # A ring's pieces stay joined: corners two neighbours share stay together (exactly under
        # a scale equal in x and y; the supplement's odd axis in x or y parts them by under 1 mm).
        for (a0, a), (b0, b) in zip(walls[:-1], walls[1:]):
            i, j = np.nonzero(np.linalg.norm(a0.vertices[:, None] - b0.vertices[None], axis=2) < 1e-9)
            if len(i) and a0.wall[4] == b0.wall[4] == WALL_RAYS:  # (not across a mitre: cavetto to lip)
                gap = np.linalg.norm(a.vertices[i] - b.vertices[j], axis=1).max()
                assert gap < (1e-9 if c.scale[0] == c.scale[1] else 1e-3), (c.id, gap)


def test_plate_has_a_flat_well_a_foot_ring_and_a_near_flat_lip():
    """A real plate (generators.plate): it stands on a foot ring with air under the well's
    middle; the well is flat and solid; the rim's top rises only a few degrees to the edge."""
    for seed in range(6):
        shape = generate("plate", seed)
        prm = shape.params
        lo, hi = shape.vertices.min(0), shape.vertices.max(0)
        c = (lo + hi) / 2
        foot, t = prm["foot"], prm["t"]
        # Under the well's middle, air to the foot ring's height; the ring itself is solid there.
        assert foot >= 0.003 and not _inside_any_part(shape, [c[0], c[1], lo[2] + foot / 2])
        ring = prm["r_foot"] * np.cos(np.pi / 8) - t / 2  # mid-wall of the ring's flat side at angle pi/8
        assert _inside_any_part(shape, [c[0] + ring * np.cos(np.pi / 8), c[1] + ring * np.sin(np.pi / 8),
                                        lo[2] + foot / 2])
        # Only the foot ring touches the table upright: everything else is at least the foot above it.
        others = np.concatenate([p.vertices for p in shape.parts[8:]])
        assert others[:, 2].min() - lo[2] == pytest.approx(foot, abs=1e-9)
        # The well: solid across its middle, flat (its top at one height), t thick.
        for x in np.linspace(-0.8, 0.8, 5) * prm["r_base"] * 0.9:
            assert _inside_any_part(shape, [c[0] + x, c[1], lo[2] + foot + t / 2])
            assert not _inside_any_part(shape, [c[0] + x, c[1], lo[2] + foot + t + 0.001])
        # The lip: near-flat, its top rising 4-10 degrees toward the edge, which is the plate's top.
        lips = shape.parts[-12:]
        tops = np.concatenate([p.vertices[p.vertices[:, 2] > p.vertices[:, 2].max() - 1e-9] for p in lips])
        assert tops[:, 2].max() == pytest.approx(hi[2])
        for p in lips:
            n = np.asarray(p.wall[1:4])
            assert n[2] > 0 and 3.9 <= np.degrees(np.arccos(n[2])) <= 10.1  # the top face's tilt
        # Between the well and the lip, the cavetto rises more steeply than the lip.
        cav = np.asarray(shape.parts[9].wall[1:4])
        assert np.degrees(np.arccos(abs(cav[2]))) > 10.1
        assert 0.20 <= hi[0] - lo[0] <= 0.28 and 0.022 <= hi[2] - lo[2] <= 0.038


def test_cap_is_a_thin_hollow_crown_with_a_visor():
    for seed in range(5):
        shape = generate("cap", seed)
        prm = shape.params
        assert len(shape.parts) < 40  # MuJoCo collides every piece
        assert 0.0012 <= prm["t"] <= 0.002 and 0.003 <= prm["visor_t"] <= 0.004
        assert 0.055 <= prm["h"] <= 0.10
        lo, hi = shape.vertices.min(0), shape.vertices.max(0)
        cx, cy = lo[0] + prm["a"], (lo[1] + hi[1]) / 2  # the crown's axis; the visor is on +x
        # Air under the crown, from just above the visor's level to just under its top...
        for z in np.linspace(lo[2] + prm["visor_t"] + 0.002, lo[2] + prm["h"] - prm["t"] - 0.001, 8):
            assert not _inside_any_part(shape, [cx, cy, z]), (seed, z)
        # ...and at its top, the shell; every crown panel is as thin as the stated shell.
        assert _inside_any_part(shape, [cx, cy, lo[2] + prm["h"] - prm["t"] / 2])
        assert all(0.85 * prm["t"] <= _min_width(p.vertices) <= 1.05 * prm["t"] for p in shape.parts[:30])
        # Beside the axis, inside the side wall at mid-height, air too.
        assert not _inside_any_part(shape, [cx - 0.8 * prm["a"], cy, lo[2] + 0.3 * prm["h"]])
        # The visor reaches out in front of the crown by its length.
        assert hi[0] - (cx + prm["a"]) == pytest.approx(prm["brim"], abs=1e-6)
        assert all(p.material == "fabric" for p in shape.parts)


def test_thin_long_and_flat_categories():
    knife = generate("knife", 3).extents
    assert knife[0] > 6 * knife[1] and knife[2] < 0.03
    plate = generate("plate", 3).extents
    assert plate[2] < 0.04 and plate[0] > max(0.15, 4 * plate[2])  # flat, wider than the 8 cm opening
    cup = generate("cup", 3).extents
    assert cup[0] > cup[1] + 0.015  # the handle sticks out


def _l_shape_obj(path):
    import trimesh

    a = trimesh.creation.box((0.12, 0.04, 0.04))
    b = trimesh.creation.box((0.04, 0.04, 0.10))
    b.apply_translation((0.04, 0, 0.07))
    trimesh.util.concatenate([a, b]).export(path)


def test_user_mesh_imports_decomposes_and_rests(tmp_path):
    path = tmp_path / "ell.obj"
    _l_shape_obj(path)
    shape = import_mesh(path, scale=1.5, mass=0.3)
    assert len(shape.parts) >= 2  # a concave L needs more than one convex piece
    assert np.allclose(shape.extents, np.array([0.12, 0.04, 0.14]) * 1.5, atol=0.01)
    model, data, body, moved, turned = _rest(shape)
    assert abs(model.body_subtreemass[body] - 0.3) < 1e-6
    assert moved < 0.005 and turned < 3.0
    # Decomposition is cached: the second import reads the cache and agrees.
    again = import_mesh(path, scale=1.5, mass=0.3)
    assert all(np.allclose(a.vertices, b.vertices) for a, b in zip(shape.parts, again.parts))
    # And a custom config runs in the env.
    from vglb.tasks.tabletop import GraspEnv

    cfg = Config(task="grasp", split="test", category="custom", shape_seed=0, mesh_index=0, copy=0,
                 mesh={"path": str(path), "scale": 1.0, "mass": 0.2})
    env = GraspEnv(render_views=False)
    obs, info = env.reset(options={"config": cfg})
    assert info["failure"] is None and obs["state"][2] > scene.TABLE_TOP
    env.close()


def test_broken_mesh_gives_clear_error(tmp_path):
    bad = tmp_path / "broken.obj"
    bad.write_text("this is not a mesh\n")
    with pytest.raises(VglbError, match="cannot read mesh"):
        import_mesh(bad)
    with pytest.raises(VglbError, match="not found"):
        import_mesh(tmp_path / "missing.stl")
    with pytest.raises(VglbError, match="unsupported mesh format"):
        (tmp_path / "x.txt").write_text("v 0 0 0\n")
        import_mesh(tmp_path / "x.txt")
    good = tmp_path / "ell.obj"
    _l_shape_obj(good)
    with pytest.raises(VglbError, match="scale must be positive"):
        import_mesh(good, scale=-1)
    # From the command line: one line on stderr, exit code 2.
    out = subprocess.run([sys.executable, "-m", "vglb.cli", "render", "--mesh", str(bad), "--out",
                          str(tmp_path / "x.png")], capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "cannot read mesh" in out.stderr
