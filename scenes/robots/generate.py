#!/usr/bin/env python3
"""Writes pr2.urdf and rummy.urdf (run from this folder: `python3 generate.py`).

Both robots share one joint naming scheme (PR2's) and one structure: a planar base
(base_x_joint, base_y_joint prismatic + base_theta_joint continuous through dummy links),
a prismatic torso lift, a pan/tilt head and two 7-DoF arms with parallel grippers.

PR2 numbers: joint origins, axes and limits are the published pr2_description values
(torso lift 0..0.33 m, shoulder pan/lift, upper-arm roll, elbow flex, forearm roll,
wrist flex, wrist roll; tool frame 0.18 m past the palm). The published collision geometry
is meshes; the primitives below are fitted by hand to those meshes' bounding dimensions
(capsules where the link is round, boxes where it is square). The laser tilt stage is fixed.
The gripper is modelled as a parallel gripper (two prismatic fingers, the right mimicking
the left; `l_gripper_l_finger_joint` is half the opening, 0..0.045 m).

Rummy: our own dual-arm design with the same names, arm links ~1.4x longer (reach from the
shoulder 1.40 m vs PR2's 1.00 m), a taller torso lift (0..0.5 m) and slimmer links.
"""

import math

PI2 = math.pi / 2


def f(*v):
    return " ".join(f"{x:.6g}" for x in v)


class Urdf:
    def __init__(self, name):
        self.name = name
        self.out = [f'<?xml version="1.0"?>', f'<robot name="{name}">']
        self.materials = {}

    def material(self, name, rgba):
        self.out.append(f'  <material name="{name}"><color rgba="{f(*rgba)}"/></material>')

    def link(self, name, shapes=(), material=None):
        """shapes: list of (kind, dims, xyz, rpy)"""
        if not shapes:
            self.out.append(f'  <link name="{name}"/>')
            return
        self.out.append(f'  <link name="{name}">')
        for kind, dims, xyz, rpy in shapes:
            geo = {
                "box": lambda d: f'<box size="{f(*d)}"/>',
                "cylinder": lambda d: f'<cylinder radius="{f(d[0])}" length="{f(d[1])}"/>',
                "capsule": lambda d: f'<capsule radius="{f(d[0])}" length="{f(d[1])}"/>',
                "sphere": lambda d: f'<sphere radius="{f(d[0])}"/>',
            }[kind](dims)
            origin = f'<origin xyz="{f(*xyz)}" rpy="{f(*rpy)}"/>'
            mat = f'<material name="{material}"/>' if material else ""
            self.out.append(f"    <visual>{origin}<geometry>{geo}</geometry>{mat}</visual>")
            self.out.append(f"    <collision>{origin}<geometry>{geo}</geometry></collision>")
        self.out.append("  </link>")

    def joint(self, name, kind, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=None,
              limits=None, mimic=None):
        s = [f'  <joint name="{name}" type="{kind}">',
             f'    <parent link="{parent}"/><child link="{child}"/>',
             f'    <origin xyz="{f(*xyz)}" rpy="{f(*rpy)}"/>']
        if axis is not None:
            s.append(f'    <axis xyz="{f(*axis)}"/>')
        if limits is not None:
            s.append(f'    <limit lower="{limits[0]!r}" upper="{limits[1]!r}" '
                     f'effort="{limits[2]}" velocity="{limits[3]}"/>')
        elif kind == "continuous":
            s.append('    <limit effort="30" velocity="3.6"/>')
        if mimic is not None:
            s.append(f'    <mimic joint="{mimic}" multiplier="1" offset="0"/>')
        s.append("  </joint>")
        self.out.extend(s)

    def write(self, path):
        self.out.append("</robot>")
        with open(path, "w") as fh:
            fh.write("\n".join(self.out) + "\n")


def capsule_x(x0, x1, r, y=0.0, z=0.0):
    """A capsule along link x covering x0..x1 (caps included)."""
    return ("capsule", (r, max(x1 - x0 - 2 * r, 0.0)), ((x0 + x1) / 2, y, z), (0, PI2, 0))


