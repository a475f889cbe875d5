"""Type stubs of the extension module (units: metres, radians, seconds, tesla).

A configuration is an ``(n, 3)`` array of arc parameters ``(s, kappa, phi)`` per section in
(m, 1/m, rad); a batch is ``(N, n, 3)``. Poses are ``(4, 4)`` homogeneous matrices in the world
frame; a batch is ``(N, 4, 4)``. Array arguments accept any real dtype and layout, and nested
sequences; complex, boolean and string arrays raise ``TypeError``.
"""

from __future__ import annotations

from os import PathLike
from typing import Any, Callable, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]
Settings = Optional[Mapping[str, Any]]
Method = Literal["dls", "pose-error", "min-curvature", "min-step"]
Space = Literal["tendon", "arc"]

__version__: str

class Error(ValueError):
    """Invalid input: the message names the field, the value and the rule it broke."""

class Robot:
    """A continuum robot: a chain of constant-curvature sections."""

    def __init__(self) -> None:
        """The default robot, the three-module origami arm."""
    @staticmethod
    def preset(name: str) -> Robot:
        """A robot of the dissertation by name (see ``preset_names``)."""
    @staticmethod
    def preset_names() -> List[str]: ...
    @staticmethod
    def from_json(text: str) -> Robot: ...
    @staticmethod
    def from_toml(text: str) -> Robot: ...
    @staticmethod
    def from_file(path: Union[str, PathLike[str]]) -> Robot: ...
    def to_json(self) -> str: ...
    def to_toml(self) -> str: ...
    @property
    def name(self) -> Optional[str]: ...
    @property
    def section_count(self) -> int: ...
    @property
    def dof(self) -> int:
        """Degrees of freedom, 3 per section."""
    @property
    def base(self) -> Array:
        """World pose of the first section's base, (4, 4), m."""
    def with_base(self, pose: ArrayLike) -> Robot: ...
    def length_limits(self) -> List[Tuple[float, float]]:
        """Per section (length_min, length_max), m."""
    def straight(self) -> Array:
        """Every section straight at mid-length, (n, 3): the default IK start."""
    def sample(self, count: int, seed: int = 0) -> Array:
        """``count`` random in-limit configurations, (count, n, 3)."""
    def check_limits(self, config: ArrayLike) -> None:
        """Raises Error unless every configuration is finite and inside the limits."""
    def forward(self, config: ArrayLike) -> Array:
        """Tip pose(s): (4, 4) or (N, 4, 4), m."""
    def tip_plates(self, config: ArrayLike) -> Array:
        """Tip-plate frame of every section: (n, 4, 4) or (N, n, 4, 4)."""
    def backbone(self, config: ArrayLike, per_section: int = 20) -> Array:
        """Backbone points, (n (per_section + 1), 3) m, or with a batch axis."""
    def tendon_lengths(self, config: ArrayLike) -> Array:
        """Tendon lengths, (n, 3) or (N, n, 3), m."""
    def arcs_from_tendons(self, lengths: ArrayLike, check_limits: bool = True) -> Array:
        """Canonical arcs of the given tendon lengths (exact inverse), (n, 3) or (N, n, 3)."""
    def jacobian(
        self,
        config: ArrayLike,
        wrt: Literal["arc", "exponential", "tendon"] = "arc",
        taylor_degree: Optional[int] = None,
    ) -> Array:
        """Tip Jacobian(s), (6, 3n) or (N, 6, 3n): world-frame linear (m) and angular (rad)
        velocity per unit of each coordinate."""
    def export_urdf(self, links_per_section: int = 10) -> str: ...
    def urdf_joint_values(self, config: ArrayLike, links_per_section: int = 10) -> Dict[str, float]:
        """Joint values of the URDF approximation by joint name (rad, m)."""

class IkResult:
    """The outcome of one IK solve."""

    @property
    def status(self) -> Literal["converged", "iteration_limit", "infeasible", "stalled"]: ...
    @property
    def converged(self) -> bool: ...
    @property
    def config(self) -> Array:
        """Best configuration found (inside the limits), (n, 3) canonical arcs."""
    @property
    def tendon_lengths(self) -> Array: ...
    @property
    def position_error(self) -> float:
        """m."""
    @property
    def orientation_error(self) -> float:
        """rad (0 for position targets)."""
    @property
    def iterations(self) -> int: ...
    @property
    def restarts(self) -> int: ...
    @property
    def solve_time_us(self) -> float: ...

