#!/usr/bin/env python3
"""Costs of the Python binding, side by side in one run.

1. Per-call overhead of `swarmik.ik` / `Solver.solve`: Python wall time of each call minus the
   solve time measured inside Rust (`Solution.time_us`), median over the targets.
2. `Solver.solve_batch` throughput with 1 thread and with all cores, against the CLI's
   `swarmik solve --targets` with `--threads 1` and the default (all cores) on the same targets
   (the CLI's time includes start-up, reading and writing JSON), and checks that both give the
   same joints.

    python crates/swarmik-py/bench/bench_python.py --cli target/release/swarmik --n 20000

Targets: FK of joint vectors drawn uniformly inside the limits (NumPy, seed --seed); robots
ur5 and panda7 from robots/urdf (lengths in metres), tolerances 1e-6 m and 1e-6 rad.
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import tempfile
import time

import numpy as np

import swarmik

ROOT = pathlib.Path(__file__).resolve().parents[3]
ROBOTS = {"ur5": "tool0", "panda7": "flange"}


def targets(robot, n, seed):
    lo, hi = robot.limits.T
    q = lo + (hi - lo) * np.random.default_rng(seed).random((n, robot.dof))
    return robot.fk_batch(q)


def overhead(robot, Ts, solver):
    rows = []
    for name, call in [
        ("swarmik.ik", lambda T, s: swarmik.ik(robot, T, seed=s)),
        ("Solver.solve", lambda T, s: solver.solve(robot, T, seed=s)),
    ]:
        wall, rust = [], []
        for i, T in enumerate(Ts):
            t0 = time.perf_counter()
            sol = call(T, i)
            wall.append((time.perf_counter() - t0) * 1e6)
            rust.append(sol.time_us)
        over = [w - r for w, r in zip(wall, rust)]
        rows.append((name, statistics.median(wall), statistics.median(rust), statistics.median(over)))
    return rows


def cli_run(cli, urdf, tip, path, threads, seed):
    cmd = [cli, "solve", "--robot", str(urdf), "--base", "base_link", "--tip", tip, "--targets", str(path), "--seed", str(seed)]
    if threads:
        cmd += ["--threads", str(threads)]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if out.returncode not in (0, 2):
        raise SystemExit(f"CLI failed: {out.stderr}")
    return dt, out.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default=str(ROOT / "target" / "release" / "swarmik"))
    ap.add_argument("--n", type=int, default=20000, help="targets per robot for the batch")
    ap.add_argument("--calls", type=int, default=2000, help="targets per robot for the overhead")
    ap.add_argument("--reps", type=int, default=3, help="repetitions of each batch run (median)")
    ap.add_argument("--robots", default="ur5,panda7")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    solver = swarmik.Solver()
    cores = os.cpu_count()
    print("| robot | call | median wall (µs) | median Rust solve (µs) | median overhead (µs) |")
    print("|---|---|---:|---:|---:|")
    batch_rows = []
    for name in a.robots.split(","):
        urdf = ROOT / "robots" / "urdf" / f"{name}.urdf"
        robot = swarmik.Robot.from_urdf(urdf, "base_link", ROBOTS[name])
        for call, wall, rust, over in overhead(robot, targets(robot, a.calls, a.seed + 1), solver):
            print(f"| {name} | {call} | {wall:.1f} | {rust:.1f} | {over:.2f} |", flush=True)
        Ts = targets(robot, a.n, a.seed)
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / "targets.jsonl"
            with open(path, "w") as f:
                for T in Ts:
                    f.write(json.dumps({"poses": [T.tolist()]}) + "\n")
            times = {k: [] for k in ["py1", "pyN", "cli1", "cliN"]}
            for _ in range(a.reps):  # interleaved, so load changes hit every variant alike
                for threads, key in [(1, "py1"), (None, "pyN")]:
                    t0 = time.perf_counter()
                    res = solver.solve_batch(robot, Ts, seed=a.seed, threads=threads)
                    times[key].append(time.perf_counter() - t0)
                for threads, key in [(1, "cli1"), (None, "cliN")]:
                    dt, out = cli_run(a.cli, urdf, ROBOTS[name], path, threads, a.seed)
                    times[key].append(dt)
            q_cli = np.array([json.loads(l)["joints"] for l in out.splitlines()])
            same = np.array_equal(q_cli, res.q)
        med = {k: statistics.median(v) for k, v in times.items()}
        batch_rows.append(
            f"| {name} | {a.n} | {a.n / med['py1']:.0f} | {a.n / med['pyN']:.0f} | {med['py1'] / med['pyN']:.2f} "
            f"| {a.n / med['cli1']:.0f} | {a.n / med['cliN']:.0f} | {med['cli1'] / med['cliN']:.2f} "
            f"| {med['cliN'] / med['pyN']:.2f} | {res.success.mean():.2%} | {same} |"
        )
    print()
    print(f"Batch throughput (solves/s, median of {a.reps}; all = {cores} cores):")
    print()
    print("| robot | targets | solve_batch 1 thread | solve_batch all | speed-up | CLI 1 thread | CLI all | speed-up "
          "| solve_batch / CLI (all) | solved | same joints as CLI |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for r in batch_rows:
        print(r)


if __name__ == "__main__":
    main()
