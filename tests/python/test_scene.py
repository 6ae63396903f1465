"""Rendering from Python gives the C++ renderer's images (the frames invjac-make-dataset writes)."""
import numpy as np
import pytest

import invjac
from conftest import DATASETS, run_app


def test_render_matches_the_rendered_dataset_frames():
    folder = DATASETS / "slow"  # no noise, blur, occluder or photometric change: plain renders
    camera = invjac.Camera.load(str(folder / "camera.json"))
    target = invjac.PlanarTarget.from_image(str(folder / "texture.png"), 1.0, 1.0)
    poses = np.loadtxt(folder / "poses.csv", delimiter=",", skiprows=1)
    renderer = invjac.Renderer(camera, target)
    for k, frame in enumerate(invjac.FrameSource(str(folder))):
        if k not in (0, 57):
            if k > 57:
                break
            continue
        cMo = invjac.pose(poses[k, 1:4], poses[k, 4:7])
        img = invjac.render(camera, target, cMo)
        assert img.shape == (480, 640) and img.dtype == np.uint8
        np.testing.assert_array_equal(img, frame)
        np.testing.assert_array_equal(renderer.render(cMo), frame)


def test_render_matches_a_freshly_generated_frame(tmp_path):
    out = tmp_path / "seq"
    p = run_app("invjac-make-dataset", "--out", out, "--frames", 2, "--motion", "fast", "--seed", 5, "--quiet")
    assert p.returncode == 0, p.stderr
    camera = invjac.Camera.load(str(out / "camera.json"))
    target = invjac.PlanarTarget.builtin(1.0, 1.0)  # "builtin" in target.json
    poses = np.loadtxt(out / "poses.csv", delimiter=",", skiprows=1)
    frames = list(invjac.FrameSource(str(out)))
    for k in range(2):
        np.testing.assert_array_equal(invjac.render(camera, target, invjac.pose(poses[k, 1:4], poses[k, 4:7])), frames[k])


def test_scene_objects():
    c = invjac.Camera(fx=400, fy=410, cx=159.5, cy=119.5, width=320, height=240)
    assert (c.width, c.height, c.fx) == (320, 240, 400)
    np.testing.assert_allclose(c.K, [[400, 0, 159.5], [0, 410, 119.5], [0, 0, 1]])
    t = invjac.PlanarTarget(np.full((16, 16), 200, np.uint8), 0.5, 0.25)
    assert t.texture.shape == (16, 16) and t.width_m == 0.5
    np.testing.assert_allclose(t.corners[0], [-0.25, -0.125, 0])
    img = invjac.render(c, t, invjac.pose([0, 0, 1], [0, 0, 0]), background=10)
    assert img[120, 160] == 200 and img[0, 0] == 10
    # Projection agrees with the pinhole model: x = fx X / Z + cx.
    np.testing.assert_allclose(invjac.project_corners(c, t, invjac.pose([0, 0, 1], [0, 0, 0]))[0],
                               [400 * -0.25 + 159.5, 410 * -0.125 + 119.5])
    M = invjac.pose([1, 2, 3], [0.1, -0.2, 0.3])
    np.testing.assert_allclose(invjac.thetau(M), [0.1, -0.2, 0.3], atol=1e-12)


def test_bad_scene_arguments():
    with pytest.raises(ValueError, match="fx"):
        invjac.Camera(fx=-1)
    with pytest.raises(ValueError):
        invjac.PlanarTarget(np.zeros((16, 16), np.uint8), -1, 1)
    with pytest.raises(ValueError, match="rotation"):
        invjac.render(invjac.Camera(), invjac.PlanarTarget.builtin(), np.diag([2.0, 1, 1, 1]))
    with pytest.raises(ValueError, match="4 x 4"):
        invjac.render(invjac.Camera(), invjac.PlanarTarget.builtin(), np.eye(3))
    with pytest.raises(ValueError, match="finite"):
        invjac.render(invjac.Camera(), invjac.PlanarTarget.builtin(), np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="background"):
        invjac.render(invjac.Camera(), invjac.PlanarTarget.builtin(), np.eye(4), background=300)
    with pytest.raises(OSError):
        invjac.Camera.load("/nonexistent/camera.json")
    with pytest.raises(OSError):
        invjac.PlanarTarget.from_image("/nonexistent/texture.png", 1, 1)
