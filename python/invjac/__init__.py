"""invjac: learned inverse Jacobians for tracking and visual servoing.

Images are NumPy uint8 arrays (H x W gray, or H x W x 3 BGR), corners 4 x 2
arrays in the order top-left, top-right, bottom-right, bottom-left, poses
4 x 4 rigid transforms (cMo: the target in the camera frame, metres).
Bad arguments raise ValueError, files that cannot be read or written
OSError, with the C++ library's messages.
"""
import warnings
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ._invjac import (  # noqa: F401  (re-exported)
    CalibratedCamera,
    Camera,
    FrameSource,
    PlanarTarget,
    Renderer,
    Scenario,
    Tracker,
    TrackResult,
    __version__,
    load_camera,
    load_scenario,
    paper_scenarios,
    pose,
    project_corners,
    read_track,
    render,
    servo_methods,
    thetau,
)
from . import _invjac

__all__ = [
    "CalibratedCamera", "Camera", "FrameSource", "LearnResult", "PlanarTarget", "Renderer", "Scenario", "ServoResult", "Tracker",
    "TrackResult", "learn_inverse_jacobian", "load_camera", "load_scenario", "paper_scenarios", "pose", "project_corners",
    "read_track", "render", "run_servo", "servo_methods", "thetau",
]


@dataclass(frozen=True)
class LearnResult:
    """J (n x m) with J @ (f(theta) - x0) ~ theta - theta0, and the learning diagnostics."""
    J: np.ndarray
    x0: np.ndarray
    singular_values: np.ndarray  # of dX, descending
    rank: int
    rank_tolerance: float
    ridge: float
    train_residual: float  # RMS |J dx - dtheta| on the learning set
    heldout_residual: Optional[float]  # same on fresh perturbations (None when heldout_samples=0)
    condition_number: float
    dTheta: Optional[np.ndarray] = None  # with keep_samples=True
    dX: Optional[np.ndarray] = None


def learn_inverse_jacobian(f, theta0, half_ranges, samples, seed=1, heldout_samples=0, ridge=0.0,
                           relative_ridge=0.0, rank_tolerance=-1.0, solver="svd", threads=1,
                           keep_samples=False, progress=False):
    """Learns J⊕ of f around theta0 from `samples` perturbations uniform in +-half_ranges.

    f maps a float64 vector theta (n,) to a feature vector (m,); theta0 (n,)
    is the reference and half_ranges (n,) the perturbations' half-widths, in
    theta's units. seed: of the perturbations; heldout_samples: fresh
    perturbations for heldout_residual (0: none); ridge: absolute Tikhonov
    term; relative_ridge: relative to the mean diagonal of dX dX^T;
    rank_tolerance: singular values of dX below it are dropped (-1: the
    library's default, relative to the largest); solver: 'svd' or 'gram';
    keep_samples: return dTheta and dX; progress: a progress line on stderr.
    Returns a LearnResult. When the features do not change (dX has rank 0:
    f ignores theta or the ranges are too small) J is zero and a
    RuntimeWarning says so.

    The library
    runs with the GIL released and takes it back for every call of f; with
    the default threads=1 f is called on this thread, one call at a time.
    threads > 1 (0: all cores) calls f from the library's worker threads,
    which only helps when f releases the GIL itself. An exception raised in
    f stops the learning and propagates unchanged.
    """
    if not callable(f):
        raise ValueError("f must be callable")
    d = _invjac._learn_inverse_jacobian(f, theta0, half_ranges, samples, seed=seed,
                                        heldout_samples=heldout_samples, ridge=ridge,
                                        relative_ridge=relative_ridge, rank_tolerance=rank_tolerance,
                                        solver=solver, threads=threads, keep_samples=keep_samples,
                                        progress=progress)
    result = LearnResult(**d)
    if result.rank == 0:
        warnings.warn("learn_inverse_jacobian: the features do not change over the perturbations (dX has rank 0): "
                      "f ignores theta or half_ranges are too small; J is zero", RuntimeWarning, stacklevel=2)
    return result


@dataclass(frozen=True)
class ServoResult:
    """One servo run: the summary (the fields of invjac-servo's summary.json) and the trajectory.

    Row k of the arrays is the pose at iteration k: errors, the target corners
    in pixels (K x 4 x 2) and the twist commanded there (K x 6, zero on the last row).
    """
    method: str
    summary: dict
    iteration: np.ndarray
    translation_error_m: np.ndarray
    rotation_error_deg: np.ndarray
    feature_error: np.ndarray
    corners: np.ndarray
    twist: np.ndarray
    views: list  # 8-bit views per iteration with keep_views=True

    @property
    def converged(self) -> bool:
        """True when the run met the convergence criterion (summary["converged"])."""
        return bool(self.summary["converged"])

    @property
    def stop_reason(self) -> str:
        """Why the run stopped (summary["stop_reason"]: converged, max_iterations, diverged, ...)."""
        return self.summary["stop_reason"]

    @property
    def iterations(self) -> int:
        """Iterations run (summary["iterations"])."""
        return int(self.summary["iterations"])


def run_servo(scenario, method, max_iterations=None, cache="default", threads=0, progress=False,
              keep_views=False):
    """Servos the scenario (a Scenario, a paper scenario name or a scenario JSON path) with one control law.

    method is one of servo_methods() (one law per call; invjac-servo's "all"
    is `{m: run_servo(sc, m) for m in servo_methods()}`). max_iterations:
    the iteration limit (None: the scenario's); cache: "default" uses
    invjac-servo's cache of learned matrices (~/.cache/invjac), None learns
    every time, any other string is a cache directory; threads: learning
    threads (0: all cores); progress: learning progress on stderr;
    keep_views: keep the 8-bit view of every iteration (ServoResult.views).
    Returns a ServoResult; a run stopped by Ctrl-C raises KeyboardInterrupt.
    """
    if isinstance(scenario, str):
        scenario = load_scenario(scenario)
    return ServoResult(**_invjac._run_servo(scenario, method, max_iterations=max_iterations, cache=cache,
                                            threads=threads, progress=progress, keep_views=keep_views))
