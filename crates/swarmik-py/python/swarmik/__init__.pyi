"""Type stubs of the swarmik Python package (the compiled module swarmik._swarmik)."""

from os import PathLike
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str
QUATERNION_NORM_TOLERANCE: float
"""Largest accepted deviation of a quaternion's norm from 1."""

Pose = Union[ArrayLike, Tuple[ArrayLike, ArrayLike]]
"""A 4x4 matrix ((n_ee, 4, 4) for several end-effectors), or (position (3,), quaternion (4,)
x, y, z, w); lengths in the robot's unit. Batches add a leading axis N."""

class SwarmikError(ValueError):
    """Base class of every swarmik error."""

class InvalidRobotError(SwarmikError):
    """Unknown robot name, unreadable or malformed robot file / URDF, inconsistent model."""

class InvalidJointsError(SwarmikError):
    """Joint vector of the wrong length, NaN / infinite values, or outside the limits."""

class InvalidTargetError(SwarmikError):
    """Malformed target: wrong shape, NaN, non-orthonormal rotation, non-unit quaternion."""

class InvalidConfigError(SwarmikError):
    """Unknown or out-of-range solver setting."""

class Robot:
    """A robot: joints with limits, one or more end-effectors, a length unit. Immutable,
    thread-safe, picklable."""

    @staticmethod
    def builtin(name: str) -> "Robot":
        """A built-in robot (see builtin_robots())."""
    @staticmethod
    def from_file(path: Union[str, PathLike]) -> "Robot":
        """A robot file (TOML, docs/robot-files.md)."""
    @staticmethod
    def from_toml(text: str) -> "Robot":
        """A robot from the text of a robot file."""
    @staticmethod
    def from_urdf(path: Union[str, PathLike], base: str, tips: Union[str, Sequence[str]]) -> "Robot":
        """The chain of a URDF from link `base` to link(s) `tips` (several tips: a tree)."""
    @staticmethod
    def from_urdf_string(text: str, base: str, tips: Union[str, Sequence[str]]) -> "Robot":
        """As from_urdf, from the URDF text."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def dof(self) -> int:
        """Number of joints."""
    @property
    def joint_names(self) -> List[str]:
        """Joint names in the flat joint order."""
    @property
    def joint_kinds(self) -> List[str]:
        """"revolute" or "prismatic" per joint."""
    @property
    def limits(self) -> NDArray[np.float64]:
        """(dof, 2): [lower, upper] per joint."""
    @property
    def middle(self) -> NDArray[np.float64]:
        """(dof,): the middle of the limits."""
    @property
    def unit(self) -> str:
        """Length unit of positions and prismatic joints: "mm" or "m"."""
    @property
    def end_effectors(self) -> List[str]:
        """End-effector names (pose order for trees)."""
    @property
    def n_ee(self) -> int:
        """Number of end-effectors."""
    @property
    def source_text(self) -> str:
        """The robot file / URDF text (empty for built-ins)."""
    def within_limits(self, q: ArrayLike) -> bool: ...
    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """FK of q (dof,): (4, 4), or (n_ee, 4, 4) with several end-effectors."""
    def fk_batch(self, Q: ArrayLike) -> NDArray[np.float64]:
        """FK of Q (N, dof): (N, 4, 4) or (N, n_ee, 4, 4); parallel, same bits as fk."""
    def jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Geometric Jacobian (6 n_ee, dof): per end-effector linear rows, then angular rows,
        in the base frame."""
    def __eq__(self, other: object) -> bool: ...

class Solution:
    """The result of one solve."""

    @property
    def q(self) -> NDArray[np.float64]:
        """(dof,) joints found (best effort when success is False)."""
    @property
    def success(self) -> bool:
        """Within both tolerances at every end-effector, inside the limits (by FK)."""
    @property
    def position_error(self) -> NDArray[np.float64]:
        """(n_ee,) in the robot's unit."""
    @property
    def orientation_error(self) -> NDArray[np.float64]:
        """(n_ee,) in radians."""
    @property
    def time_us(self) -> float:
        """Solve time in microseconds (measured in Rust)."""
    @property
    def iterations(self) -> int: ...
    @property
    def refine_iterations(self) -> int: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def stop(self) -> str: ...
    @property
    def algorithm(self) -> str: ...
    @property
    def seed(self) -> int: ...

