"""invjac.Tracker from Python tracks like invjac-track, saves and loads, and gives poses."""
import numpy as np
import pytest

import invjac
from conftest import DATASETS, run_app

FRAMES = 40  # enough motion to be a track, cheap enough for CI


def first_frames(folder, n):
    frames = []
    for f in invjac.FrameSource(str(folder)):
        frames.append(f)
        if len(frames) == n:
            break
    return frames


def python_track(tracker, frames):
    rows = [tracker.track(f) for f in frames[1:]]
    return np.array([r.corners for r in rows]), np.array([r.ok for r in rows])


# The app's defaults on the fastest motion; options given to both on blur with an occluder.
@pytest.mark.parametrize("dataset, options", [
    ("very-fast", {}),
    ("blur-occlusion", {"points": 200, "seed": 5, "constant_velocity": True}),
])
def test_same_corners_as_invjac_track(tmp_path, dataset, options):
    folder = DATASETS / dataset
    out = tmp_path / "track.csv"
    flags = []
    for k, v in options.items():
        flags += ["--" + k.replace("_", "-")] + ([] if v is True else [v])
    p = run_app("invjac-track", "--input", folder, "--output", out, "--max-frames", FRAMES, "--quiet", *flags)
    assert p.returncode == 0, p.stderr
    app_frames, app_corners, app_ok = invjac.read_track(str(out))
    assert len(app_frames) == FRAMES

    _, gt, _ = invjac.read_track(str(folder / "groundtruth.csv"))
    frames = first_frames(folder, FRAMES)
    tracker = invjac.Tracker(frames[0], gt[0], **options)  # otherwise the app's defaults
    corners, ok = python_track(tracker, frames)
    # The app writes shortest round-trip decimals: the same doubles.
    np.testing.assert_allclose(corners, app_corners[1:], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(ok, app_ok[1:])
    # And it is a real track: within a few pixels of the ground truth.
    err = np.sqrt(((corners - gt[1:FRAMES]) ** 2).sum(axis=2).mean(axis=1))
    assert np.median(err) < 1.0


def test_save_load_tracks_the_same(tmp_path):
    folder = DATASETS / "very-fast"
    frames = first_frames(folder, 12)
    _, gt, _ = invjac.read_track(str(folder / "groundtruth.csv"))
    learned = invjac.Tracker(frames[0], gt[0], points=150, seed=3)
    path = tmp_path / "model.bin"
    learned.save(str(path))
    loaded = invjac.Tracker.load(str(path), frames[0], gt[0])
    assert loaded.points == learned.points and loaded.warp == "homography"
    assert loaded.template_size == learned.template_size
    a, _ = python_track(learned, frames)
    b, _ = python_track(loaded, frames)
    # The loaded model tracks exactly like the learned one (the learner
    # places its points in the file's single precision).
    np.testing.assert_array_equal(a, b)
    again = tmp_path / "again.bin"
    loaded.save(str(again))
    assert again.read_bytes() == path.read_bytes()
    # Loaded without a frame: placed later.
    late = invjac.Tracker.load(str(path))
    with pytest.raises(RuntimeError, match="initialize"):
        late.track(frames[1])
    late.initialize(frames[0], gt[0])
    np.testing.assert_allclose(late.track(frames[1]).corners, b[0], atol=1e-9)


def test_result_fields_and_colour_frames():
    folder = DATASETS / "slow"
    frames = first_frames(folder, 3)
    _, gt, _ = invjac.read_track(str(folder / "groundtruth.csv"))
    gray = invjac.Tracker(frames[0], gt[0], points=200)
    bgr = invjac.Tracker(np.dstack([frames[0]] * 3), gt[0], points=200)
    r = gray.track(frames[1])
    assert r.status == "ok" and r.ok and r.reason == ""
    assert r.corners.shape == (4, 2) and r.corners.dtype == np.float64
    assert 0.9 < r.correlation <= 1.0 and r.ms > 0 and r.iterations > 0
    assert r.pose is None  # no camera given
    # A gray BGR image converts to the same gray frame.
    np.testing.assert_array_equal(bgr.track(np.dstack([frames[1]] * 3)).corners, r.corners)


def test_pose_output_with_camera_and_target_size():
    folder = DATASETS / "slow"
    frames = first_frames(folder, 4)
    _, gt, _ = invjac.read_track(str(folder / "groundtruth.csv"))
    poses = np.loadtxt(folder / "poses.csv", delimiter=",", skiprows=1)
    camera = invjac.Camera.load(str(folder / "camera.json"))
    target = invjac.PlanarTarget.builtin(1.0, 1.0)  # the dataset's size (target.json)
    for warp in ["homography", "pose"]:
        t = invjac.Tracker(frames[0], gt[0], points=150, warp=warp, camera=camera, target_size=(1.0, 1.0))
        for k in (1, 2, 3):
            r = t.track(frames[k])
            assert r.ok and r.pose.shape == (4, 4)
            true = invjac.pose(poses[k, 1:4], poses[k, 4:7])
            # The pose reprojects onto the tracked corners, and is near the true pose.
            # (exactly for the pose warp; planar PnP on the homography's four corners
            # is a least-squares fit of 6 parameters to 8 numbers).
            tol = 1e-6 if warp == "pose" else 0.5
            np.testing.assert_allclose(invjac.project_corners(camera, target, r.pose), r.corners, atol=tol)
            assert np.linalg.norm(r.pose[:3, 3] - true[:3, 3]) < 0.01  # metres, target at ~1.8 m


def test_same_corners_and_poses_as_invjac_track_with_a_camera(tmp_path):
    # One set-up for both: the pose of the corners from planar PnP with the
    # previous pose breaking IPPE's ambiguity, then refined.
    folder = DATASETS / "slow"
    n = 12
    out = tmp_path / "track.csv"
    p = run_app("invjac-track", "--input", folder, "--output", out, "--max-frames", n, "--quiet", "--points", 150,
                "--camera", folder / "camera.json", "--target-size", "1,1")
    assert p.returncode == 0, p.stderr
    table = np.genfromtxt(out, delimiter=",", names=True, dtype=None, encoding=None)
    assert len(table) == n
    frames = first_frames(folder, n)
    _, gt, _ = invjac.read_track(str(folder / "groundtruth.csv"))
    t = invjac.Tracker(frames[0], gt[0], points=150, camera=str(folder / "camera.json"), target_size=(1, 1))
    for k in range(1, n):
        r = t.track(frames[k])
        row = table[k]
        app_corners = np.array([[row[f"x{i}"], row[f"y{i}"]] for i in range(4)])
        np.testing.assert_allclose(r.corners, app_corners, rtol=0, atol=1e-9)
        app_pose = invjac.pose([row["tx"], row["ty"], row["tz"]], [row["ux"], row["uy"], row["uz"]])
        np.testing.assert_allclose(r.pose, app_pose, rtol=0, atol=1e-9)


def test_a_camera_of_another_size_than_the_frames_is_refused():
    folder = DATASETS / "slow"
    frames = first_frames(folder, 1)
    _, gt, _ = invjac.read_track(str(folder / "groundtruth.csv"))
    camera = invjac.Camera.load(str(folder / "camera.json"))
    small = invjac.Camera(camera.fx / 2, camera.fy / 2, camera.cx / 2, camera.cy / 2, 320, 240)
    with pytest.raises(ValueError, match="the camera is 320x240 but the frames are 640x480"):
        invjac.Tracker(frames[0], gt[0], points=150, camera=small, target_size=(1, 1))


def test_camera_file_path_is_accepted():
    folder = DATASETS / "slow"
    frames = first_frames(folder, 2)
    _, gt, _ = invjac.read_track(str(folder / "groundtruth.csv"))
    t = invjac.Tracker(frames[0], gt[0], points=200, camera=str(folder / "camera.json"), target_size=[1, 1])
    assert t.track(frames[1]).pose is not None
