#!/usr/bin/env python3
"""Writes the kitchen assets as URDF (run from this folder: `python3 generate.py`).

Every asset frame sits on the floor (or, for small objects, at the bottom centre) with +x
pointing out of the asset's front, towards where the robot stands. Primitive geometry only;
each link's visual and collision geometry are the same shapes.
"""

import math

PI2 = math.pi / 2


def f(*v):
    return " ".join(f"{x:.6g}" for x in v)


def box(lo, hi):
    return ("box", [h - l for l, h in zip(lo, hi)], [(l + h) / 2 for l, h in zip(lo, hi)], (0, 0, 0))


def cyl(r, z0, z1, x=0.0, y=0.0, rpy=(0, 0, 0)):
    return ("cylinder", (r, z1 - z0), (x, y, (z0 + z1) / 2), rpy)


def geo(kind, d):
    return {
        "box": lambda: f'<box size="{f(*d)}"/>',
        "cylinder": lambda: f'<cylinder radius="{f(d[0])}" length="{f(d[1])}"/>',
        "capsule": lambda: f'<capsule radius="{f(d[0])}" length="{f(d[1])}"/>',
        "sphere": lambda: f'<sphere radius="{f(d[0])}"/>',
    }[kind]()


class Asset:
    def __init__(self, name):
        self.lines = [f'<?xml version="1.0"?>', f'<robot name="{name}">']

    def link(self, name, rgba=None, shapes=()):
        if not shapes:
            self.lines.append(f'  <link name="{name}"/>')
            return
        self.lines.append(f'  <link name="{name}">')
        for kind, d, xyz, rpy in shapes:
            o = f'<origin xyz="{f(*xyz)}" rpy="{f(*rpy)}"/>'
            g = geo(kind, d)
            m = f'<material name="{name}_color"><color rgba="{f(*rgba)}"/></material>'
            self.lines.append(f"    <visual>{o}<geometry>{g}</geometry>{m}</visual>")
            self.lines.append(f"    <collision>{o}<geometry>{g}</geometry></collision>")
        self.lines.append("  </link>")

    def joint(self, name, kind, parent, child, xyz=(0, 0, 0), axis=(0, 0, 1), lim=None):
        self.lines.append(f'  <joint name="{name}" type="{kind}">')
        self.lines.append(f'    <parent link="{parent}"/><child link="{child}"/>')
        self.lines.append(f'    <origin xyz="{f(*xyz)}" rpy="0 0 0"/>')
        if kind != "fixed":
            self.lines.append(f'    <axis xyz="{f(*axis)}"/>')
            self.lines.append(f'    <limit lower="{lim[0]}" upper="{lim[1]}" effort="10" velocity="1"/>')
        self.lines.append("  </joint>")

    def write(self, path):
        self.lines.append("</robot>")
        open(path, "w").write("\n".join(self.lines) + "\n")


WHITE = (0.93, 0.93, 0.9, 1)
STEEL = (0.72, 0.74, 0.76, 1)
WOOD = (0.62, 0.45, 0.28, 1)
TOP = (0.35, 0.33, 0.32, 1)
DARK = (0.12, 0.12, 0.13, 1)
HANDLE = (0.25, 0.25, 0.27, 1)
H_COUNTER = 0.90


def counter(name, width, depth=0.65):
    a = Asset(name)
    d, w = depth / 2, width / 2
    a.link("base", WOOD, [box((-d, -w, 0), (d - 0.03, w, H_COUNTER - 0.04))])
    a.link("top", TOP, [box((-d, -w, H_COUNTER - 0.04), (d, w, H_COUNTER))])
    a.joint("top_joint", "fixed", "base", "top")
    return a


