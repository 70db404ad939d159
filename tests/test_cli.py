import json
import subprocess
import sys

import imageio.v3 as iio
import pytest


def vglb(*args, check=True):
    out = subprocess.run([sys.executable, "-m", "vglb.cli", *args], capture_output=True, text=True)
    if check:
        assert out.returncode == 0, out.stderr
    return out


def test_objects_lists_catalogue():
    data = json.loads(vglb("objects", "--task", "push", "--split", "train", "--json").stdout)
    assert data["total"] == 615 and data["meshes"] == 60 and data["counts"]["knife"] == 120
    text = vglb("objects", "--task", "grasp", "--split", "test").stdout
    assert "220 configs from 44 meshes" in text and "plate" in text


def test_render_writes_all_views(tmp_path):
    out = tmp_path / "views.png"
    vglb("render", "--task", "push", "--split", "test", "--index", "3", "--out", str(out))
    img = iio.imread(out)
    assert img.shape == (3 * 130, 5 * 130, 3)  # rows rgb/depth/mask, 5 views, 2 px gaps
    vglb("render", "--task", "grasp", "--split", "train", "--category", "plate", "--index", "1",
         "--views", "random", "--pixels", "64", "--out", str(out))
    assert iio.imread(out).shape == (3 * 66, 5 * 66, 3)


@pytest.mark.parametrize("args,message", [
    (["render", "--category", "spoon", "--out", "x.png"], "unknown category"),
    (["objects", "--task", "pour", "--split", "train"], "invalid choice"),
    (["render", "--task", "push", "--split", "test", "--index", "200", "--out", "x.png"], "out of range"),
    (["render", "--index", "-1", "--out", "x.png"], "out of range"),
    (["render", "--mesh", "/nonexistent/mesh.obj", "--out", "x.png"], "not found"),
    (["render", "--mesh", __file__, "--out", "x.png"], "unsupported mesh format"),
    (["render", "--out", "x.gif"], "--out must end in"),
])
def test_bad_input_gets_one_line_and_exit_2(args, message, tmp_path):
    out = subprocess.run([sys.executable, "-m", "vglb.cli", *args], capture_output=True, text=True, cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and message in out.stderr, out.stderr
    assert not (tmp_path / "x.png").exists()


def test_negative_scale_is_refused(tmp_path):
    import trimesh

    mesh = tmp_path / "box.stl"
    trimesh.creation.box((0.05, 0.05, 0.05)).export(mesh)
    out = vglb("render", "--mesh", str(mesh), "--scale", "-2", "--out", str(tmp_path / "x.png"), check=False)
    assert out.returncode == 2 and "--scale must be a finite number" in out.stderr
    ok = vglb("render", "--mesh", str(mesh), "--scale", "1.2", "--mass", "0.2", "--out", str(tmp_path / "x.png"))
    assert "custom" in ok.stdout and (tmp_path / "x.png").exists()


def test_demo_runs_each_tasks_shipped_selector_end_to_end(tmp_path):
    vglb("demo", "--out", str(tmp_path), "--objects", "2")
    for task in ("grasp", "push", "transport"):
        out = tmp_path / task
        summary = json.loads((out / "demo.json").read_text())
        assert summary["task"] == task and summary["selector"].endswith(f"selector_{task}.pt")
        assert len(summary["configs"]) == 2 and {"selector_3d", "best_fixed", "random"} <= set(summary["success"])
        report = (out / summary["report"]).read_text()
        assert "| selector_3d |" in report and "executed" in report
        assert summary["videos"] and summary["pictures"]
        for v in summary["videos"]:
            frames = iio.imread(out / v, index=None)
            assert len(frames) > 20 and frames.shape[1:] == (240, 320, 3)
        results = json.loads((out / summary["report"]).with_name("results.json").read_text())
        assert results["task"] == task and results["split"] == "test"
        assert results["methods"]["selector_3d"]["n_configs"] == 2


def test_bench_sim_reports_the_figures():
    data = json.loads(vglb("bench", "sim", "--json", "--steps", "150").stdout)
    for key in ("bare_steps_per_s", "env_steps_per_s", "overhead", "render_5views_ms"):
        assert data[key] > 0  # figures only: a ratio of two timings swings with the machine's load
