"""swarmik: robot inverse kinematics with particle swarms and Levenberg-Marquardt.

    import numpy as np, swarmik
    robot = swarmik.Robot.builtin("articulated6_big")
    T = robot.fk(robot.middle + 0.1)
    sol = swarmik.ik(robot, T, seed=0)
    print(sol.success, sol.q, sol.position_error)

Poses are 4x4 homogeneous matrices (lengths in ``robot.unit``), shape (n_ee, 4, 4) for robots
with several end-effectors, or tuples ``(position, quaternion)`` with the quaternion in
x, y, z, w order (SciPy's ``Rotation.as_quat()``). Joint values are radians for revolute
joints and the robot's unit for prismatic ones, in ``robot.joint_names`` order.
"""

from ._swarmik import (  # noqa: F401
    QUATERNION_NORM_TOLERANCE,
    BatchResult,
    InvalidConfigError,
    InvalidJointsError,
    InvalidRobotError,
    InvalidTargetError,
    Robot,
    Solution,
    Solver,
    SwarmikError,
    Track,
    __version__,
    algorithms,
    batch_seed,
    builtin_robots,
    ik,
    run_experiment,
)

__all__ = [
    "QUATERNION_NORM_TOLERANCE",
    "BatchResult",
    "InvalidConfigError",
    "InvalidJointsError",
    "InvalidRobotError",
    "InvalidTargetError",
    "Robot",
    "Solution",
    "Solver",
    "SwarmikError",
    "Track",
    "__version__",
    "algorithms",
    "batch_seed",
    "builtin_robots",
    "ik",
    "run_experiment",
]