def fridge():
    a = Asset("fridge")
    D, W, H, t = 0.75, 0.80, 1.80, 0.04
    d, w = D / 2, W / 2
    a.link("body", WHITE, [
        box((-d, -w, 0), (-d + t, w, H)),            # back
        box((-d, -w, 0), (d, -w + t, H)),            # side (hinge side)
        box((-d, w - t, 0), (d, w, H)),              # side
        box((-d, -w, H - t), (d, w, H)),             # top
        box((-d, -w, 0), (d, w, 0.30)),              # bottom compartment
    ])
    # The shelf at counter height: a top grasp of what lies on it (the only grasp that can put
    # the chicken leg down into the pot) is within the arm's reach from outside the door.
    a.link("shelf", (0.85, 0.9, 0.95, 1), [box((-d + t, -w + t, 0.88), (d - 0.06, w - t, 0.90))])
    a.joint("shelf_joint", "fixed", "body", "shelf")
    # Door hinged on the -y front edge; positive angles swing it out towards +x.
    a.link("door", WHITE, [box((0.0, 0.0, 0.02), (0.05, W, H - 0.02))])
    a.joint("door_joint", "revolute", "body", "door", xyz=(d, -w, 0), axis=(0, 0, -1), lim=(0, 1.75))
    a.link("door_handle", HANDLE, [box((0.05, W - 0.10, 0.95), (0.08, W - 0.07, 1.35))])
    a.joint("door_handle_joint", "fixed", "door", "door_handle")
    return a


def cabinet():
    a = Asset("cabinet")
    D, W, H, t = 0.40, 0.80, 0.50, 0.02
    d, w = D / 2, W / 2
    a.link("body", WOOD, [
        box((-d, -w, 0), (-d + t, w, H)),
        box((-d, -w, 0), (d, -w + t, H)),
        box((-d, w - t, 0), (d, w, H)),
        box((-d, -w, H - t), (d, w, H)),
        box((-d, -w, 0), (d, w, t)),
    ])
    half = W / 2
    a.link("left_door", (0.7, 0.52, 0.33, 1), [box((0.0, 0.0, t), (t, half - 0.004, H - t))])
    a.joint("left_door_joint", "revolute", "body", "left_door", xyz=(d, -w, 0), axis=(0, 0, -1),
            lim=(0, 1.75))
    a.link("left_handle", HANDLE, [box((t, half - 0.06, 0.15), (t + 0.03, half - 0.04, 0.35))])
    a.joint("left_handle_joint", "fixed", "left_door", "left_handle")
    a.link("right_door", (0.7, 0.52, 0.33, 1), [box((0.0, -(half - 0.004), t), (t, 0.0, H - t))])
    a.joint("right_door_joint", "revolute", "body", "right_door", xyz=(d, w, 0), axis=(0, 0, 1),
            lim=(0, 1.75))
    a.link("right_handle", HANDLE, [box((t, -(half - 0.04), 0.15), (t + 0.03, -(half - 0.06), 0.35))])
    a.joint("right_handle_joint", "fixed", "right_door", "right_handle")
    return a


def stove():
    a = Asset("stove")
    D, W = 0.65, 0.80
    d, w = D / 2, W / 2
    a.link("body", (0.2, 0.2, 0.22, 1), [box((-d, -w, 0), (d, w, H_COUNTER))])
    for side, y in (("left", -0.2), ("right", 0.2)):
        a.link(f"{side}_burner", (0.55, 0.1, 0.05, 1), [cyl(0.11, H_COUNTER, H_COUNTER + 0.012)])
        a.joint(f"{side}_burner_joint", "fixed", "body", f"{side}_burner", xyz=(0.02, y, 0))
        # Knob on the front face, turned about x; the lever shows its angle.
        a.link(f"{side}_knob", (0.85, 0.85, 0.85, 1), [
            cyl(0.028, 0.0, 0.03, rpy=(0, PI2, 0)) [:2] + ((0.015, 0, 0), (0, PI2, 0)),
            box((0.02, -0.008, -0.005), (0.045, 0.008, 0.035)),
        ])
        a.joint(f"{side}_knob_joint", "revolute", "body", f"{side}_knob", xyz=(d, y, 0.80),
                axis=(1, 0, 0), lim=(0, 1.57))
    return a


