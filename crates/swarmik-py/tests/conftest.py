import os
import pathlib
import shutil

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def random_joints(robot, n, seed):
    """n joint vectors drawn uniformly inside the limits."""
    lo, hi = robot.limits.T
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, robot.dof))


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """The `swarmik` binary: $SWARMIK_CLI, else target/release/swarmik, else on PATH."""
    cands = [os.environ.get("SWARMIK_CLI"), str(ROOT / "target" / "release" / "swarmik"), shutil.which("swarmik")]
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    pytest.skip("the swarmik CLI is not built (cargo build --release -p swarmik-cli, or set SWARMIK_CLI)")
