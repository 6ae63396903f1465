"""The Python API as complete as the command line (issue 23): FrameSource's
length and rate, Scenario from a dict and edited, one servo law per
run_servo call, warnings for a rank-0 learning and for a point count the
grid cannot give."""
import shutil
import warnings

import numpy as np
import pytest

import invjac
from conftest import DATASETS


# --- FrameSource -----------------------------------------------------------

def test_frame_source_length_fps_and_size():
    src = invjac.FrameSource(str(DATASETS / "very-fast"))
    assert len(src) == 100  # frames/0000.png .. 0099.png
    assert src.fps is None  # images have no rate
    assert src.size == (640, 480)
    assert sum(1 for _ in src) == 100


def test_frame_source_length_from_a_start_frame_and_a_gap(tmp_path):
    frames = sorted((DATASETS / "very-fast" / "frames").glob("*.png"))[:6]
    for i, f in enumerate(frames[:5], start=1):
        shutil.copy(f, tmp_path / f"img_{i:03d}.png")
    shutil.copy(frames[5], tmp_path / "img_007.png")  # after a gap: not part of the sequence
    assert len(invjac.FrameSource(str(tmp_path / "img_%03d.png"))) == 5
    later = invjac.FrameSource(str(tmp_path / "img_%03d.png"), start_frame=3)
    assert len(later) == 3
    next(later)
    assert later.index == 3
    with pytest.raises(ValueError, match="start_frame"):
        invjac.FrameSource(str(tmp_path / "img_%03d.png"), start_frame=-2)


# --- Tracker: the point count ------------------------------------------------

def scene(width_m, height_m):
    camera = invjac.Camera()
    target = invjac.PlanarTarget.builtin(width_m, height_m)
    cMo = invjac.pose([0, 0, 3], [0, 0, 0])
    return invjac.render(camera, target, cMo), invjac.project_corners(camera, target, cMo)


def test_a_point_count_the_grid_cannot_give_is_said():
    frame, corners = scene(1.5, 1.0)  # a 3:2 template
    with pytest.warns(UserWarning, match=r"points=400: the tracker learned (\d+) sample points") as record:
        t = invjac.Tracker(frame, corners, points=400, samples=400)
    said = int(str(record[0].message).split("learned ")[1].split()[0])
    assert said == t.points != 400
    assert "grid" in str(record[0].message)


def test_a_point_count_the_grid_gives_is_not_warned():
    frame, corners = scene(1.0, 1.0)  # square: a 20 x 20 grid
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t = invjac.Tracker(frame, corners, points=400, samples=400)
    assert t.points == 400


# --- learn_inverse_jacobian: rank 0 -------------------------------------------

def test_features_that_do_not_change_are_warned():
    with pytest.warns(RuntimeWarning, match="rank 0"):
        r = invjac.learn_inverse_jacobian(lambda th: np.ones(4), [0.0, 0.0], [0.1, 0.1], 20)
    assert r.rank == 0 and not r.J.any()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert invjac.learn_inverse_jacobian(lambda th: np.r_[th, th], [0.0, 0.0], [0.1, 0.1], 20).rank == 2


# --- Scenario from a dict, edited ---------------------------------------------

SMALL = {
    "initial_displacement": {"translation_m": [0.05, 0, 0], "rotation_thetau_deg": [0, 0, 10]},
    "max_iterations": 300,
}


def test_scenario_from_a_dict_is_the_file_it_would_be(tmp_path):
    import json
    path = tmp_path / "small.json"
    path.write_text(json.dumps(SMALL))
    from_file = invjac.load_scenario(str(path))
    from_dict = invjac.Scenario(SMALL, name="small")
    assert from_dict.name == "small" and from_dict.max_iterations == 300
    np.testing.assert_array_equal(from_dict.initial_displacement, from_file.initial_displacement)
    a = invjac.run_servo(from_dict, "ibvs-current", cache=None)
    b = invjac.run_servo(from_file, "ibvs-current", cache=None)
    np.testing.assert_array_equal(a.translation_error_m, b.translation_error_m)
    # {} or nothing: the paper's set-up with the camera at the goal.
    assert invjac.Scenario().lambda_ == pytest.approx(0.2)
    np.testing.assert_array_equal(invjac.Scenario({}).initial_displacement, np.eye(4))


def test_a_bad_dict_names_the_field():
    with pytest.raises(ValueError, match="gain"):
        invjac.Scenario({"gain": 0.3})
    with pytest.raises(ValueError, match="lambda"):
        invjac.Scenario({"lambda": -1})
    with pytest.raises(ValueError, match="not JSON data"):
        invjac.Scenario({"lambda": float("nan")})


def test_a_gain_sweep_edits_one_scenario():
    sc = invjac.Scenario(SMALL)
    iterations = {}
    for gain in (0.1, 0.2, 0.4):
        sc.lambda_ = gain
        assert sc.lambda_ == gain
        iterations[gain] = invjac.run_servo(sc, "ibvs-current", cache=None).iterations
    # A larger gain converges in fewer iterations (exponential decrease at rate lambda).
    assert iterations[0.1] > iterations[0.2] > iterations[0.4], iterations


def test_an_edit_that_makes_the_scenario_invalid_is_refused_and_undone():
    sc = invjac.Scenario(SMALL)
    with pytest.raises(ValueError, match="lambda"):
        sc.lambda_ = 0
    assert sc.lambda_ == pytest.approx(0.2)
    with pytest.raises(ValueError, match="behind the camera at the desired pose"):
        sc.desired_cMo = invjac.pose([0, 0, -3], [0, 0, 0])
    np.testing.assert_array_equal(sc.desired_cMo[:3, 3], [0, 0, 3])
    sc.initial_displacement = invjac.pose([0, 0.02, 0], [0, 0, 0])
    sc.max_iterations = 50
    sc.seed = 7
    sc.name = "edited"
    assert (sc.initial_displacement[1, 3], sc.max_iterations, sc.seed, sc.name) == (0.02, 50, 7, "edited")
    sc.camera = invjac.Camera(fx=400, fy=400)
    assert sc.camera.fx == 400
    sc.target = invjac.PlanarTarget.builtin(0.5, 0.5)
    assert sc.target.width_m == 0.5
    assert invjac.run_servo(sc, "ibvs-current", cache=None).converged


def test_run_servo_takes_one_law_and_says_so():
    with pytest.raises(ValueError) as e:
        invjac.run_servo(invjac.Scenario(SMALL), "all", cache=None)
    message = str(e.value)
    assert "unknown servo method 'all'" in message
    for m in invjac.servo_methods():
        assert m in message
    assert ", all)" not in message  # not offered: it is not a law