def sink():
    a = Asset("sink")
    D, W = 0.65, 1.00
    d, w = D / 2, W / 2
    # A small basin near the front (the robot must reach into it from outside the counter),
    # the faucet column just behind it with its spout over the basin's back half.
    cx, bx, by, bottom = 0.10, 0.17, 0.22, 0.74
    a.link("body", WOOD, [box((-d, -w, 0), (d - 0.03, w, bottom - 0.02))])
    a.link("basin_bottom", STEEL, [box((cx - bx, -by, bottom - 0.02), (cx + bx, by, bottom))])
    a.joint("basin_bottom_joint", "fixed", "body", "basin_bottom")
    a.link("counter", TOP, [
        box((cx + bx, -w, bottom - 0.02), (d, w, H_COUNTER)),          # front rim
        box((-d, -w, bottom - 0.02), (cx - bx, w, H_COUNTER)),         # back
        box((cx - bx, -w, bottom - 0.02), (cx + bx, -by, H_COUNTER)),  # sides
        box((cx - bx, by, bottom - 0.02), (cx + bx, w, H_COUNTER)),
    ])
    a.joint("counter_joint", "fixed", "body", "counter")
    # Low enough that the lever is within the arm's reach from outside the counter, high
    # enough that the pot (lid on) lifts out of the basin under the spout.
    fx, top = -0.12, H_COUNTER + 0.22
    a.link("faucet", STEEL, [
        cyl(0.022, H_COUNTER, top, x=fx),
        box((fx, -0.018, top - 0.03), (0.02, 0.018, top + 0.01)),
        cyl(0.016, top - 0.06, top - 0.02, x=0.01),
    ])
    a.joint("faucet_joint", "fixed", "body", "faucet")
    # Single-lever handle on top of the faucet column, pointing at the robot when off.
    a.link("faucet_handle", STEEL, [
        cyl(0.022, 0.0, 0.06),
        box((0.0, -0.009, 0.045), (0.13, 0.009, 0.06)),
    ])
    a.joint("faucet_handle_joint", "revolute", "body", "faucet_handle",
            xyz=(fx, 0.0, top), axis=(0, 0, 1), lim=(0, 1.57))
    return a


def pot():
    a = Asset("pot")
    r, h, t = 0.12, 0.14, 0.01
    walls = []
    n = 12
    for i in range(n):
        ang = 2 * math.pi * i / n
        seg = 2 * r * math.tan(math.pi / n) + 0.002
        walls.append(("box", (t, seg, h - t), (math.cos(ang) * (r - t / 2), math.sin(ang) * (r - t / 2),
                                                t + (h - t) / 2), (0, 0, ang)))
    # Handles long enough that a hand on one clears the lid's overhang.
    walls.append(box((-0.015, r - 0.005, h - 0.04), (0.015, r + 0.055, h - 0.02)))
    walls.append(box((-0.015, -r - 0.055, h - 0.04), (0.015, -r + 0.005, h - 0.02)))
    a.link("body", (0.55, 0.58, 0.62, 1), walls)
    a.link("bottom", (0.4, 0.42, 0.45, 1), [cyl(r, 0.0, t)])
    a.joint("bottom_joint", "fixed", "body", "bottom")
    return a


def pot_lid():
    a = Asset("pot_lid")
    a.link("lid", (0.65, 0.68, 0.72, 1), [cyl(0.124, 0.0, 0.012), cyl(0.018, 0.012, 0.045)])
    return a


def chicken_leg():
    a = Asset("chicken_leg")
    a.link("leg", (0.80, 0.55, 0.30, 1), [
        ("capsule", (0.02, 0.08), (-0.03, 0, 0.02), (0, PI2, 0)),
        ("sphere", (0.04,), (0.05, 0, 0.04), (0, 0, 0)),
    ])
    return a


def shaker(name, body):
    a = Asset(name)
    a.link("shaker", body, [cyl(0.025, 0.0, 0.085), cyl(0.022, 0.085, 0.105)])
    return a


if __name__ == "__main__":
    counter("counter", 0.60).write("counter.urdf")
    counter("counter_wide", 0.90).write("counter_wide.urdf")
    fridge().write("fridge.urdf")
    cabinet().write("cabinet.urdf")
    stove().write("stove.urdf")
    sink().write("sink.urdf")
    pot().write("pot.urdf")
    pot_lid().write("pot_lid.urdf")
    chicken_leg().write("chicken_leg.urdf")
    shaker("salt_shaker", (0.95, 0.95, 0.97, 1)).write("salt_shaker.urdf")
    shaker("pepper_shaker", (0.18, 0.16, 0.15, 1)).write("pepper_shaker.urdf")
