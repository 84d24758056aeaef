import json
import pickle
import subprocess

import numpy as np
import pytest
from conftest import random_joints

import swarmik


def rotation_angle(Ra, Rb):
    m = Ra.T @ Rb
    v = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
    return np.arctan2(0.5 * np.linalg.norm(v), 0.5 * (np.trace(m) - 1.0))


def reached(robot, q, T, pos_tol_m=1e-6, ori_tol=1e-6):
    """Checked here by FK, independently of the solver's own report."""
    scale = 1e-3 if robot.unit == "mm" else 1.0
    F = robot.fk(q)
    return (
        robot.within_limits(q)
        and np.linalg.norm(F[:3, 3] - T[:3, 3]) * scale <= pos_tol_m
        and rotation_angle(T[:3, :3], F[:3, :3]) <= ori_tol
    )


def quaternion_xyzw(R):
    """Rotation matrix -> unit quaternion (x, y, z, w), Shepperd's method."""
    t = np.trace(R)
    if t > 0:
        s = 2 * np.sqrt(1 + t)
        return np.array([(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4])
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * np.sqrt(1 + R[i, i] - R[j, j] - R[k, k])
    q = np.zeros(4)
    q[i] = s / 4
    q[j] = (R[j, i] + R[i, j]) / s
    q[k] = (R[k, i] + R[i, k]) / s
    q[3] = (R[k, j] - R[j, k]) / s
    return q


def test_ik_default_solver_reaches_targets():
    r = swarmik.Robot.builtin("articulated6_big")
    Q = random_joints(r, 30, 10)
    ok = 0
    for q in Q:
        T = r.fk(q)
        sol = swarmik.ik(r, T, seed=0)
        assert sol.q.shape == (6,) and sol.position_error.shape == (1,)
        assert sol.time_us > 0 and sol.algorithm == "hybrid"
        if sol.success:
            assert reached(r, sol.q, T), "success reported but FK disagrees"
            ok += 1
    assert ok >= 29


def test_position_quaternion_pair_equals_matrix():
    r = swarmik.Robot.builtin("articulated6_small")
    T = r.fk(random_joints(r, 1, 11)[0])
    pair = (T[:3, 3], quaternion_xyzw(T[:3, :3]))
    a = swarmik.ik(r, T, seed=3)
    b = swarmik.ik(r, pair, seed=3)
    assert a.success and b.success
    assert reached(r, b.q, T)
    # The quaternion's matrix differs from T's rotation by rounding only.
    assert np.max(np.abs(a.q - b.q)) < 1e-6
    Ts = r.fk_batch(random_joints(r, 20, 12))
    quats = np.array([quaternion_xyzw(t[:3, :3]) for t in Ts])
    res = swarmik.Solver().solve_batch(r, (Ts[:, :3, 3], quats), seed=0)
    assert res.success.all()


def test_solve_batch_success_verified_by_fk():
    r = swarmik.Robot.from_urdf(swarmik_root() / "robots/urdf/ur5.urdf", "base_link", "tool0")
    Ts = r.fk_batch(random_joints(r, 300, 13))
    res = swarmik.Solver("hybrid", tolerances=(1e-6, 1e-6)).solve_batch(r, Ts, seed=0)
    assert res.q.shape == (300, 6) and res.success.shape == (300,) and len(res) == 300
    assert res.position_error.shape == (300, 1) and res.time_us.shape == (300,)
    assert res.success.mean() >= 0.98
    F = r.fk_batch(res.q)
    for i in np.nonzero(res.success)[0]:
        assert reached(r, res.q[i], Ts[i])
        assert np.linalg.norm(F[i, :3, 3] - Ts[i, :3, 3]) <= 1e-6


def swarmik_root():
    from conftest import ROOT

    return ROOT


def test_tree_robot_batch():
    r = swarmik.Robot.builtin("dual_arm17")
    Ts = r.fk_batch(random_joints(r, 8, 14))
    res = swarmik.Solver().solve_batch(r, Ts, seed=2)
    assert res.position_error.shape == (8, 2) and res.success.all()
    F = r.fk_batch(res.q)
    assert np.abs(F[..., :3, 3] - Ts[..., :3, 3]).max() < 1e-3  # 1 µm in mm


def test_determinism_any_thread_count_and_split():
    r = swarmik.Robot.builtin("stanford6")
    Ts = r.fk_batch(random_joints(r, 400, 15))
    s = swarmik.Solver()
    one = s.solve_batch(r, Ts, seed=9, threads=1)
    two = s.solve_batch(r, Ts, seed=9, threads=2)
    assert np.array_equal(one.q, two.q) and np.array_equal(one.position_error, two.position_error)
    part = s.solve_batch(r, Ts[150:], seed=9, first_index=150)
    assert np.array_equal(part.q, one.q[150:])
    single = s.solve(r, Ts[7], seed=swarmik.batch_seed(9, 7))
    assert np.array_equal(single.q, one.q[7])
    other = s.solve_batch(r, Ts, seed=10, threads=2)
    assert not np.array_equal(other.q, one.q)
    assert list(one.seeds[:3]) == [swarmik.batch_seed(9, i) for i in range(3)]


def test_solve_batch_identical_to_cli(cli, tmp_path):
    r = swarmik.Robot.builtin("articulated6_big")
    # Short decimals: the CLI parses them to exactly the floats Python has.
    Q = np.round(random_joints(r, 200, 16) * 0.9, 4)
    path = tmp_path / "targets.jsonl"
    path.write_text("".join(json.dumps({"joints": list(map(float, q))}) + "\n" for q in Q))
    out = subprocess.run(
        [cli, "solve", "--robot", "articulated6_big", "--targets", str(path), "--seed", "5"],
        capture_output=True, text=True,
    )
    assert out.returncode in (0, 2), out.stderr
    rows = [json.loads(l) for l in out.stdout.splitlines()]
    assert [row["line"] for row in rows] == list(range(1, 201))
    res = swarmik.Solver().solve_batch(r, r.fk_batch(Q), seed=5)
    assert np.array_equal(np.array([row["joints"] for row in rows]), res.q)
    assert [row["success"] for row in rows] == list(res.success)


def test_solutions_and_track():
    r = swarmik.Robot.from_urdf(swarmik_root() / "robots/urdf/ur5.urdf", "base_link", "tool0")
    q = np.array([0.3, -1.2, 1.4, -0.5, 1.1, 0.2])
    T = r.fk(q)
    sols = swarmik.Solver().solutions(r, T, "all")
    assert sols.ndim == 2 and sols.shape[1] == 6 and len(sols) >= 4
    for s in sols:
        assert reached(r, s, T)
    assert len(swarmik.Solver().solutions(r, T, 2)) == 2
    qs = q + np.linspace(0, 0.3, 20)[:, None]
    tr = swarmik.Solver().track(r, r.fk_batch(qs), start=q)
    assert tr.q.shape == (20, 6) and tr.success.all() and tr.continuous.all()
    assert tr.discontinuities == [] and tr.step.max() <= 0.2


def test_algorithms_and_presets():
    names = swarmik.algorithms()
    assert {"hybrid", "lm", "spso", "pso1", "pso13", "mupso"} <= set(names)
    r = swarmik.Robot.builtin("articulated3")
    T = r.fk(r.middle + 0.2)
    sol = swarmik.Solver("mupso", swarm_size=40, iterations=300, tolerances=(1e-3, 1e-3)).solve(
        r, T, seed=1, position_only=True
    )
    assert sol.algorithm == "mupso" and sol.iterations > 0
    s = swarmik.Solver("lm", config={"lm_restarts": 50})
    assert "lm_restarts = 50" in s.to_toml()


def test_solver_pickles():
    s = swarmik.Solver("hybrid", timeout_ms=20.0, tolerances=(1e-5, 1e-6), config={"hybrid": {"lm_attempts": 50}})
    s2 = pickle.loads(pickle.dumps(s))
    assert s2 == s and s2.tolerances == (1e-5, 1e-6) and s2.timeout_ms == 20.0
    r = swarmik.Robot.builtin("articulated6_small")
    T = r.fk(r.middle + 0.1)
    u = swarmik.Solver()
    assert np.array_equal(pickle.loads(pickle.dumps(u)).solve(r, T, seed=4).q, u.solve(r, T, seed=4).q)


def test_bad_targets():
    r = swarmik.Robot.builtin("articulated6_big")
    T = r.fk(r.middle)
    s = swarmik.Solver()
    with pytest.raises(swarmik.InvalidTargetError, match="shape"):
        swarmik.ik(r, np.eye(3))
    with pytest.raises(swarmik.InvalidTargetError, match="shape"):
        swarmik.ik(r, np.stack([T, T]))
    bad = T.copy()
    bad[0, 3] = np.nan
    with pytest.raises(swarmik.InvalidTargetError, match="non-finite"):
        swarmik.ik(r, bad)
    skew = T.copy()
    skew[0, 0] += 1e-3
    with pytest.raises(swarmik.InvalidTargetError, match="orthonormal"):
        swarmik.ik(r, skew)
    last = T.copy()
    last[3, 0] = 1.0
    with pytest.raises(swarmik.InvalidTargetError, match="last row"):
        swarmik.ik(r, last)
    with pytest.raises(swarmik.InvalidTargetError, match="norm"):
        swarmik.ik(r, (T[:3, 3], [0, 0, 0, 2.0]))
    with pytest.raises(swarmik.InvalidTargetError, match=r"\(N, 4, 4\)"):
        s.solve_batch(r, T)
    Ts = np.stack([T, skew, T])
    with pytest.raises(swarmik.InvalidTargetError, match="target 1"):
        s.solve_batch(r, Ts)
    with pytest.raises(swarmik.InvalidTargetError):
        swarmik.ik(r, "not a pose")
    assert issubclass(swarmik.InvalidTargetError, ValueError)


def test_bad_configs():
    with pytest.raises(swarmik.InvalidConfigError, match="unknown algorithm"):
        swarmik.Solver("nope")
    with pytest.raises(swarmik.InvalidConfigError, match="tolerance"):
        swarmik.Solver(tolerances=(0.0, 1e-6))
    with pytest.raises(swarmik.InvalidConfigError, match="timeout"):
        swarmik.Solver(timeout_ms=-1.0)
    with pytest.raises(swarmik.InvalidConfigError):
        swarmik.Solver(config={"no_such_key": 1})
    r = swarmik.Robot.builtin("articulated3")
    with pytest.raises(swarmik.InvalidConfigError, match="threads"):
        swarmik.Solver().solve_batch(r, r.fk_batch(r.middle[None, :]), threads=0)
    with pytest.raises(swarmik.InvalidJointsError):
        swarmik.Solver(near=[0.0, 0.0]).solve(r, r.fk(r.middle))
