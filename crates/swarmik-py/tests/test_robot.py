import json
import pickle
import subprocess
import tomllib

import numpy as np
import pytest
from conftest import random_joints

import swarmik


def dh_reference(path, q):
    """Standard DH, A_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i), written from the
    textbook formula in NumPy (revolute joints only, no base or tool)."""
    spec = tomllib.loads(path.read_text())
    assert spec["convention"] == "standard" and spec["angles"] == "rad"
    T = np.eye(4)
    for row, qi in zip(spec["joints"], q):
        assert row["type"] == "revolute"
        th, d, a, al = row["theta"] + qi, row["d"], row["a"], row["alpha"]
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        A = np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])
        T = T @ A
    return T


def test_builtin_properties():
    r = swarmik.Robot.builtin("articulated6_big")
    assert r.dof == 6 and r.n_ee == 1 and r.unit == "mm"
    assert r.joint_names == ["j1", "j2", "j3", "j4", "j5", "j6"]
    assert r.limits.shape == (6, 2) and np.all(r.limits[:, 0] < r.limits[:, 1])
    assert np.allclose(r.middle, r.limits.mean(axis=1))
    assert set(swarmik.builtin_robots()) >= {"articulated6_big", "dual_arm17", "scara4"}


@pytest.mark.parametrize("name", ["articulated3", "articulated6_big", "articulated6_small"])
def test_fk_matches_numpy_dh(root, name):
    r = swarmik.Robot.builtin(name)
    for q in random_joints(r, 50, 3):
        T = r.fk(q)
        assert T.shape == (4, 4)
        np.testing.assert_allclose(T, dh_reference(root / "robots" / f"{name}.toml", q), rtol=0, atol=1e-9)


def test_fk_matches_cli(cli):
    r = swarmik.Robot.builtin("stanford6")
    for q in random_joints(r, 5, 4):
        out = subprocess.run(
            [cli, "fk", "--robot", "stanford6", "--joints=" + ",".join(repr(float(v)) for v in q), "--json"],
            check=True, capture_output=True, text=True,
        )
        m = np.array(json.loads(out.stdout)["end_effectors"][0]["matrix"])
        np.testing.assert_allclose(r.fk(q), m, rtol=0, atol=1e-12)


def test_fk_batch_equals_fk_bitwise():
    for name in ["articulated6_big", "dual_arm17"]:
        r = swarmik.Robot.builtin(name)
        Q = random_joints(r, 600, 5)
        Ts = r.fk_batch(Q)
        expect = (600, 4, 4) if r.n_ee == 1 else (600, r.n_ee, 4, 4)
        assert Ts.shape == expect
        for i in [0, 1, 255, 256, 599]:
            assert np.array_equal(Ts[i], r.fk(Q[i]))


def test_tree_robot_shapes():
    r = swarmik.Robot.builtin("dual_arm17")
    assert r.n_ee == 2 and r.fk(r.middle).shape == (2, 4, 4)
    assert r.jacobian(r.middle).shape == (12, r.dof)


def test_jacobian_matches_finite_differences():
    r = swarmik.Robot.builtin("articulated6_small")
    q = random_joints(r, 1, 6)[0] * 0.9
    J = r.jacobian(q)
    assert J.shape == (6, 6)
    h = 1e-6
    for j in range(r.dof):
        dq = np.zeros(r.dof)
        dq[j] = h
        dp = (r.fk(q + dq)[:3, 3] - r.fk(q - dq)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(J[:3, j], dp, rtol=1e-6, atol=1e-6 * np.abs(J).max())


def test_from_file_and_urdf(root):
    a = swarmik.Robot.from_file(root / "robots" / "scara4.toml")
    assert a == swarmik.Robot.builtin("scara4")
    u = swarmik.Robot.from_urdf(root / "robots" / "urdf" / "ur5.urdf", "base_link", "tool0")
    assert u.dof == 6 and u.unit == "m" and u.end_effectors == ["tool0"]
    assert swarmik.Robot.from_urdf_string(u.source_text, "base_link", ["tool0"]) == u


def test_bad_robots(tmp_path):
    with pytest.raises(swarmik.InvalidRobotError, match="unknown robot"):
        swarmik.Robot.builtin("no_such_robot")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(swarmik.InvalidRobotError):
        swarmik.Robot.from_urdf(bad, "a", "b")
    with pytest.raises(swarmik.InvalidRobotError, match="cannot read"):
        swarmik.Robot.from_file(tmp_path / "missing.toml")
    with pytest.raises(swarmik.InvalidRobotError):
        swarmik.Robot.from_toml("name = 3")
    assert issubclass(swarmik.InvalidRobotError, ValueError)


def test_bad_joints():
    r = swarmik.Robot.builtin("articulated6_big")
    with pytest.raises(swarmik.InvalidJointsError, match=r"shape \(6,\)"):
        r.fk(np.zeros(5))
    with pytest.raises(swarmik.InvalidJointsError, match="not a finite"):
        r.fk([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(swarmik.InvalidJointsError, match=r"\(N, 6\)"):
        r.fk_batch(np.zeros((3, 7)))
    with pytest.raises(swarmik.InvalidJointsError, match="finite"):
        r.fk_batch(np.full((2, 6), np.inf))
    with pytest.raises(ValueError):
        r.jacobian(np.zeros((6, 1)))


def test_robot_pickles(root):
    for r in [
        swarmik.Robot.builtin("dual_arm17"),
        swarmik.Robot.from_file(root / "robots" / "stanford6.toml"),
        swarmik.Robot.from_urdf(root / "robots" / "urdf" / "panda7.urdf", "base_link", "flange"),
    ]:
        r2 = pickle.loads(pickle.dumps(r))
        assert r2 == r and r2.name == r.name
        q = r.middle
        assert np.array_equal(r2.fk(q), r.fk(q))
