#!/usr/bin/env python3
"""swarmik's closed-form IK beside EAIK, ik-geo and ssik, on the same targets, in one run.

Runs `cargo run --release -p swarmik --example analytic_peers -- OUT SAMPLES SEED ROBOTS`
(swarmik's answers and its median times per target), then for every target calls each peer
once per repetition and takes the median time of the bare Python call (binding overhead
included). Branches: a peer branch counts when its forward kinematics (the product of
exponentials exported by swarmik, evaluated here with numpy) reaches the target within 1e-6
(robot unit and rad) and some lift q + 2πk of it lies inside the limits; it is matched when
one of swarmik's solutions equals it modulo 2π within 1e-5 rad in every joint.

    bench/peers/.venv/bin/python bench/peers/analytic_peers.py [--samples N] [--robots LIST]
"""
import argparse
import json
import math
import pathlib
import subprocess
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
REPEAT = 5


def rot(k, t):
    k = np.asarray(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def fk(H, P, R_tool, q):
    """IK-Geo form: p_0T = p01 + R01 p12 + ... ; R_0T = R01...R56 R_tool."""
    R = np.eye(3)
    p = np.array(P[0], dtype=float)
    for i in range(6):
        R = R @ rot(H[i], q[i])
        p = p + R @ np.asarray(P[i + 1])
    return R @ R_tool, p


def reaches(doc, q, T):
    R, p = fk(doc["H"], doc["P"], np.asarray(doc["R_tool"]), q)
    if np.linalg.norm(p - T[:3, 3]) > 1e-6:
        return False
    m = T[:3, :3].T @ R
    v = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
    return math.atan2(0.5 * np.linalg.norm(v), 0.5 * (np.trace(m) - 1.0)) <= 1e-6


def liftable(doc, q):
    for v, lo, hi in zip(q, doc["lower"], doc["upper"]):
        k = math.ceil((lo - 1e-9 - v) / (2 * math.pi))
        if v + 2 * math.pi * k > hi + 1e-9:
            return False
    return True


def same_mod(a, b, tol=1e-5):
    for x, y in zip(a, b):
        d = abs(x - y) % (2 * math.pi)
        if min(d, 2 * math.pi - d) > tol:
            return False
    return True


def timed(f):
    ts = []
    out = None
    for _ in range(REPEAT):
        s = time.perf_counter()
        out = f()
        ts.append((time.perf_counter() - s) * 1e6)
    return sorted(ts)[len(ts) // 2], out


def make_peers(doc):
    H = np.asarray(doc["H"], dtype=float)
    P = np.asarray(doc["P"], dtype=float)
    peers = {}
    try:
        from eaik.IK_HP import HPRobot

        r = HPRobot(H, P)
        peers["EAIK"] = lambda R, t: [
            np.asarray(q) for q in r.IK(np.block([[R, t[:, None]], [0, 0, 0, 1]])).Q
        ]
    except Exception as e:  # pragma: no cover
        print(f"EAIK unavailable: {e!r}", file=sys.stderr)
    try:
        import ik_geo

        fam = doc["family"].split(" ")[0]
        maker = getattr(ik_geo.Robot, fam)
        g = maker(H.tolist(), P.tolist())
        # The binding reads the nested rotation list column by column (its own
        # forward_kinematics returns the transpose of ours), hence R.T. Every branch it
        # returns is checked here; least-squares ones are kept too and must verify.
        peers["ik-geo"] = lambda R, t: [
            np.asarray(q) for q, ls in g.get_ik(R.T.tolist(), t.tolist())
        ]
    except Exception as e:  # pragma: no cover
        print(f"ik-geo unavailable: {e!r}", file=sys.stderr)
    try:
        import ssik

        arm = ssik.Manipulator.from_urdf(doc["urdf"], base="base_link", ee=doc["tip"])
        peers["ssik"] = lambda R, t, T=None: None  # replaced below (needs the full pose)
        peers["ssik"] = ("full", lambda T: [np.asarray(s.q) for s in arm.solve(T)])
    except Exception as e:  # pragma: no cover
        print(f"ssik unavailable: {e!r}", file=sys.stderr)
    return peers


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--robots", default="ur5,articulated6_big,articulated6_small")
    ap.add_argument("--out", default=str(ROOT / "results" / "analytic_peers"))
    a = ap.parse_args()
    subprocess.run(
        ["cargo", "run", "-q", "--release", "-p", "swarmik", "--example", "analytic_peers", "--",
         a.out, str(a.samples), str(a.seed), a.robots],
        cwd=ROOT, check=True,
    )
    print("| robot | family | solver | median µs / target (all branches) | branches found "
          "| of them matched by swarmik | swarmik has, peer lacks |")
    print("|---|---|---|---:|---:|---:|---:|")
    for name in a.robots.split(","):
        doc = json.load(open(pathlib.Path(a.out) / f"{name}.json"))
        R_tool = np.asarray(doc["R_tool"])
        med = doc["median_us"]
        print(f"| {name} | {doc['family']} | swarmik (each branch once) | "
              f"{med['all_branches']:.2f} | – | – | – |")
        print(f"| {name} | | swarmik (every lift q + 2πk in the limits) | "
              f"{med['all_lifts']:.2f} | – | – | – |")
        print(f"| {name} | | swarmik single solution / Solver API | "
              f"{med['single']:.2f} / {med['solver_api_single']:.2f} | – | – | – |")
        for pname, f in make_peers(doc).items():
            ts, found, matched, extra = [], 0, 0, 0
            for t in doc["targets"]:
                T = np.asarray(t["pose"], dtype=float)
                R = T[:3, :3] @ R_tool.T
                p = T[:3, 3].copy()
                if isinstance(f, tuple):
                    us, qs = timed(lambda: f[1](T))
                else:
                    us, qs = timed(lambda: f(R, p))
                ts.append(us)
                good = []
                for q in qs or []:
                    if reaches(doc, q, T) and liftable(doc, q) and not any(
                        same_mod(q, g) for g in good
                    ):
                        good.append(q)
                found += len(good)
                ours = t["ours"]
                matched += sum(1 for g in good if any(same_mod(g, o) for o in ours))
                # Our branches (mod 2π) the peer does not return.
                branches = []
                for o in ours:
                    if not any(same_mod(o, b) for b in branches):
                        branches.append(o)
                extra += sum(1 for b in branches if not any(same_mod(b, g) for g in good))
            ts.sort()
            pct = 100.0 * matched / found if found else float("nan")
            print(f"| {name} | | {pname} | {ts[len(ts)//2]:.2f} | {found} | "
                  f"{matched} ({pct:.3f} %) | {extra} |")


if __name__ == "__main__":
    main()
