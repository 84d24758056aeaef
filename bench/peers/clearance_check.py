#!/usr/bin/env python3
"""Independent clearance check of swarmik's collision-free answers with python-fcl (FCL).

Reads the robot's URDF (<collision> boxes, cylinders, spheres), the scene TOML, the
allowed-collision file and the answers written by
`swarmik bench ik --scene ... --write-answers FILE`; computes every link pose by its own FK
(URDF joint origins and axes) and the signed distance of every checked pair with FCL; fails
(exit 1) if any answer swarmik called a success is closer than the clearance.

    clearance_check.py --urdf robots/urdf/ur5_collision.urdf --base base_link --tip tool0 \
        --scene robots/scenes/ur5_table.toml --acm ur5.acm.toml --answers answers.jsonl
"""
import argparse
import json
import math
import sys
import tomllib
import xml.etree.ElementTree as ET

import fcl
import numpy as np


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def transform(xyz, rpy):
    t = np.eye(4)
    t[:3, :3] = rpy_matrix(*rpy)
    t[:3, 3] = xyz
    return t


def axis_angle(axis, q):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = np.eye(4)
    t[:3, :3] = np.eye(3) + math.sin(q) * k + (1 - math.cos(q)) * (k @ k)
    return t


def floats(s, default):
    return [float(v) for v in s.split()] if s else default


def origin_of(el):
    o = el.find("origin")
    if o is None:
        return transform([0, 0, 0], [0, 0, 0])
    return transform(floats(o.get("xyz"), [0, 0, 0]), floats(o.get("rpy"), [0, 0, 0]))


def geometry(g, what):
    (shape,) = list(g)
    if shape.tag == "box":
        return fcl.Box(*floats(shape.get("size"), None))
    if shape.tag == "sphere":
        return fcl.Sphere(float(shape.get("radius")))
    if shape.tag == "cylinder":
        return fcl.Cylinder(float(shape.get("radius")), float(shape.get("length")))
    sys.exit(f"{what}: shape <{shape.tag}> is not supported by this check")


class Robot:
    def __init__(self, path, base, tip):
        root = ET.parse(path).getroot()
        self.joints = {j.find("child").get("link"): j for j in root.findall("joint")}
        self.links = {l.get("name"): l for l in root.findall("link")}
        # The moving joints base -> tip, base first: swarmik's joint order for one tip.
        path_links, cur = [], tip
        while cur != base:
            path_links.append(cur)
            cur = self.joints[cur].find("parent").get("link")
        self.order = [self.joints[l].get("name") for l in reversed(path_links)
                      if self.joints[l].get("type") != "fixed"]
        self.base = base
        self.shapes = {}
        for name, l in self.links.items():
            shapes = []
            for k, c in enumerate(l.findall("collision")):
                shapes.append((origin_of(c), geometry(c.find("geometry"), f"link {name} collision {k + 1}")))
            if shapes:
                self.shapes[name] = shapes

    def link_pose(self, link, q, cache):
        if link in cache:
            return cache[link]
        if link == self.base:
            cache[link] = np.eye(4)
            return cache[link]
        j = self.joints.get(link)
        if j is None:
            return None
        parent = self.link_pose(j.find("parent").get("link"), q, cache)
        if parent is None:
            return None
        t = parent @ origin_of(j)
        kind = j.get("type")
        if kind != "fixed":
            if j.get("name") not in self.order:
                return None
            v = q[self.order.index(j.get("name"))]
            ax = floats(j.find("axis").get("xyz") if j.find("axis") is not None else None, [1, 0, 0])
            if kind == "prismatic":
                m = np.eye(4)
                m[:3, 3] = np.asarray(ax) / np.linalg.norm(ax) * v
                t = t @ m
            else:
                t = t @ axis_angle(ax, v)
        cache[link] = t
        return t


def fcl_object(shape, t):
    return fcl.CollisionObject(shape, fcl.Transform(t[:3, :3], t[:3, 3]))


def signed_distance(a, b):
    req = fcl.DistanceRequest(enable_signed_distance=True)
    res = fcl.DistanceResult()
    return fcl.distance(a, b, req, res)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--urdf", required=True)
    ap.add_argument("--base", required=True)
    ap.add_argument("--tip", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--acm", help="allowed-collision file (self-collision checked when given)")
    ap.add_argument("--answers", required=True)
    ap.add_argument("--clearance", type=float, default=0.0)
    ap.add_argument("--slack", type=float, default=1e-9, help="distance slack for the verdict")
    a = ap.parse_args()
    robot = Robot(a.urdf, a.base, a.tip)
    scene = tomllib.load(open(a.scene, "rb"))
    obstacles = []
    for o in scene.get("obstacle", []):
        size = o.get("size", [])
        shape = {"box": lambda: fcl.Box(*size), "sphere": lambda: fcl.Sphere(size[0]),
                 "cylinder": lambda: fcl.Cylinder(size[0], size[1]),
                 "capsule": lambda: fcl.Capsule(size[0], size[1])}.get(o["shape"])
        if shape is None:
            sys.exit(f"obstacle {o['name']}: shape {o['shape']} is not supported by this check")
        t = transform(o.get("xyz", [0, 0, 0]), o.get("rpy", [0, 0, 0]))
        obstacles.append((o["name"], fcl_object(shape(), t), set(o.get("allow", []))))
    allowed = None
    if a.acm:
        acm = tomllib.load(open(a.acm, "rb"))
        allowed = {frozenset(p["links"]) for p in acm.get("allow", [])}
    claimed = bad = 0
    worst = math.inf
    for line in open(a.answers):
        ans = json.loads(line)
        q = ans["joints"]
        cache = {}
        objs = {}
        for link, shapes in robot.shapes.items():
            t = robot.link_pose(link, q, cache)
            if t is not None:
                objs[link] = [fcl_object(s, t @ o) for o, s in shapes]
        d_min, pair = math.inf, None
        for link, parts in objs.items():
            for name, obj, allow in obstacles:
                if link in allow:
                    continue
                for p in parts:
                    d = signed_distance(p, obj)
                    if d < d_min:
                        d_min, pair = d, (link, name)
        if allowed is not None:
            names = list(objs)
            for i, la in enumerate(names):
                for lb in names[i + 1:]:
                    if frozenset((la, lb)) in allowed:
                        continue
                    for pa in objs[la]:
                        for pb in objs[lb]:
                            d = signed_distance(pa, pb)
                            if d < d_min:
                                d_min, pair = d, (la, lb)
        if ans.get("claimed"):
            claimed += 1
            worst = min(worst, d_min)
            if d_min < a.clearance - a.slack:
                bad += 1
                print(f"answer {ans['index']}: FCL clearance {d_min:.6g} between {pair} < {a.clearance}")
    print(f"{claimed} claimed successes checked by FCL; {bad} closer than the clearance "
          f"{a.clearance}; smallest FCL clearance among them {worst:.6g}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
