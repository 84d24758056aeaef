import numpy as np
import pytest
from conftest import random_joints

import swarmik
from swarmik.distributed import solve_batch_distributed

distributed = pytest.importorskip("dask.distributed")


def test_local_cluster_two_workers_identical_to_local_run():
    r = swarmik.Robot.builtin("articulated6_big")
    Ts = r.fk_batch(random_joints(r, 3000, 20))
    s = swarmik.Solver()
    local = s.solve_batch(r, Ts, seed=3)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            res = solve_batch_distributed(client, r, s, Ts, seed=3, chunk=700, threads=1)
            assert len(client.scheduler_info()["workers"]) == 2
    assert np.array_equal(res["q"], local.q)
    assert np.array_equal(res["success"], local.success)
    assert np.array_equal(res["position_error"], local.position_error)
    assert res["success"].mean() >= 0.98