def box_span(lo, hi):
    size = [h - l for l, h in zip(lo, hi)]
    centre = [(l + h) / 2 for l, h in zip(lo, hi)]
    return ("box", size, centre, (0, 0, 0))


def robot(name, p):
    u = Urdf(name)
    for m, c in p["materials"].items():
        u.material(m, c)
    # Planar base: x, y prismatic + yaw continuous through dummy links.
    u.link("world")
    u.link("base_x_link")
    u.link("base_y_link")
    u.joint("base_x_joint", "prismatic", "world", "base_x_link", axis=(1, 0, 0),
            limits=(-50, 50, 1000, 1.0))
    u.joint("base_y_joint", "prismatic", "base_x_link", "base_y_link", axis=(0, 1, 0),
            limits=(-50, 50, 1000, 1.0))
    u.link("base_footprint")
    u.joint("base_theta_joint", "continuous", "base_y_link", "base_footprint", axis=(0, 0, 1))
    u.link("base_link", p["base_shapes"], "Base")
    u.joint("base_footprint_joint", "fixed", "base_footprint", "base_link", xyz=(0, 0, p["base_z"]))
    u.link("torso_lift_link", p["torso_shapes"], "Body")
    u.joint("torso_lift_joint", "prismatic", "base_link", "torso_lift_link", xyz=p["torso_xyz"],
            axis=(0, 0, 1), limits=(0.0, p["torso_max"], 10000, 0.013))
    u.link("head_pan_link", p["head_pan_shapes"], "Body")
    u.joint("head_pan_joint", "revolute", "torso_lift_link", "head_pan_link",
            xyz=p["head_pan_xyz"], axis=(0, 0, 1), limits=(-3.007, 3.007, 6, 6))
    u.link("head_tilt_link", p["head_tilt_shapes"], "Head")
    u.joint("head_tilt_joint", "revolute", "head_pan_link", "head_tilt_link", xyz=(0.068, 0, 0),
            axis=(0, 1, 0), limits=(-0.471238, 1.39626, 100, 5))
    if p.get("laser_shapes"):
        u.link("laser_tilt_mount_link", p["laser_shapes"], "Dark")
        u.joint("laser_tilt_mount_joint", "fixed", "torso_lift_link", "laser_tilt_mount_link",
                xyz=(0.09893, 0, 0.227))
    for side, s in (("l", 1), ("r", -1)):
        a = p["arm"]
        pan_lim = (-0.714601836603, 2.2853981634) if s > 0 else (-2.2853981634, 0.714601836603)
        roll_lim = (-0.8, 3.9) if s > 0 else (-3.9, 0.8)
        u.link(f"{side}_shoulder_pan_link", a["pan_shapes"], "Arm")
        u.joint(f"{side}_shoulder_pan_joint", "revolute", "torso_lift_link",
                f"{side}_shoulder_pan_link", xyz=(0, s * a["shoulder_y"], a["shoulder_z"]),
                axis=(0, 0, 1), limits=(*pan_lim, 30, 2.088))
        u.link(f"{side}_shoulder_lift_link", a["lift_shapes"], "Arm")
        u.joint(f"{side}_shoulder_lift_joint", "revolute", f"{side}_shoulder_pan_link",
                f"{side}_shoulder_lift_link", xyz=(a["lift_x"], 0, 0), axis=(0, 1, 0),
                limits=(-0.5236, 1.3963, 30, 2.082))
        u.link(f"{side}_upper_arm_roll_link")
        u.joint(f"{side}_upper_arm_roll_joint", "revolute", f"{side}_shoulder_lift_link",
                f"{side}_upper_arm_roll_link", axis=(1, 0, 0), limits=(*roll_lim, 30, 3.27))
        u.link(f"{side}_upper_arm_link", a["upper_shapes"], "Arm2")
        u.joint(f"{side}_upper_arm_joint", "fixed", f"{side}_upper_arm_roll_link",
                f"{side}_upper_arm_link")
        u.link(f"{side}_elbow_flex_link", a["elbow_shapes"], "Arm")
        u.joint(f"{side}_elbow_flex_joint", "revolute", f"{side}_upper_arm_link",
                f"{side}_elbow_flex_link", xyz=(a["upper_x"], 0, 0), axis=(0, 1, 0),
                limits=(-2.3213, 0.0, 30, 3.3))
        u.link(f"{side}_forearm_roll_link", a["forearm_roll_shapes"], "Arm")
        u.joint(f"{side}_forearm_roll_joint", "continuous", f"{side}_elbow_flex_link",
                f"{side}_forearm_roll_link", axis=(1, 0, 0))
        u.link(f"{side}_forearm_link", a["forearm_shapes"], "Arm2")
        u.joint(f"{side}_forearm_joint", "fixed", f"{side}_forearm_roll_link",
                f"{side}_forearm_link")
        u.link(f"{side}_wrist_flex_link", a["wrist_shapes"], "Arm")
        u.joint(f"{side}_wrist_flex_joint", "revolute", f"{side}_forearm_link",
                f"{side}_wrist_flex_link", xyz=(a["forearm_x"], 0, 0), axis=(0, 1, 0),
                limits=(-2.18, 0.0, 10, 3.078))
        u.link(f"{side}_wrist_roll_link")
        u.joint(f"{side}_wrist_roll_joint", "continuous", f"{side}_wrist_flex_link",
                f"{side}_wrist_roll_link", axis=(1, 0, 0))
        u.link(f"{side}_gripper_palm_link", [box_span((0.029, -0.05, -0.024),
                                                      (0.125, 0.05, 0.024))], "Dark")
        u.joint(f"{side}_gripper_palm_joint", "fixed", f"{side}_wrist_roll_link",
                f"{side}_gripper_palm_link")
        u.link(f"{side}_gripper_tool_frame")
        u.joint(f"{side}_gripper_tool_joint", "fixed", f"{side}_gripper_palm_link",
                f"{side}_gripper_tool_frame", xyz=(0.18, 0, 0))
        # Parallel fingers: each slides sideways by half the opening.
        finger = lambda y: [box_span((0.125, min(0, y), -0.02), (0.20, max(0, y), 0.02))]
        u.link(f"{side}_gripper_l_finger_link", finger(0.018), "Dark")
        u.joint(f"{side}_gripper_l_finger_joint", "prismatic", f"{side}_gripper_palm_link",
                f"{side}_gripper_l_finger_link", axis=(0, 1, 0), limits=(0.0, 0.045, 1000, 0.2))
        u.link(f"{side}_gripper_r_finger_link", finger(-0.018), "Dark")
        u.joint(f"{side}_gripper_r_finger_joint", "prismatic", f"{side}_gripper_palm_link",
                f"{side}_gripper_r_finger_link", axis=(0, -1, 0), limits=(0.0, 0.045, 1000, 0.2),
                mimic=f"{side}_gripper_l_finger_joint")
    return u