class IkBatchResult:
    """The outcomes of a batch of IK solves, with the target index first."""

    @property
    def status(self) -> List[str]: ...
    @property
    def converged(self) -> List[bool]: ...
    @property
    def config(self) -> Array:
        """(N, n, 3)."""
    @property
    def tendon_lengths(self) -> Array: ...
    @property
    def position_error(self) -> Array: ...
    @property
    def orientation_error(self) -> Array: ...
    @property
    def iterations(self) -> List[int]: ...
    @property
    def restarts(self) -> List[int]: ...
    @property
    def solve_time_us(self) -> Array: ...
    @property
    def jerkiness(self) -> Optional[float]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> IkResult: ...

def ik(
    robot: Robot,
    target: ArrayLike,
    *,
    method: Method = "dls",
    initial: Optional[ArrayLike] = None,
    previous: Optional[ArrayLike] = None,
    settings: Settings = None,
    space: Optional[Space] = None,
    threads: int = 1,
) -> Union[IkResult, IkBatchResult]:
    """IK of a (4, 4) pose or (3,) position (an IkResult), or of a batch (N, 4, 4) / (N, 3)
    of independent targets (an IkBatchResult)."""
def ik_trajectory(
    robot: Robot,
    targets: ArrayLike,
    *,
    method: Method = "min-step",
    initial: Optional[ArrayLike] = None,
    settings: Settings = None,
    space: Optional[Space] = None,
) -> IkBatchResult: ...
def grow(robot: Robot, path: ArrayLike, settings: Settings = None) -> Dict[str, Any]:
    """Grow-to-shape plan along (m, 3) path segments (S, K, Phi)."""
def gait(
    robot: Robot,
    kind: Literal["serpentine", "sidewinding"] = "serpentine",
    params: Settings = None,
    modules: int = 4,
    duration: float = 2.0,
    rate_hz: float = 50.0,
) -> Dict[str, Array]: ...
def wrap(
    robot: Robot,
    object: Mapping[str, Any],
    mode: Literal["planar", "spatial"] = "planar",
    wraps: Optional[int] = None,
    settings: Settings = None,
    seed: int = 0,
) -> List[Dict[str, Any]]: ...

class ShapeClassifier:
    @staticmethod
    def train(
        robot: Robot,
        counts: Tuple[int, int, int] = (10, 10, 6),
        mode: Literal["planar", "spatial"] = "planar",
        dataset: Settings = None,
        c: float = 1.0,
        seed: int = 1,
    ) -> ShapeClassifier: ...
    def predict(
        self, robot: Robot, object: Mapping[str, Any], wraps: Optional[int] = None, seed: int = 0
    ) -> Dict[str, Any]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> ShapeClassifier: ...

def magnet_field(
    points: ArrayLike, magnet: Settings = None, dipole: bool = False
) -> Array:
    """Flux density (T) at points (m) in the magnet frame, (3,) or (N, 3)."""
def generate_dataset(settings: Settings = None) -> Dataset: ...

class Dataset:
    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Dataset: ...
    def save(self, path: Union[str, PathLike[str]]) -> None: ...
    def every_nth(self, n: int) -> Dataset: ...
    def columns(self) -> Dict[str, Array]: ...
    def labels(self) -> Array:
        """(N, 3) arcs."""
    def __len__(self) -> int: ...

class ShapeModel:
    @staticmethod
    def train_knn(
        data: Dataset, features: Literal["encoder", "magnet", "both"] = "both", settings: Settings = None
    ) -> ShapeModel: ...
    @staticmethod
    def train_mlp(
        data: Dataset, features: Literal["encoder", "magnet", "both"] = "both", settings: Settings = None
    ) -> ShapeModel: ...
    @property
    def kind(self) -> Literal["knn", "mlp"]: ...
    @property
    def report(self) -> Optional[Dict[str, Any]]: ...
    def predict(self, data: Dataset) -> Array: ...
    def evaluate(self, data: Dataset) -> Dict[str, float]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> ShapeModel: ...

