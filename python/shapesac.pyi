"""Type stubs for the shapesac Python module (see docs/python.md)."""
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Vec3 = Union[Sequence[float], npt.NDArray[np.floating]]
Points = Union[npt.NDArray[np.float32], npt.NDArray[np.float64], "Cloud"]

class Constraint:
    """A predicate on candidate models; compose with & (all), | (any) and ~ (not)."""
    def __and__(self, other: Constraint) -> Constraint: ...
    def __or__(self, other: Constraint) -> Constraint: ...
    def __invert__(self) -> Constraint: ...

def normal_within_deg(axis: Vec3, max_angle_deg: float) -> Constraint:
    """The plane's normal (a cylinder's axis, one of a cuboid's axes) within max_angle_deg of axis."""
def normal_perpendicular_deg(axis: Vec3, tolerance_deg: float) -> Constraint:
    """The normal (or cylinder axis) perpendicular to axis within tolerance_deg."""
def plane_height_range(axis: Vec3, min_height: float, max_height: float) -> Constraint:
    """Planes only: the plane min_height..max_height metres from the sensor along axis."""
def plane_distance_range(min_distance: float, max_distance: float) -> Constraint:
    """Planes only: |offset| in [min, max] metres."""
def radius_range(min_radius: float, max_radius: float) -> Constraint:
    """Cylinders only: radius in [min, max] metres."""
def min_inliers(count: int) -> Constraint:
    """At least count inliers (judged after scoring)."""
def min_inlier_share(share: float) -> Constraint:
    """At least this share (0-1) of the cloud's points as inliers."""

class FitResult:
    """What fit() returns; parameters of the other models are None."""
    model: str
    found: bool
    inliers: npt.NDArray[np.int64]
    stop_reason: str
    message: str
    iterations: int
    score: float
    time_ms: float
    dropped_non_finite: int
    engine: str
    refiner: str
    sigma: Optional[float]
    covariance: Optional[npt.NDArray[np.float64]]
    # plane
    normal: Optional[npt.NDArray[np.float64]]
    offset: Optional[float]
    # cylinder
    axis: Optional[npt.NDArray[np.float64]]
    axis_point: Optional[npt.NDArray[np.float64]]
    radius: Optional[float]
    extent: Optional[Tuple[float, float]]
    length: Optional[float]
    # cuboid
    center: Optional[npt.NDArray[np.float64]]
    rotation: Optional[npt.NDArray[np.float64]]
    size: Optional[npt.NDArray[np.float64]]
    faces_seen: Optional[int]
    def __bool__(self) -> bool: ...
    def to_dict(self) -> Dict[str, Any]:
        """The `shapesac fit --json` document's keys."""

def fit(
    points: Points,
    model: str = "plane",
    engine: str = "msac",
    threshold: float = 0.02,
    confidence: float = 0.99,
    max_iterations: int = 10000,
    seed: int = 1,
    constraint: Optional[Constraint] = None,
    threads: int = 1,
    time_budget_ms: Optional[float] = None,
    normals: Optional[npt.NDArray[np.floating]] = None,
    refiner: Optional[str] = None,
) -> FitResult:
    """Fit one plane, cylinder or cuboid by sample consensus (GIL released).

    engine: ransac, msac, mlesac, lmeds, prosac, magsac (threshold = largest noise sigma;
    result.sigma), rht (planes) or lsq (planes, cylinders; every point, no constraint).
    refiner (planes, the first five engines): None or "least_squares", "local_optimization", "none"."""

class PipelineResult:
    """A pipeline's result: the tool's JSON keys as attributes, and .to_dict()."""
    kind: str
    # TablePlane / TabletopObjects
    table: Optional[Dict[str, Any]]
    objects: List[Dict[str, Any]]
    regions: int
    inliers: Any  # index array (table, objects); a count (ground)
    object_points: List[npt.NDArray[np.int64]]
    unidentified: List[Dict[str, Any]]  # TabletopObjects: neither cuboid nor cylinder
    unidentified_points: List[npt.NDArray[np.int64]]
    message: str
    time_ms: float
    # GroundNormal
    normal: List[float]
    offset: Optional[float]
    inclination_deg: Optional[float]
    reference: str
    failed: bool
    method: str
    subcloud_points: int
    def to_dict(self) -> Dict[str, Any]: ...
    def __getattr__(self, name: str) -> Any: ...

CloudInput = Union["Cloud", npt.NDArray[np.floating], npt.NDArray[np.uint16]]

def table_plane(
    cloud: CloudInput,
    *,
    intrinsics: Optional[Sequence[float]] = None,
    depth_scale: float = 0.001,
    engine: str = "msac",
    threshold: float = 0.02,
    seed: int = 1,
    gravity: Optional[Vec3] = None,
    pitch_min_deg: float = 20.0,
    pitch_max_deg: float = 50.0,
    height_min: float = 0.3,
    height_max: float = 1.0,
) -> PipelineResult: ...
def tabletop_objects(
    cloud: CloudInput,
    *,
    intrinsics: Optional[Sequence[float]] = None,
    depth_scale: float = 0.001,
    engine: str = "msac",
    threshold: float = 0.02,
    seed: int = 1,
    gravity: Optional[Vec3] = None,
    pitch_min_deg: float = 20.0,
    pitch_max_deg: float = 50.0,
    height_min: float = 0.3,
    height_max: float = 1.0,
    object_height_max: float = 0.30,
    min_inlier_share: float = 0.80,
) -> PipelineResult: ...
def ground_normal(
    cloud: CloudInput,
    *,
    sphere_radius: float = 0.145,
    prev_normal: Optional[Vec3] = None,
    gravity: Optional[Vec3] = None,
    method: str = "ransac",
    filter: str = "geo",
    sub_cloud: str = "geo",
    subcloud_radius: float = 2.0,
    subcloud_height: float = 0.2,
    max_inclination_deg: float = 45.0,
    threshold: float = 0.01,
    seed: int = 1,
) -> PipelineResult: ...

class Cloud:
    """A cloud read from a file or simulated; fit() and the pipelines take it without a copy."""
    points: npt.NDArray[np.float32]
    normals: Optional[npt.NDArray[np.float32]]
    rgb: Optional[npt.NDArray[np.uint8]]
    label: Optional[npt.NDArray[Any]]
    intensity: Optional[npt.NDArray[np.float32]]
    curvature: Optional[npt.NDArray[np.float32]]
    width: int
    height: int
    pixels: Optional[npt.NDArray[np.int64]]
    depth: Optional[npt.NDArray[np.uint16]]
    intrinsics: Tuple[float, float, float, float]
    depth_scale: float
    path: str
    format: str
    dropped_non_finite: int
    truth: Optional[Dict[str, Any]]
    def __len__(self) -> int: ...

def read(path: str, *, intrinsics: Optional[Sequence[float]] = None, depth_scale: float = 0.001) -> Cloud:
    """Read a PCD, PLY, KITTI .bin or 16-bit PNG/PGM depth image."""
def simulate(*, kind: str = "tabletop", seed: int = 1, index: int = 0, count: int = 1) -> Cloud:
    """A simulated scene with its ground truth (Cloud.truth)."""
