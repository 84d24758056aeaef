#!/usr/bin/env python3
"""Peer IK solvers on swarmik's benchmark targets (TRAC-IK protocol).

Reads the JSON Lines files written by
    cargo run -p swarmik --example bench_ik_targets -- DIR [SAMPLES] [SEED]
(one line per target: robot, joint_names, joint_kinds, lower, upper, end_effectors, q_true,
q0, targets = one row-major 4x4 per end-effector; all lengths in metres), loads the robot from
robots/urdf/<robot>.urdf (base link `base_link`, tip = the end-effector name), and runs

  * roboticstoolbox-python `ik_LM` (Levenberg-Marquardt, method "chan", default ilimit/slimit),
  * TRAC-IK through the `pytracik` binding (solve type "Speed"), when it is installed,
  * swarmik's own Python package (`swarmik.Solver("hybrid")`), when it is installed,

from q0 with the same tolerances and time cap. Success is checked here, independently of the
solver: forward kinematics by roboticstoolbox from the returned joints must put the tip within
`--pos-tol` metres and `--ori-tol` radians of the target, inside the joint limits, and the call
must return within the cap (ik_LM has no cap: a late answer counts as a failure, column `late`).
Prints the same Markdown table as `swarmik::bench_ik::BenchIkReport`.
"""
import argparse
import json
import math
import pathlib
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import roboticstoolbox as rtb  # noqa: E402

try:
    import swarmik
except Exception as e:  # pragma: no cover - depends on the environment
    swarmik = None
    SWARMIK_ERROR = repr(e)

try:
    import pytracik  # noqa: F401
    from trac_ik import TracIK
except Exception as e:  # pragma: no cover - depends on the environment
    TracIK = None
    TRAC_ERROR = repr(e)

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
HEADER = (
    "| robot | solver | samples | pos tol (m) | ori tol (rad) | cap (ms) | success | mean (µs) "
    "| median (µs) | p99 (µs) | late |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
)


def rotation_angle(r_target, r):
    """angle(R*^T R), robust near 0 and pi (as swarmik's orientation_error)."""
    m = r_target.T @ r
    v = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
    return math.atan2(0.5 * np.linalg.norm(v), 0.5 * (np.trace(m) - 1.0))


def verify(ets, lower, upper, target, q, pos_tol, ori_tol):
    if q is None or len(q) != len(lower) or not np.all(np.isfinite(q)):
        return False
    if np.any(q < lower) or np.any(q > upper):
        return False
    t = ets.fkine(q).A
    return (
        np.linalg.norm(t[:3, 3] - target[:3, 3]) <= pos_tol
        and rotation_angle(target[:3, :3], t[:3, :3]) <= ori_tol
    )


def sci(x):
    """1e-05 -> 1e-5, as Rust's {:.0e} prints it."""
    m, e = f"{x:.0e}".split("e")
    return f"{m}e{int(e)}"


def fmt_row(robot, solver, n, pos_tol, ori_tol, cap, times, ok, late):
    times = np.array(times)
    s = np.sort(times)
    p99 = s[min(len(s), max(1, math.ceil(0.99 * len(s)))) - 1]
    return (
        f"| {robot} | {solver} | {n} | {sci(pos_tol)} | {sci(ori_tol)} | {cap * 1e3:g} | "
        f"{100.0 * ok / n:.2f} % | {times.mean() * 1e6:.1f} | {np.median(times) * 1e6:.1f} | "
        f"{p99 * 1e6:.1f} | {late} |"
    )


