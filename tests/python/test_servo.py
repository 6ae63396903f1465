"""Scenarios and the servo loop from Python: the same trajectories as invjac-servo."""
import csv
import json

import numpy as np
import pytest

import invjac
from conftest import run_app


def test_paper_scenario_same_trajectory_as_invjac_servo(tmp_path):
    p = run_app("invjac-servo", "--scenario", "paper-rot50", "--method", "ibvs-mean", "--out", tmp_path, "--no-cache",
                "--quiet")
    assert p.returncode == 0, p.stderr
    with open(tmp_path / "ibvs-mean" / "trajectory.csv") as fh:
        rows = list(csv.DictReader(fh))
    r = invjac.run_servo("paper-rot50", "ibvs-mean", cache=None)
    assert r.method == "ibvs-mean" and r.converged and r.stop_reason == "converged"
    K = len(rows)
    assert r.iteration.shape == (K,) and r.corners.shape == (K, 4, 2) and r.twist.shape == (K, 6)
    np.testing.assert_allclose(r.translation_error_m, [float(x["translation_error_m"]) for x in rows], rtol=1e-12)
    np.testing.assert_allclose(r.corners[:, 2, 1], [float(x["v2"]) for x in rows], rtol=1e-12)
    np.testing.assert_allclose(r.twist[:, 5], [float(x["wz"]) for x in rows], rtol=1e-12, atol=1e-15)
    summary = json.loads((tmp_path / "summary.json").read_text())["methods"]["ibvs-mean"]
    assert r.summary["iterations"] == summary["iterations"] == r.iterations
    assert r.translation_error_m[-1] < 0.01


def test_scenario_file(tmp_path):
    path = tmp_path / "small.json"
    path.write_text(json.dumps({
        "initial_displacement": {"translation_m": [0.05, 0, 0], "rotation_thetau_deg": [0, 0, 10]},
        "max_iterations": 200,
    }))
    sc = invjac.load_scenario(str(path))
    assert sc.name and sc.max_iterations == 200 and sc.lambda_ == pytest.approx(0.2)
    np.testing.assert_allclose(invjac.thetau(sc.initial_displacement), [0, 0, np.radians(10)], atol=1e-12)
    r = invjac.run_servo(sc, "ibvs-current", cache=None, max_iterations=150)
    assert r.converged and r.iterations <= 150


def test_learned_law_with_views(tmp_path):
    sc = invjac.load_scenario("paper-rot50")
    r = invjac.run_servo(sc, "jplus-points", cache=str(tmp_path), max_iterations=3, keep_views=True)
    assert r.iterations == 3 and r.stop_reason == "max_iterations"
    # One view per pose (row of the trajectory), the final one included, the target in it.
    assert len(r.views) == len(r.corners) == 4
    assert r.views[0].shape == (480, 640) and r.views[0].dtype == np.uint8
    c = r.corners[0].mean(axis=0).round().astype(int)
    assert r.views[0][c[1], c[0]] != 128 or r.views[0].std() > 10
    assert r.summary["learn_ms"] > 0


def test_bad_scenarios(tmp_path):
    with pytest.raises(OSError):
        invjac.load_scenario(str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_text('{"lambda": -1}')
    with pytest.raises(ValueError, match="lambda"):
        invjac.load_scenario(str(bad))
    unknown = tmp_path / "unknown.json"
    unknown.write_text('{"camera": {"fz": 1}}')
    with pytest.raises(ValueError, match="fz"):
        invjac.load_scenario(str(unknown))
    with pytest.raises(ValueError, match="method"):
        invjac.run_servo("paper-rot50", "no-such-law", cache=None)
    with pytest.raises(ValueError, match="max_iterations"):
        invjac.run_servo("paper-rot50", "ibvs-mean", cache=None, max_iterations=0)