class BatchResult:
    """Results of Solver.solve_batch, one row per target."""

    q: NDArray[np.float64]
    """(N, dof)"""
    success: NDArray[np.bool_]
    """(N,)"""
    position_error: NDArray[np.float64]
    """(N, n_ee), robot unit"""
    orientation_error: NDArray[np.float64]
    """(N, n_ee), rad"""
    time_us: NDArray[np.float64]
    """(N,)"""
    seeds: NDArray[np.uint64]
    """(N,) the seed of each target"""
    stop: List[str]
    def __len__(self) -> int: ...

class Track:
    """A trajectory solved by Solver.track."""

    q: NDArray[np.float64]
    success: NDArray[np.bool_]
    continuous: NDArray[np.bool_]
    step: NDArray[np.float64]
    position_error: NDArray[np.float64]
    orientation_error: NDArray[np.float64]
    discontinuities: List[int]

class Solver:
    """An IK solver (algorithm and settings, checked once). Picklable."""

    def __init__(
        self,
        algorithm: Optional[str] = None,
        *,
        timeout_ms: Optional[float] = None,
        tolerances: Optional[Tuple[float, float]] = None,
        swarm_size: Optional[int] = None,
        iterations: Optional[int] = None,
        near: Optional[Sequence[float]] = None,
        config: Optional[Dict[str, object]] = None,
    ) -> None:
        """algorithm: "hybrid" (default), "lm", or a swarm preset ("spso", "pso1".."pso13",
        "mupso", ...; see algorithms()). tolerances: (metres, radians), default (1e-6, 1e-6).
        config: any other setting as a nested dict of the TOML configuration's keys."""
    @staticmethod
    def from_toml(text: str) -> "Solver": ...
    def to_toml(self) -> str: ...
    @property
    def algorithm(self) -> str: ...
    @property
    def tolerances(self) -> Tuple[float, float]: ...
    @property
    def timeout_ms(self) -> Optional[float]: ...
    def solve(self, robot: Robot, pose: Pose, *, seed: int = 1, position_only: bool = False) -> Solution: ...
    def solve_batch(
        self,
        robot: Robot,
        poses: Pose,
        *,
        seed: int = 1,
        position_only: bool = False,
        first_index: int = 0,
        threads: Optional[int] = None,
        progress: Optional[Callable[[int, int], object]] = None,
    ) -> BatchResult:
        """Solves N targets on all cores without the GIL; target i uses seed
        batch_seed(seed, first_index + i), as the CLI's `solve --targets` line
        first_index + i + 1: identical answers for any thread count or split."""
    def solutions(
        self,
        robot: Robot,
        pose: Pose,
        k: Union[int, str, None] = None,
        *,
        seed: int = 1,
        position_only: bool = False,
    ) -> NDArray[np.float64]:
        """Distinct solutions (K, dof); k a number or "all" (default)."""
    def track(
        self,
        robot: Robot,
        poses: Pose,
        *,
        start: Optional[ArrayLike] = None,
        max_step: float = 0.2,
        seed: int = 1,
        position_only: bool = False,
    ) -> Track: ...

def ik(robot: Robot, pose: Pose, *, seed: int = 1, position_only: bool = False) -> Solution:
    """Solves one target with the default solver (hybrid, tolerances 1e-6 m, 1e-6 rad)."""

def batch_seed(seed: int, index: int) -> int:
    """The seed of batch item `index` under `seed` (CLI --targets line index + 1)."""

def algorithms() -> List[str]:
    """Every valid algorithm name."""

def builtin_robots() -> List[str]:
    """Names of the built-in robots."""

def run_experiment(
    name: str,
    out: Union[str, PathLike],
    *,
    runs: Optional[int] = None,
    iterations: Optional[int] = None,
    robots: Optional[Sequence[str]] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    plots: bool = True,
) -> Dict[str, object]:
    """Runs one of the paper's experiments ("sweep-c", "sweep-w", "adaptive", "mutation",
    "identify", "paper") into folder `out` (resumable), then writes its tables and plots, as
    `swarmik experiment NAME --out OUT`. Returns total, already_done, executed, remaining,
    tables (path of tables.md), warnings."""
