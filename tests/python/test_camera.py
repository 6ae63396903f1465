"""Calibration files from Python: load_camera, CalibratedCamera, and the Tracker's camera= of any format."""
import numpy as np
import pytest

import invjac
from conftest import DATASETS, SOURCE_DIR

DATA = SOURCE_DIR / "tests" / "geometry" / "data"


def test_load_camera_reads_opencv_and_visp_files():
    c = invjac.load_camera(str(DATA / "left_calibration.yml"))
    assert c.model == "opencv" and c.distorted
    assert (c.camera.width, c.camera.height) == (640, 480)
    assert len(c.coefficients) == 5
    xml = invjac.load_camera(str(DATA / "left_calibration.xml"))
    assert xml.coefficients == c.coefficients and xml.camera.fx == c.camera.fx

    v = invjac.load_camera(str(DATA / "visp_cameras.xml"), name="Camera", width=640, height=480)
    assert v.model == "visp" and v.coefficients == pytest.approx([-0.21, 0.24])
    assert invjac.load_camera(str(DATA / "visp_cameras.xml"), name="Camera", width=640, height=480,
                              distortion=False).camera.fx == 600
    with pytest.raises(ValueError, match="2 cameras match"):
        invjac.load_camera(str(DATA / "visp_cameras.xml"), width=640, height=480)
    with pytest.raises(OSError):
        invjac.load_camera(str(DATA / "missing.yml"))


def test_distort_and_undistort_are_inverse():
    c = invjac.load_camera(str(DATA / "left_calibration.yml"))
    p = np.array([[10.0, 20.0], [320.0, 240.0], [630.0, 470.0]])
    np.testing.assert_allclose(c.distort(c.undistort(p)), p, atol=1e-8)
    # The same lens built by hand.
    same = invjac.CalibratedCamera(c.camera, "opencv", c.coefficients)
    np.testing.assert_array_equal(same.undistort(p), c.undistort(p))
    # Barrel distortion undone: a point near the border moves outwards.
    assert c.undistort(p)[0, 0] < p[0, 0]
    img = c.undistort_image(np.full((480, 640), 200, np.uint8))
    assert img.shape == (480, 640) and img[240, 320] == 200
    with pytest.raises(ValueError, match="4, 5, 8 or 12"):
        invjac.CalibratedCamera(c.camera, "opencv", [0.1, 0.2])


def test_camera_load_refuses_a_lens():
    assert invjac.Camera.load(str(DATASETS / "slow" / "camera.json")).fx == 500
    with pytest.raises(ValueError, match="lens distortion"):
        invjac.Camera.load(str(DATA / "left_calibration.yml"))


def test_tracker_takes_any_camera_file(tmp_path):
    folder = DATASETS / "slow"
    frames = []
    for f in invjac.FrameSource(str(folder)):
        frames.append(f)
        if len(frames) == 4:
            break
    _, gt, _ = invjac.read_track(str(folder / "groundtruth.csv"))
    ros = tmp_path / "ost.yaml"
    ros.write_text("image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                   "  data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]\ndistortion_model: plumb_bob\n"
                   "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n")
    poses = []
    for camera in (invjac.Camera(500, 500, 319.5, 239.5, 640, 480), str(folder / "camera.json"), str(ros)):
        t = invjac.Tracker(frames[0], gt[0], points=150, camera=camera, target_size=(1.0, 1.0))
        poses.append([t.track(f).pose for f in frames[1:]])
    np.testing.assert_array_equal(poses[0], poses[1])
    np.testing.assert_array_equal(poses[0], poses[2])
    with pytest.raises(ValueError, match="camera_name"):
        invjac.Tracker(frames[0], gt[0], points=150, camera_name="cam")
