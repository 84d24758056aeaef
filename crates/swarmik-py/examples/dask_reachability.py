"""A reachability sweep over a Dask cluster: a million random joint vectors of the big 6-DOF arm,
their poses solved again by IK in chunks on the cluster's workers, then checked against a local
run of the first chunk (same seeds, same bits).

    python examples/dask_reachability.py                       # LocalCluster, 2 workers
    python examples/dask_reachability.py --n 20000 --chunk 5000
    python examples/dask_reachability.py --scheduler tcp://host:8786

Needs `pip install "dask[distributed]"` next to swarmik.
"""

import argparse
import time

import numpy as np
from dask.distributed import Client, LocalCluster

import swarmik
from swarmik.distributed import solve_batch_distributed


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="articulated6_big")
    ap.add_argument("--n", type=int, default=1_000_000, help="targets")
    ap.add_argument("--chunk", type=int, default=20_000, help="targets per task")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    ap.add_argument("--scheduler", help="address of a running scheduler (else a LocalCluster)")
    a = ap.parse_args()

    robot = swarmik.Robot.builtin(a.robot)
    solver = swarmik.Solver("hybrid", tolerances=(1e-6, 1e-6))
    lo, hi = robot.limits.T
    q_true = lo + (hi - lo) * np.random.default_rng(a.seed).random((a.n, robot.dof))
    poses = robot.fk_batch(q_true)

    cluster = None if a.scheduler else LocalCluster(n_workers=a.workers, threads_per_worker=1)
    with Client(a.scheduler or cluster) as client:
        t = time.perf_counter()
        res = solve_batch_distributed(client, robot, solver, poses, seed=a.seed, chunk=a.chunk, threads=1)
        dt = time.perf_counter() - t
    if cluster is not None:
        cluster.close()
    print(f"{a.n} targets in {dt:.1f} s ({a.n / dt:.0f} solves/s): {res['success'].mean():.4%} solved")

    k = min(a.chunk, a.n)
    local = solver.solve_batch(robot, poses[:k], seed=a.seed)
    same = np.array_equal(local.q, res["q"][:k])
    print(f"first {k} targets identical to a local solve_batch: {same}")


if __name__ == "__main__":
    main()
