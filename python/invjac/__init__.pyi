# Type stubs of the package invjac (python/invjac/__init__.py); the compiled
# classes are in _invjac.pyi. tests/python/test_stubs.py checks both against
# the module.
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

from ._invjac import (
    CalibratedCamera as CalibratedCamera,
    Camera as Camera,
    FrameSource as FrameSource,
    PlanarTarget as PlanarTarget,
    Renderer as Renderer,
    Scenario as Scenario,
    Tracker as Tracker,
    TrackResult as TrackResult,
    __version__ as __version__,
    load_camera as load_camera,
    load_scenario as load_scenario,
    paper_scenarios as paper_scenarios,
    pose as pose,
    project_corners as project_corners,
    read_track as read_track,
    render as render,
    servo_methods as servo_methods,
    thetau as thetau,
)

__all__: List[str]

@dataclass(frozen=True)
class LearnResult:
    J: npt.NDArray[np.float64]
    x0: npt.NDArray[np.float64]
    singular_values: npt.NDArray[np.float64]
    rank: int
    rank_tolerance: float
    ridge: float
    train_residual: float
    heldout_residual: Optional[float]
    condition_number: float
    dTheta: Optional[npt.NDArray[np.float64]] = ...
    dX: Optional[npt.NDArray[np.float64]] = ...

def learn_inverse_jacobian(f: Callable[[npt.NDArray[np.float64]], npt.ArrayLike], theta0: npt.ArrayLike,
                           half_ranges: npt.ArrayLike, samples: int, seed: int = 1, heldout_samples: int = 0,
                           ridge: float = 0.0, relative_ridge: float = 0.0, rank_tolerance: float = -1.0,
                           solver: str = "svd", threads: int = 1, keep_samples: bool = False,
                           progress: bool = False) -> LearnResult: ...

@dataclass(frozen=True)
class ServoResult:
    method: str
    summary: Dict[str, Any]
    iteration: npt.NDArray[np.int32]
    translation_error_m: npt.NDArray[np.float64]
    rotation_error_deg: npt.NDArray[np.float64]
    feature_error: npt.NDArray[np.float64]
    corners: npt.NDArray[np.float64]
    twist: npt.NDArray[np.float64]
    views: List[npt.NDArray[np.uint8]]
    @property
    def converged(self) -> bool: ...
    @property
    def stop_reason(self) -> str: ...
    @property
    def iterations(self) -> int: ...

def run_servo(scenario: Union[Scenario, str], method: str, max_iterations: Optional[int] = None,
              cache: Optional[str] = "default", threads: int = 0, progress: bool = False,
              keep_views: bool = False) -> ServoResult: ...
