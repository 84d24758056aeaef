#!/usr/bin/env python3
"""Reference FK for the DH `flip` flag (the Robotics Toolbox) and for URDF mimic joints (a
NumPy walk of the URDF, independent of swarmik).

Writes, under crates/swarmik/tests/data/:
  jaco_flip.toml, mico_flip.toml   the Robotics Toolbox's Kinova Jaco and Mico DH models as
                                   swarmik robot files (their joint 1 is flipped)
  dh_flip_reference.json           random joint vectors and the toolbox's FK of each
  mimic_reference.json             random vectors of the independent joints of
                                   mimic_arm.urdf and the walked FK of each tip

    tools/reference/.venv/bin/python tools/reference/dh_mimic_fk.py
"""
import json
import math
import pathlib
import xml.etree.ElementTree as ET

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
DATA = ROOT / "crates/swarmik/tests/data"
SAMPLES = 25


def dh_flip():
    import roboticstoolbox as rtb

    out = {"generator": f"roboticstoolbox {rtb.__version__}", "robots": []}
    rng = np.random.default_rng(17)
    for cls, name in [(rtb.models.DH.Jaco, "jaco_flip"), (rtb.models.DH.Mico, "mico_flip")]:
        r = cls()
        lines = [
            f"# The Robotics Toolbox for Python's Kinova {r.name} DH model ({rtb.__name__}",
            f"# {rtb.__version__}, MIT licence, Peter Corke), written by",
            "# tools/reference/dh_mimic_fk.py; joint 1 turns the other way (`flip`).",
            f'name = "{name}"',
            'unit = "m"',
            'convention = "standard"',
            "",
        ]
        for i, L in enumerate(r.links):
            lines += [
                "[[joints]]",
                f'name = "j{i + 1}"',
                'type = "revolute"',
                f"a = {float(L.a)!r}",
                f"alpha = {float(L.alpha)!r}",
                f"d = {float(L.d)!r}",
                f"theta = {float(L.offset)!r}",
            ]
            if L.isflip:
                lines.append("flip = true")
            lines.append("")
        (DATA / f"{name}.toml").write_text("\n".join(lines))
        cases = []
        for _ in range(SAMPLES):
            q = rng.uniform(-math.pi, math.pi, r.n)
            cases.append({"q": q.tolist(), "pose": np.asarray(r.fkine(q).A).tolist()})
        out["robots"].append({"file": f"{name}.toml", "cases": cases})
    (DATA / "dh_flip_reference.json").write_text(json.dumps(out, indent=1) + "\n")


def rot(axis, a):
    """Rodrigues' rotation matrix about the unit `axis` by `a`."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * (k @ k)


def rpy(r, p, y):
    return rot([0, 0, 1], y) @ rot([0, 1, 0], p) @ rot([1, 0, 0], r)


def mimic():
    tree = ET.parse(DATA / "mimic_arm.urdf").getroot()
    joints = []
    for j in tree.findall("joint"):
        o = j.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        ang = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
        lim = j.find("limit")
        m = j.find("mimic")
        joints.append({
            "name": j.get("name"), "type": j.get("type"),
            "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
            "xyz": np.array(xyz), "rpy": ang, "axis": axis / np.linalg.norm(axis),
            "lower": float(lim.get("lower")), "upper": float(lim.get("upper")),
            "mimic": None if m is None else (
                m.get("joint"), float(m.get("multiplier", "1")), float(m.get("offset", "0"))),
        })
    free = [j for j in joints if j["mimic"] is None]
    by_name = {j["name"]: j for j in joints}
    # The leader's range that keeps each follower inside its limits.
    lo = {j["name"]: j["lower"] for j in free}
    hi = {j["name"]: j["upper"] for j in free}
    for j in joints:
        if j["mimic"]:
            leader, mu, off = j["mimic"]
            a, b = sorted(((j["lower"] - off) / mu, (j["upper"] - off) / mu))
            lo[leader], hi[leader] = max(lo[leader], a), min(hi[leader], b)
    rng = np.random.default_rng(5)
    tips = ["finger_a", "finger_b"]
    cases = []
    for _ in range(SAMPLES):
        q = {j["name"]: rng.uniform(lo[j["name"]], hi[j["name"]]) for j in free}
        val = dict(q)
        for j in joints:
            if j["mimic"]:
                leader, mu, off = j["mimic"]
                val[j["name"]] = mu * q[leader] + off
        poses = []
        for tip in tips:
            chain, link = [], tip
            while link != "base":
                j = next(j for j in joints if j["child"] == link)
                chain.append(j)
                link = j["parent"]
            t = np.eye(4)
            for j in reversed(chain):
                o = np.eye(4)
                o[:3, :3] = rpy(*j["rpy"])
                o[:3, 3] = j["xyz"]
                mo = np.eye(4)
                if j["type"] == "prismatic":
                    mo[:3, 3] = j["axis"] * val[j["name"]]
                else:
                    mo[:3, :3] = rot(j["axis"], val[j["name"]])
                t = t @ o @ mo
            poses.append(t.tolist())
        cases.append({"q": [q[j["name"]] for j in free], "poses": poses})
    out = {
        "generator": f"numpy {np.__version__} walk of mimic_arm.urdf",
        "joints": [j["name"] for j in free],
        "lower": [lo[j["name"]] for j in free],
        "upper": [hi[j["name"]] for j in free],
        "tips": tips,
        "cases": cases,
    }
    (DATA / "mimic_reference.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    dh_flip()
    mimic()
    print("wrote", ", ".join(p.name for p in sorted(DATA.glob("*"))))