PR2 = dict(
    materials={"Base": (0.85, 0.85, 0.85, 1), "Body": (0.75, 0.75, 0.78, 1),
               "Head": (0.3, 0.3, 0.35, 1), "Arm": (0.55, 0.57, 0.62, 1),
               "Arm2": (0.9, 0.9, 0.92, 1), "Dark": (0.15, 0.15, 0.17, 1)},
    base_z=0.051,
    # Mesh base_L spans x, y +-0.334, z 0..0.656: the wheeled base plus the fixed spine sleeve.
    base_shapes=[box_span((-0.334, -0.334, 0.0), (0.334, 0.334, 0.30)),
                 box_span((-0.33, -0.24, 0.30), (0.04, 0.24, 0.656))],
    torso_xyz=(-0.05, 0, 0.739675), torso_max=0.33,
    # Mesh torso_lift_L spans x -0.288..0.112, y +-0.264, z -0.506..0.314; the outer y and
    # front x belong to the shoulder mounts, covered by the shoulder pan capsules.
    torso_shapes=[box_span((-0.288, -0.20, -0.506), (0.05, 0.20, 0.314))],
    head_pan_xyz=(-0.01707, 0, 0.38145),
    head_pan_shapes=[box_span((-0.113, -0.16, -0.066), (0.145, 0.16, 0.079))],
    head_tilt_shapes=[box_span((-0.183, -0.147, 0.046), (0.081, 0.147, 0.155))],
    laser_shapes=[box_span((-0.063, -0.081, -0.058), (0.058, 0.081, 0.065))],
    arm=dict(
        shoulder_y=0.188, shoulder_z=0.0, lift_x=0.1, upper_x=0.4, forearm_x=0.321,
        # shoulder_pan mesh: r 0.127 about z, z -0.491..0.142.
        pan_shapes=[("capsule", (0.127, 0.633 - 0.254), (0, 0, -0.1745), (0, 0, 0))],
        # shoulder_lift mesh: x -0.127..0.122, y +-0.077, z +-0.127.
        lift_shapes=[box_span((-0.127, -0.077, -0.127), (0.122, 0.077, 0.127))],
        # upper_arm mesh: x -0.052..0.484, y +-0.077, z -0.086..0.083.
        upper_shapes=[capsule_x(-0.052, 0.484, 0.082)],
        # elbow_flex mesh: x -0.080..0.093, y +-0.047, z +-0.080.
        elbow_shapes=[box_span((-0.08, -0.047, -0.08), (0.093, 0.047, 0.08))],
        # forearm_roll mesh: x -0.024..0.107, r 0.041.
        forearm_roll_shapes=[capsule_x(-0.024, 0.107, 0.042)],
        # forearm mesh: x 0.095..0.357, y +-0.060, z -0.054..0.066.
        forearm_shapes=[capsule_x(0.095, 0.357, 0.065, z=0.006)],
        # wrist_flex mesh: x -0.037..0.028, y +-0.021, z -0.041..0.037.
        wrist_shapes=[box_span((-0.037, -0.021, -0.041), (0.028, 0.021, 0.037))],
    ),
)

