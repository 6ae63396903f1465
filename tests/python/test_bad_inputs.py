"""Bad arrays and files raise Python exceptions with the library's messages, never crash."""
import numpy as np
import pytest

import invjac
from conftest import DATASETS


@pytest.fixture(scope="module")
def scene():
    frames = []
    for f in invjac.FrameSource(str(DATASETS / "slow")):
        frames.append(f)
        if len(frames) == 2:
            break
    _, gt, _ = invjac.read_track(str(DATASETS / "slow" / "groundtruth.csv"))
    return frames, gt[0]


@pytest.fixture(scope="module")
def tracker(scene):
    frames, corners = scene
    return invjac.Tracker(frames[0], corners, points=200)


@pytest.mark.parametrize("frame, message", [
    (np.zeros(640, np.uint8), "H x W"),
    (np.zeros((480, 640), np.int8), "uint8, uint16, float32 or float64"),
    (np.zeros((480, 640), np.complex64), "uint8, uint16, float32 or float64"),
    (np.zeros((480, 640, 2), np.uint8), "H x W"),
    (np.zeros((2, 480, 640, 3), np.uint8), "H x W"),
    (np.zeros((0, 640), np.uint8), "empty"),
    ("frame.png", "NumPy"),
    (None, "NumPy"),
])
def test_bad_frames(tracker, scene, frame, message):
    with pytest.raises(ValueError, match=message):
        tracker.track(frame)
    with pytest.raises(ValueError, match=message):
        invjac.Tracker(frame, scene[1], points=200)


def test_frame_of_another_dtype(tracker):
    # Scaled to 8 bits as the first frame was: another dtype would be scaled otherwise.
    with pytest.raises(ValueError, match="its dtype is float32, the first frame's uint8"):
        tracker.track(np.zeros((480, 640), np.float32))


def test_frame_of_another_size(scene):
    frames, corners = scene
    t = invjac.Tracker(frames[0], corners, points=200)
    # Refused as invjac-track refuses it, not reported lost; the tracker is untouched.
    with pytest.raises(ValueError, match="the frame is 10x10, the first frame is 640x480"):
        t.track(np.zeros((10, 10), np.uint8))
    assert t.track(frames[1]).ok


def test_non_contiguous_views_work(scene):
    frames, corners = scene
    expected = invjac.Tracker(frames[0], corners, points=200).track(frames[1]).corners
    wide = np.zeros((480, 1280), np.uint8)
    wide[:, ::2] = frames[1]
    view = wide[:, ::2]
    assert not view.flags.c_contiguous
    a = invjac.Tracker(frames[0], corners, points=200)
    np.testing.assert_array_equal(a.track(view).corners, expected)
    # Fortran order too.
    c = invjac.Tracker(np.asfortranarray(frames[0]), corners, points=200)
    np.testing.assert_array_equal(c.track(np.asfortranarray(frames[1])).corners, expected)


@pytest.mark.parametrize("corners, message", [
    (np.full((4, 2), np.nan), "finite"),
    (np.array([[1, 2], [3, 4], [5, 6]]), "4 x 2"),
    (np.arange(7.0), "8 numbers"),
    (["a"] * 8, "numbers"),
    (None, "None"),
])
def test_bad_corners(scene, corners, message):
    with pytest.raises(ValueError, match=message):
        invjac.Tracker(scene[0][0], corners, points=200)


def test_impossible_corners_and_options(scene):
    frame, corners = scene[0][0], scene[1]
    with pytest.raises(ValueError, match="TL, TR, BR, BL"):
        invjac.Tracker(frame, corners[::-1], points=200)  # mirrored order
    with pytest.raises(ValueError):
        invjac.Tracker(frame, corners + 5000, points=200)  # outside the image
    with pytest.raises(ValueError, match="warp"):
        invjac.Tracker(frame, corners, warp="affine")
    with pytest.raises(ValueError, match="pose"):
        invjac.Tracker(frame, corners, warp="pose")  # no camera
    with pytest.raises(ValueError, match="min_correlation"):
        invjac.Tracker(frame, corners, min_correlation=float("nan"))
    with pytest.raises(ValueError, match="points"):
        invjac.Tracker(frame, corners, points=0)
    with pytest.raises(ValueError, match="target_size"):
        invjac.Tracker(frame, corners, target_size=(1, -1), camera=invjac.Camera())
    with pytest.raises(ValueError, match="layout"):
        invjac.Tracker(frame, corners, layout="spiral")
    with pytest.raises(ValueError):
        invjac.Tracker(frame, np.zeros((4, 2)), points=200)  # degenerate
    with pytest.raises(RuntimeError, match="texture"):
        invjac.Tracker(np.full_like(frame, 90), corners, points=200)  # nothing to learn from


def test_model_files(tmp_path, tracker):
    with pytest.raises(OSError, match="missing"):
        invjac.Tracker.load(str(tmp_path / "missing.bin"))
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"not a model at all")
    with pytest.raises(ValueError, match="junk.bin"):
        invjac.Tracker.load(str(junk))
    with pytest.raises(OSError):
        tracker.save(str(tmp_path / "no-such-dir" / "model.bin"))
    with pytest.raises(OSError):
        invjac.FrameSource(str(tmp_path / "nothing-here"))
    with pytest.raises(OSError):
        invjac.read_track(str(tmp_path / "missing.csv"))
    bad = tmp_path / "bad.csv"
    bad.write_text("frame,x0\n0,zero\n")
    with pytest.raises(ValueError, match="bad.csv"):
        invjac.read_track(str(bad))