class ElasticRobot:
    """A robot with mechanical parameters (stiffness, mass, tendon routes), SI units."""

    @staticmethod
    def preset(name: str) -> ElasticRobot: ...
    @staticmethod
    def preset_names() -> List[str]: ...
    @staticmethod
    def from_json(text: str) -> ElasticRobot: ...
    def to_json(self) -> str: ...
    @property
    def section_count(self) -> int: ...
    @property
    def tendon_count(self) -> int: ...
    @property
    def length(self) -> float:
        """Reference backbone length, m."""
    @property
    def mass(self) -> float:
        """kg."""

class StaticsResult:
    """An equilibrium (or the best iterate): world frame, m, N, N m."""

    @property
    def status(self) -> Literal["converged", "iteration_limit", "stalled", "non_finite"]: ...
    @property
    def converged(self) -> bool: ...
    @property
    def model(self) -> Literal["cosserat", "arc"]: ...
    @property
    def residual(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def solve_time_us(self) -> float: ...
    @property
    def tip(self) -> Array:
        """(4, 4) tool frame."""
    @property
    def tip_plates(self) -> Array: ...
    @property
    def tendon_lengths(self) -> List[float]: ...
    @property
    def config(self) -> Array:
        """(n, 3) arcs (s, kappa, phi)."""
    def backbone(self, per_section: int = 20) -> Array: ...
    def compliance(self) -> Array:
        """(6, 6) tip twist per unit tip wrench (Cosserat model)."""
    @property
    def twist(self) -> Optional[List[float]]: ...

def statics(
    robot: ElasticRobot,
    loads: Mapping[str, Any],
    model: Literal["cosserat", "arc"] = "cosserat",
    settings: Settings = None,
    warm: Optional[StaticsResult] = None,
) -> StaticsResult:
    """Equilibrium under a load case {"tensions": [N..], "gravity": [m/s^2..],
    "wrenches": [{"location": {"at": "tip"}, "force": [..], "moment": [..]}], "masses": [..]}."""

class InverseStaticsResult:
    """Tensions for a target tip pose (the best iterate): N, m, rad, world frame."""

    @property
    def status(self) -> Literal["converged", "iteration_limit", "infeasible", "stalled"]: ...
    @property
    def converged(self) -> bool: ...
    @property
    def tensions(self) -> List[float]:
        """N, in the robot's tendon order."""
    @property
    def tip(self) -> Array:
        """(4, 4) tool frame at those tensions."""
    @property
    def position_error(self) -> float:
        """m."""
    @property
    def orientation_error(self) -> float:
        """rad (0 for a position target)."""
    @property
    def tendon_lengths(self) -> List[float]:
        """m."""
    @property
    def config(self) -> Array:
        """(n, 3) arcs (s, kappa, phi), actual lengths."""
    @property
    def iterations(self) -> int: ...
    @property
    def forward_solves(self) -> int: ...
    @property
    def solve_time_us(self) -> float: ...

def statics_inverse(
    robot: ElasticRobot,
    target: ArrayLike,
    loads: Optional[Mapping[str, Any]] = None,
    model: Literal["cosserat", "arc"] = "cosserat",
    settings: Settings = None,
) -> InverseStaticsResult:
    """Tensions (>= 0) that put the tool frame at ``target`` ((4, 4) pose or (3,) position, m)
    under ``loads`` (a load case dict; its tensions are the start). Settings: max_iterations,
    position_tolerance (m), orientation_tolerance (rad), cosserat, arc."""

def locomote(
    kind: Literal["serpentine", "sidewinding"] = "serpentine",
    params: Settings = None,
    settings: Settings = None,
    body: Settings = None,
) -> Dict[str, Any]:
    """The OriSnake on the ground: t (k,) s, com (k, 2) m, heading (k,) rad, speed m/s, ..."""

# ---- calibration (cc_sensing::calibrate) ---------------------------------------------------

Group = Literal[
    "base_position", "base_tilt", "marker", "hole_angle", "radius", "bending",
    "tendon_compliance", "axial_compliance", "gain", "offset", "backlash",
]

class Recording:
    """Actuator commands and measured tip positions in recording order (m, s)."""

    def __init__(
        self,
        commands: ArrayLike,
        tips: ArrayLike,
        labels: Optional[Sequence[str]] = None,
        timestamps: Optional[ArrayLike] = None,
        channels: Optional[Sequence[str]] = None,
    ) -> None:
        """``commands`` (N, m) actuator commands in m (positive pulls), ``tips`` (N, 3) measured
        tip positions in m, optional pattern ``labels`` (N), ``timestamps`` (N, s,
        non-decreasing; default 0, 1, ...) and column names ``channels`` (m; default
        ``actuator_<k>_m``). Non-finite values, mismatched shapes and empty arrays raise
        ``Error``."""
    @staticmethod
    def read(path: Union[str, PathLike], format: Literal["auto", "ftdcr", "generic"] = "auto") -> Recording:
        """Reads an ftdcr file (mm, converted to m) or the generic CSV (m); rows sorted by time."""
    def save(self, path: Union[str, PathLike]) -> None:
        """Writes the generic CSV (m), read back exactly by ``Recording.read``."""
    def select(self, indices: Sequence[int]) -> Recording: ...
    def filter(self, keep: Callable[[str], bool]) -> Recording:
        """The samples whose pattern label ``keep`` accepts."""
    @property
    def commands(self) -> Array:
        """(N, m) commands, m."""
    @property
    def tips(self) -> Array:
        """(N, 3) measured tips, m."""
    @property
    def timestamps(self) -> Array:
        """(N,) s."""
    @property
    def labels(self) -> List[str]: ...
    @property
    def channels(self) -> List[str]: ...
    @property
    def orientations(self) -> Optional[Array]:
        """(N, 4) unit quaternions (w, x, y, z) where the file has them."""
    def __len__(self) -> int: ...

def nominal_robot(lengths: Sequence[float], tendon_distance: float, marker: float = 0.0) -> Robot:
    """Fixed-length sections (m, base first), three tendons each routed from the base
    ``tendon_distance`` (m) from the backbone, the marker ``marker`` (m) beyond the tip
    (``cctk calibrate --lengths``)."""

class CalibrationModel:
    """The calibration model of ``cc_sensing::calibrate`` (``Model`` in Rust) and its parameters."""

    def __init__(self, robot: Robot, pulls: Optional[Recording] = None) -> None:
        """The model of ``robot``; with ``pulls`` (single-tendon pulls) the servo wiring and
        hole angles are derived from them first (``cctk calibrate --pulls``)."""
    @property
    def wiring(self) -> Optional[Dict[str, Any]]: ...
    @property
    def sections(self) -> int: ...
    @property
    def channels(self) -> List[str]:
        """Data channel of each actuator (empty: columns in actuator order)."""
    @property
    def parameters(self) -> List[Tuple[str, float]]:
        """Every parameter by name, SI (m, rad, m², dimensionless)."""
    def parameter(self, group: Group, index: int = 0) -> float: ...
    def with_parameter(self, group: Group, index: int, value: float) -> CalibrationModel: ...
    def with_base_at(self, tip: ArrayLike) -> CalibrationModel:
        """The base placed so that the straight robot's tip is at ``tip`` (m)."""
    def predict(self, recording: Recording) -> Array:
        """(N, 3) predicted tips, m, the recording's frame."""
    def evaluate(self, recording: Recording) -> Dict[str, Any]:
        """``rmse_m``, ``rmse_aligned_m``, ``max_m``, ``max_aligned_m``, ``mean_offset_m``,
        ``samples``, ``per_pattern``, ``per_family`` (m)."""
    def solve_commands(self, target: ArrayLike, pretension: float = 5e-5) -> Dict[str, Any]:
        """Motor commands (m, actuator order) that put the tip at ``target`` (3,) m: ``status``,
        ``commands``, ``channels``, ``tensions``, ``tip``, ``position_error`` (m), ``iterations``."""
    def shapes(self, recording: Recording) -> Tuple[Array, Array]:
        """Exponential coordinates (N, n, 3) (m, rad, rad) and tensions (N, 3n)."""
    def robot(self) -> Robot:
        """The robot description of this model (geometry and an ``actuation`` block)."""

class CalibrationResult:
    """How the fit ended, its residuals (m), the parameters with uncertainties, the calibrated model."""

    @property
    def status(self) -> Literal["converged", "iteration_limit", "no_progress"]: ...
    @property
    def iterations(self) -> int: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def fit_time_s(self) -> float: ...
    @property
    def train_rmse_m(self) -> float: ...
    @property
    def train_rmse_aligned_m(self) -> float: ...
    @property
    def validation_rmse_m(self) -> Optional[float]: ...
    @property
    def validation_rmse_aligned_m(self) -> Optional[float]: ...
    @property
    def train(self) -> Dict[str, Any]: ...
    @property
    def validation(self) -> Optional[Dict[str, Any]]: ...
    @property
    def per_pattern(self) -> Dict[str, Dict[str, Any]]: ...
    @property
    def parameters(self) -> List[Dict[str, Any]]:
        """``name``, ``group``, ``value`` (SI), ``sd_gauss_newton``, ``sd_cluster``, ``fixed``."""
    @property
    def correlations(self) -> List[Dict[str, Any]]:
        """The ten strongest: ``a``, ``b``, ``value``."""
    @property
    def condition_number(self) -> float: ...
    @property
    def settings(self) -> Dict[str, Any]: ...
    @property
    def model(self) -> CalibrationModel: ...
    @property
    def robot(self) -> Robot:
        """The calibrated robot description (the file ``cctk calibrate -o`` writes)."""

def calibrate(
    model: CalibrationModel,
    train: Recording,
    settings: Settings = None,
    validation: Optional[Recording] = None,
) -> CalibrationResult:
    """Levenberg–Marquardt fit without the GIL. ``settings``: ``fixed`` (groups, default
    ``["marker", "gain"]``), ``shared_backlash``, ``loss`` (``{"kind": "linear"}`` or
    ``{"kind": "cauchy", "scale": m}``), ``max_iterations``, ``tolerance``,
    ``base_from_first_sample``."""

# ---- workspace (cc_kinematics::workspace) --------------------------------------------------

DIRECTION_BINS: int

class Workspace:
    """The sampled workspace: tip point cloud, bounds, voxels, volume (world frame, m)."""

    @property
    def settings(self) -> Dict[str, Any]: ...
    @property
    def points(self) -> Array:
        """(N, 3) tip positions, m."""
    @property
    def directions(self) -> npt.NDArray[np.uint8]:
        """(N,) approach-direction cell of each sample, below ``DIRECTION_BINS``."""
    @property
    def bounds(self) -> Tuple[Array, Array]:
        """(min, max), (3,) each, m."""
    @property
    def volume(self) -> float:
        """Occupied volume, m³ (voxel count × edge³)."""
    @property
    def voxel_edge(self) -> float: ...
    @property
    def voxels(self) -> Dict[str, npt.NDArray[Any]]:
        """``index`` (V, 3) int64, ``center`` (V, 3) m, ``count`` (V,) int64, ``dexterity`` (V,)."""
    def voxel_at(self, point: ArrayLike) -> Optional[Dict[str, Any]]: ...
    def cross_section(self, point: Optional[ArrayLike] = None, normal: Optional[ArrayLike] = None) -> Dict[str, npt.NDArray[Any]]:
        """Voxels the plane cuts (default ``y = 0``): ``axes`` (2, 3), ``coords`` (K, 2) m, and
        ``index``, ``center``, ``count``, ``dexterity``."""
    def __len__(self) -> int: ...

def workspace(robot: Robot, settings: Settings = None, threads: int = 0) -> Workspace:
    """Samples the workspace without the GIL. ``settings``: ``samples`` (100000), ``sampling``
    (``"arc"``, ``"tendon"``, ``"grid"``), ``seed`` (1), ``voxel`` (edge, m, 0.01). The result
    does not depend on ``threads`` (0: one per core)."""