RUMMY = dict(
    materials={"Base": (0.25, 0.27, 0.3, 1), "Body": (0.9, 0.55, 0.15, 1),
               "Head": (0.2, 0.2, 0.22, 1), "Arm": (0.95, 0.65, 0.2, 1),
               "Arm2": (0.85, 0.85, 0.85, 1), "Dark": (0.12, 0.12, 0.14, 1)},
    base_z=0.04,
    base_shapes=[box_span((-0.30, -0.28, 0.0), (0.30, 0.28, 0.26)),
                 ("cylinder", (0.16, 0.45), (-0.12, 0, 0.485), (0, 0, 0))],
    torso_xyz=(-0.12, 0, 0.82), torso_max=0.5,
    torso_shapes=[box_span((-0.14, -0.15, -0.40), (0.12, 0.15, 0.22))],
    head_pan_xyz=(0.0, 0, 0.30),
    head_pan_shapes=[("cylinder", (0.05, 0.1), (0, 0, 0), (0, 0, 0))],
    head_tilt_shapes=[box_span((-0.06, -0.12, 0.03), (0.08, 0.12, 0.13))],
    laser_shapes=None,
    arm=dict(
        shoulder_y=0.21, shoulder_z=0.1, lift_x=0.14, upper_x=0.60, forearm_x=0.48,
        pan_shapes=[("capsule", (0.08, 0.10), (0, 0, -0.03), (0, 0, 0))],
        lift_shapes=[("sphere", (0.085,), (0, 0, 0), (0, 0, 0))],
        upper_shapes=[capsule_x(0.02, 0.66, 0.065)],
        elbow_shapes=[("sphere", (0.07,), (0, 0, 0), (0, 0, 0))],
        forearm_roll_shapes=[capsule_x(0.0, 0.12, 0.05)],
        forearm_shapes=[capsule_x(0.10, 0.50, 0.052)],
        wrist_shapes=[box_span((-0.035, -0.025, -0.04), (0.03, 0.025, 0.04))],
    ),
)

if __name__ == "__main__":
    robot("pr2", PR2).write("pr2.urdf")
    robot("rummy", RUMMY).write("rummy.urdf")
