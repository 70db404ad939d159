import numpy as np
import pytest

from vglb.errors import VglbError
from vglb.objects.catalogue import (FLIPS, MIN_GOAL_DISTANCE, ROTATED_AT_TRAIN, Config, _rng, _shape, augment_scale,
                                    catalogue, counts, get_config, real_scale)
from vglb.objects.generators import REAL_SIZES, generate, real_size_range

PUSH_TRAIN = dict(camera=30, cap=15, basket=30, keyboard=60, earphone=15, bottle=30, bowl=30, cup=30, can=15,
                  bus=120, car=120, knife=120)


def test_push_counts_follow_supplement_d():
    assert len(catalogue("push", "train")) == 60 * 5 + 21 * 5 * 3 == 615
    assert counts("push", "train") == PUSH_TRAIN
    assert len(catalogue("push", "test")) == 200
    meshes = {(c.category, c.shape_seed) for c in catalogue("push", "test")}
    assert len(meshes) == 40


def test_grasp_adds_plates():
    assert len(catalogue("grasp", "train")) == 615 + 30
    assert len(catalogue("grasp", "test")) == 200 + 20
    assert counts("grasp", "train")["plate"] == 30
    assert "plate" not in counts("push", "train")


@pytest.mark.parametrize("task", ["grasp", "push"])
def test_train_and_test_shapes_never_overlap(task):
    train = catalogue(task, "train")
    test = catalogue(task, "test")
    train_shapes = {(c.category, c.shape_seed) for c in train}
    test_shapes = {(c.category, c.shape_seed) for c in test}
    assert not train_shapes & test_shapes
    # Distinct seeds must also give distinct geometry.
    from vglb.objects.catalogue import _shape

    def params(key):
        return tuple(sorted((k, round(v, 9)) for k, v in _shape(*key).params.items() if k != "seed"))

    assert not {params(s) for s in train_shapes} & {params(s) for s in test_shapes}


def test_train_xl_spans_every_category_in_any_prefix_with_new_meshes_in_every_pose():
    from vglb.objects.catalogue import MESHES, XL_SHAPE_SEED_OFFSET, _xl_catalogue

    xl = _xl_catalogue("grasp", "train-xl", 4)
    categories = list(MESHES["train"])
    assert [c.category for c in xl[:len(categories)]] == categories and len(xl) == 4 * len(categories)
    assert all(c.split == "train-xl" and c.shape_seed >= XL_SHAPE_SEED_OFFSET for c in xl)
    assert "plate" not in {c.category for c in _xl_catalogue("push", "train-xl", 1)}
    yaws = [c.yaw for c in xl]
    assert len({c.flip for c in xl}) >= 4 and len(set(yaws)) == len(xl) and np.ptp(yaws) > 300  # flipped, turned
    others = {c.id for split in ("train", "test") for c in catalogue("grasp", split)}
    shapes = {(c.category, c.shape_seed) for split in ("train", "test") for c in catalogue("grasp", split)}
    assert not {c.id for c in xl} & others and not {(c.category, c.shape_seed) for c in xl} & shapes
    assert [c.id for c in _xl_catalogue("grasp", "train-xl", 4)] == [c.id for c in xl]


def test_train_everyday_is_our_kinds_only_with_shapes_no_other_split_has():
    from vglb.objects.catalogue import EVERYDAY_SHAPE_SEED_OFFSET, MESHES
    from vglb.objects.generators import EVERYDAY_CATEGORIES, PAPER_CATEGORIES

    everyday = catalogue("grasp", "train-everyday")
    kinds = list(EVERYDAY_CATEGORIES)
    assert [c.category for c in everyday[:len(kinds)]] == kinds and len(everyday) % len(kinds) == 0
    assert all(c.split == "train-everyday" and c.shape_seed >= EVERYDAY_SHAPE_SEED_OFFSET for c in everyday)
    # Supplement D's splits and train-xl keep its categories (and so their configs) unchanged.
    assert set(MESHES["train"]) == set(MESHES["test"]) == set(PAPER_CATEGORIES)
    assert not {c.category for split in ("train", "test", "train-xl") for c in catalogue("grasp", split)} & set(kinds)
    assert len({c.flip for c in everyday[:40]}) >= 4  # flipped and turned, as train-xl


