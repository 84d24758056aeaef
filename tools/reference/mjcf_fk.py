#!/usr/bin/env python3
"""Reference poses of the shipped MJCF models from the `mujoco` Python package.

Writes crates/swarmik/tests/data/mjcf_fk_reference.json: for each model, the joint names in
qpos order, random joint vectors inside the ranges, and the world pose (position, row-major
rotation) of each tip (a body, or a site as `site:NAME`) computed by mujoco.mj_kinematics.
The tests read the JSON, so CI needs no mujoco.

    python3 -m venv tools/reference/.venv
    tools/reference/.venv/bin/pip install -r tools/reference/requirements.txt
    tools/reference/.venv/bin/python tools/reference/mjcf_fk.py
"""
import json
import pathlib

import mujoco
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODELS = [
    ("robots/mjcf/ur5e_like.xml", ["site:attachment_site", "wrist_3_link"]),
    ("robots/mjcf/panda_like.xml", ["site:tcp", "left_finger", "right_finger"]),
    ("crates/swarmik/tests/data/mjcf_features.xml", ["site:tip", "site:tip2", "l3"]),
]
SAMPLES = 25


def pose(m, d, tip):
    if tip.startswith("site:"):
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, tip[5:])
        return d.site_xpos[i].tolist(), d.site_xmat[i].tolist()
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, tip)
    return d.xpos[i].tolist(), d.xmat[i].tolist()


def main():
    rng = np.random.default_rng(20261217)
    out = {"generator": f"mujoco {mujoco.__version__}", "models": []}
    for path, tips in MODELS:
        m = mujoco.MjModel.from_xml_path(str(ROOT / path))
        d = mujoco.MjData(m)
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
        lo = np.where(m.jnt_limited, m.jnt_range[:, 0], -np.pi)
        hi = np.where(m.jnt_limited, m.jnt_range[:, 1], np.pi)
        cases = []
        for k in range(SAMPLES):
            q = lo + (hi - lo) * rng.random(m.njnt) if k else np.clip(np.zeros(m.njnt), lo, hi)
            d.qpos[:] = q
            mujoco.mj_kinematics(m, d)
            cases.append({
                "q": q.tolist(),
                "poses": [dict(zip(("p", "r"), pose(m, d, t))) for t in tips],
            })
        out["models"].append({
            "file": path, "tips": tips, "joints": names,
            "lower": lo.tolist(), "upper": hi.tolist(), "cases": cases,
        })
    dest = ROOT / "crates/swarmik/tests/data/mjcf_fk_reference.json"
    dest.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {dest.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
