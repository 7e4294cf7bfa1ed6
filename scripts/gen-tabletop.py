#!/usr/bin/env python3
"""Writes the tabletop rearrangement scenes of the pure-TAMP scaling benchmark (issue 8):
a PR2, a long table with N blocks, and a small tray table all N blocks must end up on.

    python3 scripts/gen-tabletop.py      # writes scenes/tabletop-{3,5,8,12}.toml and two assets
"""
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"

TABLE = """<?xml version="1.0"?>
<!-- A free-standing table: the robot can reach it from its front (+x) side. Written by
     scripts/gen-tabletop.py. -->
<robot name="{name}">
  <link name="legs">
    <visual><origin xyz="0 0 {leg_z}" rpy="0 0 0"/><geometry><box size="{lx} {ly} {leg_h}"/></geometry><material name="legs"><color rgba="0.55 0.42 0.30 1"/></material></visual>
    <collision><origin xyz="0 0 {leg_z}" rpy="0 0 0"/><geometry><box size="{lx} {ly} {leg_h}"/></geometry></collision>
  </link>
  <link name="top">
    <visual><origin xyz="0 0 {top_z}" rpy="0 0 0"/><geometry><box size="{sx} {sy} 0.04"/></geometry><material name="top"><color rgba="{rgba}"/></material></visual>
    <collision><origin xyz="0 0 {top_z}" rpy="0 0 0"/><geometry><box size="{sx} {sy} 0.04"/></geometry></collision>
  </link>
  <joint name="top_joint" type="fixed">
    <parent link="legs"/><child link="top"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""

BLOCK = """<?xml version="1.0"?>
<!-- A 5 x 5 x 9 cm block, frame at its bottom centre. Written by scripts/gen-tabletop.py. -->
<robot name="block">
  <link name="block">
    <visual><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.09"/></geometry><material name="block"><color rgba="0.85 0.25 0.2 1"/></material></visual>
    <collision><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.09"/></geometry></collision>
  </link>
</robot>
"""

def table(name, sx, sy, height, rgba):
    # Legs are a block set back from the front edge so the base can come close.
    return TABLE.format(name=name, sx=sx, sy=sy, top_z=height - 0.02, lx=sx - 0.2, ly=sy - 0.1,
                        leg_h=height - 0.04, leg_z=(height - 0.04) / 2, rgba=rgba)

def scene(n):
    lines = [
        f"# Tabletop rearrangement with {n} blocks (issue 8's pure-TAMP scaling benchmark): every",
        "# block must end on the tray. Written by scripts/gen-tabletop.py; see scenes/README.md.",
        f'name = "tabletop-{n}"',
        f'description = "move {n} blocks from the table onto the small tray"',
        'robot = "robots/pr2.toml"',
        'default_variant = "dual"',
        "",
        "[robot_start]",
        "base = [1.6, 0.0, 3.14159265]",
        "torso = 0.3",
        "",
        "[camera]",
        "eye = [-1.3, -1.4, 2.3]",
        "target = [0.7, 0.4, 0.7]",
        "fov_y_deg = 50.0",
        "width = 1024",
        "height = 640",
        "",
        "[[body]]",
        'name = "table"',
        'asset = "assets/table.urdf"',
        "xyz = [0.5, 0.0, 0.0]",
        "",
        "[[body]]",
        'name = "tray"',
        'asset = "assets/tray_table.urdf"',
        "xyz = [0.45, 1.0, 0.0]",
        "",
    ]
    cols = 4
    for i in range(n):
        r, c = divmod(i, cols)
        x = 0.12 - 0.14 * r
        y = -0.33 + 0.22 * c
        lines += [
            "[[body]]",
            f'name = "block-{i + 1}"',
            'asset = "assets/block.urdf"',
            "movable = true",
            'on = "table"',
            f"at = [{x:.2f}, {y:.2f}]",
            "",
        ]
    lines += [
        "[[object]]",
        'name = "table"',
        'body = "table"',
        'link = "top"',
        'roles = ["surface"]',
        "",
        "[[object]]",
        'name = "tray"',
        'body = "tray"',
        'link = "top"',
        'roles = ["surface"]',
        "",
    ]
    for i in range(n):
        lines += ["[[object]]", f'name = "block-{i + 1}"', f'body = "block-{i + 1}"', 'roles = ["movable"]', ""]
    lines += [
        "[variant.dual]",
        'arms = ["left", "right"]',
        "",
        "[variant.single]",
        'arms = ["left"]',
        "",
    ]
    return "\n".join(lines)

def main():
    (SCENES / "assets" / "table.urdf").write_text(table("table", 0.6, 1.0, 0.74, "0.80 0.78 0.72 1"))
    # The tray: 0.36 x 0.36 m, so 12 blocks of 5 cm fit with little room to spare.
    (SCENES / "assets" / "tray_table.urdf").write_text(table("tray_table", 0.36, 0.36, 0.74, "0.35 0.55 0.75 1"))
    (SCENES / "assets" / "block.urdf").write_text(BLOCK)
    for n in (3, 5, 8, 12):
        (SCENES / f"tabletop-{n}.toml").write_text(scene(n))

if __name__ == "__main__":
    main()