def test_augmentation_and_poses():
    for c in catalogue("push", "train"):
        if c.copy > 0:  # the supplement's factors, drawn as before, moved within the real range
            rng = _rng("train", c.category, c.mesh_index, c.copy)
            assert c.scale == real_scale(augment_scale(rng), _shape(c.category, c.shape_seed))
        assert c.flip == "none"
        assert c.yaw in ((0.0, 45.0, 90.0, 135.0) if c.category in ROTATED_AT_TRAIN else (0.0,))
        if c.copy == 0:
            assert c.scale == (1.0, 1.0, 1.0)
    test = catalogue("grasp", "test")
    for c in test:
        if c.category in ("car", "cup", "bowl", "plate"):
            assert c.flip in ("none", "x180")
        if c.category == "bus":
            assert c.flip not in ("y90", "y-90")  # never on its smallest (end) face
        assert 0.0 <= c.yaw < 360.0
    assert len({c.flip for c in test}) == len(FLIPS)


def test_goals():
    for c in catalogue("grasp", "train") + catalogue("grasp", "test"):
        assert 0.1 - 1e-9 <= c.goal[2] - 0.4 <= 0.3 + 1e-9
    for c in catalogue("push", "test"):
        start = np.array([0.5, 0.0]) + c.start_offset
        assert np.linalg.norm(np.array(c.goal[:2]) - start) >= MIN_GOAL_DISTANCE
        assert np.all(np.abs(c.start_offset) <= [0.08, 0.15])


def test_config_ids_are_stable_and_unique():
    configs = catalogue("push", "train")
    assert len({c.id for c in configs}) == len(configs)
    c = get_config("push", "train", 17)
    again = Config.from_dict(c.to_dict())
    assert again.id == c.id and again == c
    d = c.to_dict()
    d["yaw"] = 12.0
    with pytest.raises(VglbError, match="does not match"):
        Config.from_dict(d)
    d.pop("id")
    assert Config.from_dict(d).id != c.id


def test_bad_requests():
    with pytest.raises(VglbError, match="unknown task"):
        catalogue("pour", "train")
    with pytest.raises(VglbError, match="out of range"):
        get_config("push", "test", 200)
    with pytest.raises(VglbError, match="unknown category"):
        Config(task="push", split="train", category="spoon", shape_seed=0, mesh_index=0, copy=0)
    with pytest.raises(VglbError, match="positive"):
        Config(task="push", split="train", category="can", shape_seed=0, mesh_index=0, copy=0, scale=(1, -1, 1))


@pytest.mark.parametrize("split", ["train", "test", "train-xl", "train-everyday"])
def test_every_object_lies_within_its_cited_real_size(split):
    """Issue 42: the supplement's scaling varies an object within the real objects' sizes
    (generators.REAL_SIZES), it does not multiply a real size again. Push draws the same objects."""
    grasp = catalogue("grasp", split)
    full = split in ("train", "test")  # there the whole scaled shape (its walls kept); elsewhere its box
    push = {(c.category, c.mesh_index, c.copy, c.flip, c.yaw): c.scale
            for c in (catalogue("push", split) if full else [])}
    assert not full or len(push) == sum(c.category != "plate" for c in grasp)
    for c in grasp:
        base = _shape(c.category, c.shape_seed) if full else generate(c.category, c.shape_seed)
        ext = (c.shape() if full else base).extents * (1.0 if full else np.asarray(c.scale))
        lo, hi = real_size_range(base)
        assert np.all(ext >= lo - 1e-4) and np.all(ext <= hi + 1e-4), (c.category, c.copy, ext, lo, hi)
        if c.copy == 0 and split in ("train", "test"):
            assert c.scale == (1.0, 1.0, 1.0)  # copy 0 is the mesh as generated
        if full and c.category != "plate":
            assert push[(c.category, c.mesh_index, c.copy, c.flip, c.yaw)] == c.scale


def test_the_supplement_factors_map_onto_the_real_range():
    """f = 0.707 is the range's smallest size, 1.414 its largest, 1 (p = 0.5) the shape itself,
    log-linear in between; per axis, as the supplement's one odd axis."""
    shape = generate("can", 5)
    lo, hi = real_size_range(shape)
    g = shape.extents
    assert np.allclose(g * real_scale((0.707,) * 3, shape), lo)
    assert np.allclose(g * real_scale((1.414,) * 3, shape), hi)
    assert np.allclose(real_scale((0.707 * np.sqrt(2),) * 3, shape), 1.0, atol=2e-3)
    s = real_scale((1.0, 1.2, 0.8), shape)
    assert s[1] > 1.0 > s[2] and abs(s[0] - 1.0) < 2e-3
    mid = real_scale((0.707 * 2 ** 0.75,) * 3, shape)  # p = 0.75: halfway (in logs) from g to hi
    assert np.allclose(g * mid, np.sqrt(g * hi))
    for category, kinds in REAL_SIZES.items():
        for kind, (lo, hi, source) in kinds.items():
            assert np.all(np.array(lo) <= hi) and source, (category, kind)
