"""Spreading a large batch over a Dask cluster (or anything with ``submit`` / ``gather``).

The batch is cut into chunks; chunk c starts at index ``c * chunk`` and is solved with
``Solver.solve_batch(..., first_index=c * chunk)``, so every target gets the seed it would get in
one local ``solve_batch`` call: the results are identical, bit for bit, however the work is
split and whichever worker solves it (without a ``timeout_ms``, which makes a solve depend on
the machine's speed). ``Robot`` and ``Solver`` pickle, so workers receive them with the tasks.
"""

import numpy as np


def solve_chunk(robot, solver, poses, seed, first_index, threads=None):
    """One chunk on one worker: (q, success, position_error, orientation_error)."""
    r = solver.solve_batch(robot, poses, seed=seed, first_index=first_index, threads=threads)
    return r.q, r.success, r.position_error, r.orientation_error


def solve_batch_distributed(client, robot, solver, poses, *, seed=1, chunk=10_000, threads=None):
    """Solves the (N, 4, 4) / (N, n_ee, 4, 4) array ``poses`` in chunks of ``chunk`` targets on
    the workers of ``client`` (a ``dask.distributed.Client``); ``threads`` = rayon threads per
    task (None: all cores of the worker's machine). Returns a dict of arrays: ``q`` (N, dof),
    ``success`` (N,), ``position_error`` and ``orientation_error`` (N, n_ee)."""
    poses = np.asarray(poses, dtype=np.float64)
    n = len(poses)
    if chunk < 1:
        raise ValueError(f"chunk must be at least 1, got {chunk}")
    robot_f, solver_f = client.scatter([robot, solver], broadcast=True)
    futures = [
        client.submit(
            solve_chunk, robot_f, solver_f, poses[i : i + chunk], seed, i, threads, pure=False
        )
        for i in range(0, n, chunk)
    ]
    parts = client.gather(futures)
    if not parts:
        dof, ne = robot.dof, robot.n_ee
        return {
            "q": np.zeros((0, dof)),
            "success": np.zeros(0, dtype=bool),
            "position_error": np.zeros((0, ne)),
            "orientation_error": np.zeros((0, ne)),
        }
    keys = ["q", "success", "position_error", "orientation_error"]
    return {k: np.concatenate([p[j] for p in parts]) for j, k in enumerate(keys)}
