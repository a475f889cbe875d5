"""Type stubs of the extension module (units: metres, radians, seconds, tesla).

A configuration is an ``(n, 3)`` array of arc parameters ``(s, kappa, phi)`` per section in
(m, 1/m, rad); a batch is ``(N, n, 3)``. Poses are ``(4, 4)`` homogeneous matrices in the world
frame; a batch is ``(N, 4, 4)``. Array arguments accept any real dtype and layout, and nested
sequences; complex, boolean and string arrays raise ``TypeError``.
"""

from __future__ import annotations

from os import PathLike
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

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

def locomote(
    kind: Literal["serpentine", "sidewinding"] = "serpentine",
    params: Settings = None,
    settings: Settings = None,
    body: Settings = None,
) -> Dict[str, Any]:
    """The OriSnake on the ground: t (k,) s, com (k, 2) m, heading (k,) rad, speed m/s, ..."""