def run(robot, cases, urdf, args):
    tips = cases[0]["end_effectors"]
    rows = []
    if len(tips) != 1:
        for ori in args.ori_tol:
            rows.append(
                f"| {robot} | ik_LM / TRAC-IK | – | {sci(args.pos_tol)} | {sci(ori)} | – | "
                "n/a: the peers solve one serial chain only | | | | |"
            )
        return rows
    tip = tips[0]
    model = rtb.Robot.URDF(str(urdf))
    ets = model.ets(end=tip)
    lower = np.array(cases[0]["lower"])
    upper = np.array(cases[0]["upper"])
    if ets.n != len(lower):
        raise SystemExit(f"{robot}: roboticstoolbox sees {ets.n} joints, targets have {len(lower)}")
    targets = [np.array(c["targets"][0]) for c in cases]
    # The peers' model must agree with swarmik's: FK(q_true) == target.
    worst = max(
        np.abs(ets.fkine(np.array(c["q_true"])).A - t).max() for c, t in zip(cases[:50], targets)
    )
    if worst > 1e-9:
        raise SystemExit(f"{robot}: roboticstoolbox FK differs from the targets by {worst:.1e}")
    cap = args.cap_ms * 1e-3
    for ori in args.ori_tol:
        solvers = []
        if "ik_lm" in args.solvers:
            tol = 0.5 * min(args.pos_tol, ori) ** 2  # E = e'e/2 < tol  =>  |e| < min(tols)

            def lm(target, q0, tol=tol):
                return ets.ik_LM(target, q0=q0, tol=tol, joint_limits=True).q

            solvers.append(("rtb ik_LM", lm))
        if "swarmik" in args.solvers:
            if swarmik is None:
                rows.append(f"| {robot} | swarmik (Python) | – | | | | n/a: swarmik not importable ({SWARMIK_ERROR}) | | | | |")
            else:
                sw_robot = swarmik.Robot.from_urdf(urdf, "base_link", tip)
                sw = swarmik.Solver("hybrid", timeout_ms=args.cap_ms, tolerances=(args.pos_tol, ori))

                def sk(target, q0, sw=sw, sw_robot=sw_robot):
                    # The hybrid's first start is the middle of the limits, which is q0 here.
                    return sw.solve(sw_robot, target, seed=0).q

                solvers.append(("swarmik (Python)", sk))
        if "trac_ik" in args.solvers:
            if TracIK is None:
                rows.append(f"| {robot} | TRAC-IK | – | | | | n/a: pytracik not importable ({TRAC_ERROR}) | | | | |")
            else:
                eps = min(args.pos_tol, ori) / math.sqrt(3.0) if args.trac_eps is None else args.trac_eps
                trac = TracIK("base_link", tip, str(urdf), timeout=cap, epsilon=eps, solver_type="Speed")
                if trac.dof != len(lower):
                    raise SystemExit(f"{robot}: TRAC-IK sees {trac.dof} joints")

                def tk(target, q0, trac=trac):
                    return trac.ik(target[:3, 3], target[:3, :3], q0)

                solvers.append(("TRAC-IK", tk))
        for name, solve in solvers:
            times, ok, late = [], 0, 0
            for c, target in zip(cases, targets):
                q0 = np.array(c["q0"])
                t0 = time.perf_counter()
                q = solve(target, q0)
                dt = time.perf_counter() - t0
                times.append(dt)
                q = None if q is None else np.asarray(q, dtype=float)
                if verify(ets, lower, upper, target, q, args.pos_tol, ori):
                    if dt <= cap:
                        ok += 1
                    else:
                        late += 1
            rows.append(fmt_row(robot, name, len(cases), args.pos_tol, ori, cap, times, ok, late))
            print(rows[-1], flush=True)
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--targets", required=True, help="a .jsonl file or a directory of them")
    p.add_argument("--robots", default=None, help="comma-separated subset")
    p.add_argument("--pos-tol", type=float, default=1e-5, help="metres")
    p.add_argument("--ori-tol", default="1e-5,1e-6", help="radians, comma-separated")
    p.add_argument("--cap-ms", type=float, default=5.0)
    p.add_argument("--samples", type=int, default=None, help="use the first N targets only")
    p.add_argument("--solvers", default="swarmik,ik_lm,trac_ik")
    p.add_argument("--trac-eps", type=float, default=None,
                   help="TRAC-IK epsilon (default min(tolerances)/sqrt(3): its test is per twist component)")
    args = p.parse_args()
    args.ori_tol = [float(v) for v in args.ori_tol.split(",")]
    args.solvers = args.solvers.split(",")
    path = pathlib.Path(args.targets)
    files = sorted(path.glob("*.jsonl")) if path.is_dir() else [path]
    wanted = None if args.robots is None else set(args.robots.split(","))
    print(HEADER, flush=True)
    for f in files:
        with open(f) as fh:
            cases = [json.loads(line) for line in fh if line.strip()]
        if not cases:
            continue
        robot = cases[0]["robot"]
        if wanted is not None and robot not in wanted:
            continue
        if args.samples is not None:
            cases = cases[: args.samples]
        urdf = ROOT / "robots" / "urdf" / f"{robot}.urdf"
        rows = run(robot, cases, urdf, args)
        for r in rows:
            if "n/a" in r:
                print(r, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
