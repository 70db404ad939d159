import numpy as np
import pytest

from vglb.errors import VglbError
from vglb.objects.catalogue import get_config
from vglb.perception.geometry import MASK_OBJECT, MASK_ROBOT, unproject
from vglb.perception.views import View, original_views, paper_views, sample_views


def _object_pixels_in_box(env, views, tol=0.003):
    lo, hi = env.object_box()
    outs = env.observe_views(views)
    for view, o in zip(views, outs):
        assert o["rgb"].dtype == np.uint8 and o["rgb"].shape == (128, 128, 3)
        assert o["depth"].dtype == np.float32 and o["mask"].dtype == np.int32
        obj = o["mask"] == MASK_OBJECT
        assert obj.sum() > 30, view  # the object is in sight
        pts = unproject(o["depth"], o["K"], o["extrinsics"], obj)
        outside = np.maximum(np.maximum(lo - tol - pts, 0), np.maximum(pts - hi - tol, 0)).max(1)
        assert outside.max() == 0.0, (view, outside.max())
        # Extrinsics: a rotation, the camera where the view says, looking at the look-at point.
        R, t = o["extrinsics"][:3, :3], o["extrinsics"][:3, 3]
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-6) and np.isclose(np.linalg.det(R), 1.0)
        assert np.allclose(t, view.position, atol=1e-5)
        to_look = np.asarray(view.lookat) - t
        assert np.allclose(R[:, 2], to_look / np.linalg.norm(to_look), atol=1e-5)
        assert R[2, 1] < 0  # image y points down in the world when the camera is upright


@pytest.mark.parametrize("index", [0, 57, 131])
def test_depth_round_trip_lands_on_object(grasp_env, index):
    grasp_env.reset(options={"config": get_config("grasp", "test", index)})
    _object_pixels_in_box(grasp_env, paper_views())
    _object_pixels_in_box(grasp_env, sample_views(np.random.default_rng(index), 4, distance=(0.5, 0.8)))


def test_layouts_and_sizes(grasp_env):
    assert [v.azimuth for v in paper_views()] == [-90, -45, 0, 45, 90]
    orig = original_views()
    assert len(orig) == 30 and {v.elevation for v in orig} == {20, 40, 60} and {v.distance for v in orig} == {0.5}
    grasp_env.reset(options={"config": get_config("grasp", "test", 3)})
    big = grasp_env.observe_views(paper_views()[:1], size=200)[0]
    assert big["rgb"].shape == (200, 200, 3) and big["K"][0, 2] == pytest.approx(99.5)
    # The robot is visible from the table front and masked as the robot.
    front = grasp_env.observe_views([View(0, 30, 1.4, (0.3, 0, 0.6))])[0]
    assert (front["mask"] == MASK_ROBOT).sum() > 100


def test_view_validation():
    with pytest.raises(VglbError):
        View(distance=-1)
    with pytest.raises(VglbError):
        sample_views(np.random.default_rng(0), 2, elevation=(60, 20))
    v = View(10, 30, 0.7)
    assert View.from_dict(v.to_dict()) == v


def test_closing_one_renderer_leaves_another_drawing():
    """MjrContext.free deletes GL objects by id in the current context: closing a renderer while
    another's context was current deleted that one's framebuffer, and every view it drew after
    came back as the last image it had read."""
    from vglb.perception.views import paper_views
    from vglb.tasks.tabletop import PushEnv

    views = paper_views()[1:4]
    a, b = (PushEnv(split=s, control="pose", render_views=False) for s in ("test", "train"))
    try:
        a.reset(seed=0, options={"config": get_config("push", "test", 0)})
        b.reset(seed=0, options={"config": get_config("push", "train", 3)})
        before = a.observe_views(views)
        b.observe_views(views)
        a.observe_views(views)  # a's context is the current one
        b.close()
        after = a.observe_views(views)
        for x, y in zip(before, after):
            np.testing.assert_array_equal(x["rgb"], y["rgb"])
            np.testing.assert_array_equal(x["mask"], y["mask"])
        assert not np.array_equal(after[0]["rgb"], after[2]["rgb"])  # three views, not one image thrice
    finally:
        a.close()
        b.close()
