"""Write the project's URDFs (``urdf/*.urdf``) from the geometry constants in ``teaming.sim``.

The committed URDFs are this script's output: ``python -m tools.make_urdf`` (from the
repository root) rewrites them, ``--check`` exits 1 if any differs. Shapes are
primitives only (box, cylinder, sphere, capsule) so proximity can mirror them in FCL.
Inertias are those of the link's main shape with the link's mass (FACTS.md where known).
"""

from __future__ import annotations

import argparse
import math
import sys
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from teaming.sim import human_body as human
from teaming.sim import herb_geometry as herb
from teaming.sim import world as lab

HALF_PI = math.pi / 2
GREY, DARK, SKIN, SHIRT, STAMP_RED, WOOD = (
    (0.75, 0.75, 0.78, 1), (0.25, 0.25, 0.28, 1), (0.87, 0.72, 0.6, 1), (0.3, 0.45, 0.7, 1),
    (0.8, 0.1, 0.1, 1), (0.62, 0.45, 0.3, 1))
LIGHT_MASS_KG = 0.001   # frames with no body of their own (tool points, shoulder axes)
JOINT_EFFORT_N_M = 100.0  # unused by the simulation: RobotConfig.motor_max_torque_n_m bounds the motors


def _num(value: float) -> str:
    text = f"{float(value):.10g}"
    return "0" if text == "-0" else text


def _vec(values: Sequence[float]) -> str:
    return " ".join(_num(v) for v in values)


@dataclass(frozen=True)
class Shape:
    """A primitive: ``kind`` in box/cylinder/sphere/capsule; ``size`` (x, y, z) for a box,
    (radius, length) for cylinders and capsules (along the shape's z; a capsule's
    length is its cylinder's, caps excluded), (radius,) for a sphere."""

    kind: str
    size: tuple[float, ...]
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def geometry(self, parent: ET.Element) -> None:
        geometry = ET.SubElement(parent, "geometry")
        if self.kind == "box":
            ET.SubElement(geometry, "box", size=_vec(self.size))
        elif self.kind == "sphere":
            ET.SubElement(geometry, "sphere", radius=_num(self.size[0]))
        else:
            ET.SubElement(geometry, self.kind, radius=_num(self.size[0]), length=_num(self.size[1]))

    def inertia(self, mass_kg: float) -> tuple[float, float, float]:
        """Principal moments (kg m^2) about the shape's centre, in the shape's frame."""
        if self.kind == "box":
            x, y, z = self.size
            return (mass_kg * (y * y + z * z) / 12, mass_kg * (x * x + z * z) / 12, mass_kg * (x * x + y * y) / 12)
        if self.kind == "sphere":
            moment = 0.4 * mass_kg * self.size[0] ** 2
            return (moment, moment, moment)
        radius, length = self.size
        if self.kind == "capsule":
            length += 2 * radius
        side = mass_kg * (3 * radius * radius + length * length) / 12
        return (side, side, mass_kg * radius * radius / 2)


@dataclass
class Link:
    name: str
    mass_kg: float
    shapes: list[Shape] = field(default_factory=list)
    colour: tuple[float, ...] = GREY


@dataclass
class Joint:
    name: str
    kind: str
    parent: str
    child: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    limits: tuple[float, float, float] | None = None   # lower rad, upper rad, speed rad/s


def urdf_text(name: str, links: Sequence[Link], joints: Sequence[Joint], comment: str) -> str:
    """The URDF document (str) of robot ``name``."""
    robot = ET.Element("robot", name=name)
    robot.append(ET.Comment(f" {comment} Written by tools/make_urdf.py: edit that, not this. "))
    for index, link in enumerate(links):
        element = ET.SubElement(robot, "link", name=link.name)
        inertial = ET.SubElement(element, "inertial")
        main = link.shapes[0] if link.shapes else Shape("sphere", (0.01,))
        # PyBullet puts a base where its inertial frame is: keep that at the link frame
        # (every base here is fixed, so its mass properties play no part).
        origin = Shape(main.kind, main.size) if index == 0 else main
        ET.SubElement(inertial, "origin", xyz=_vec(origin.xyz), rpy=_vec(origin.rpy))
        ET.SubElement(inertial, "mass", value=_num(link.mass_kg))
        ixx, iyy, izz = main.inertia(link.mass_kg)
        ET.SubElement(inertial, "inertia", ixx=_num(ixx), ixy="0", ixz="0", iyy=_num(iyy), iyz="0", izz=_num(izz))
        for number, shape in enumerate(link.shapes):
            visual = ET.SubElement(element, "visual")
            ET.SubElement(visual, "origin", xyz=_vec(shape.xyz), rpy=_vec(shape.rpy))
            shape.geometry(visual)
            material = ET.SubElement(visual, "material", name=f"{link.name}_{number}")
            ET.SubElement(material, "color", rgba=_vec(link.colour))
            collision = ET.SubElement(element, "collision")
            ET.SubElement(collision, "origin", xyz=_vec(shape.xyz), rpy=_vec(shape.rpy))
            shape.geometry(collision)
    for joint in joints:
        element = ET.SubElement(robot, "joint", name=joint.name, type=joint.kind)
        ET.SubElement(element, "parent", link=joint.parent)
        ET.SubElement(element, "child", link=joint.child)
        ET.SubElement(element, "origin", xyz=_vec(joint.xyz), rpy=_vec(joint.rpy))
        if joint.kind != "fixed":
            ET.SubElement(element, "axis", xyz=_vec(joint.axis))
        if joint.limits is not None:
            lower, upper, speed = joint.limits
            ET.SubElement(element, "limit", lower=_num(lower), upper=_num(upper), effort=_num(JOINT_EFFORT_N_M),
                          velocity=_num(speed))
    ET.indent(robot, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"


# --- HERB ----------------------------------------------------------------------------------------


def _arm(side: herb.Side) -> tuple[list[Link], list[Joint]]:
    """One WAM-like arm, its hand and (right) the stamp. URDF link i's frame is DH frame
    i-1 turned by joint i, so joint i's origin is DH row i-1 (a, 0, d; alpha about x)."""
    name = {part: f"{side}_{part}" for part in (*herb.ARM_LINKS, *herb.HAND_LINKS)}
    masses = herb.WAM_LINK_MASSES_KG
    links = [
        Link(name["wam_base"], herb.WAM_BASE_MASS_KG, [Shape("box", (0.2, 0.2, 0.26), (0, 0, -0.22))], DARK),
        Link(name["wam_link1"], masses[0], [Shape("cylinder", (0.1, 0.12), (0, 0, -0.06))], GREY),
        Link(name["wam_link2"], masses[1], [Shape("sphere", (0.12,))], GREY),
        Link(name["wam_link3"], masses[2], [Shape("capsule", (0.06, 0.38), (0, 0, 0.31))], GREY),
        Link(name["wam_link4"], masses[3], [Shape("capsule", (0.045, 0.2), (-0.045, -0.15, 0), (HALF_PI, 0, 0)),
                                           Shape("sphere", (0.07,), (-0.0225, 0, 0))], GREY),
        Link(name["wam_link5"], masses[4], [Shape("cylinder", (0.045, 0.06), (0, 0, 0.25))], DARK),
        Link(name["wam_link6"], masses[5], [Shape("sphere", (0.05,))], DARK),
        Link(name["wam_link7"], masses[6], [Shape("cylinder", (0.04, 0.06), (0, 0, 0.03))], DARK),
        Link(name["hand_palm"], 0.71, [Shape("cylinder", (0.045, herb.PALM_LENGTH_M),
                                             (0, 0, herb.PALM_LENGTH_M / 2))], DARK),
    ]
    joints = [Joint(f"{side}_wam_mount", "fixed", herb.BASE_LINK, name["wam_base"],
                    herb.SHOULDER_POSITIONS_M[side], (0.0, HALF_PI, 0.0))]
    parent = name["wam_base"]
    previous = (0.0, 0.0, 0.0)   # DH frame 0 is wam_base's frame
    for i, joint_name in enumerate(herb.arm_joint_names(side)):
        child = name[f"wam_link{i + 1}"]
        a, alpha, d = previous
        lower, upper = herb.WAM_JOINT_LIMITS_RAD[i]
        joints.append(Joint(joint_name, "revolute", parent, child, (a, 0.0, d), (alpha, 0.0, 0.0),
                            limits=(lower, upper, herb.HERB_JOINT_SPEED_LIMITS_RAD_S[i])))
        parent, previous = child, tuple(herb.WAM_DH[i])
    a7, alpha7, d7 = previous
    joints.append(Joint(f"{side}_hand_mount", "fixed", parent, name["hand_palm"], (a7, 0.0, d7), (alpha7, 0.0, 0.0)))
    finger_radius = 0.012
    knuckles = {"finger_1": (0.03, 0.025), "finger_2": (0.03, -0.025), "finger_3": (-0.03, 0.0)}
    for finger, (x, y) in knuckles.items():
        links.append(Link(name[finger], 0.15, [Shape("capsule", (finger_radius, herb.FINGER_LENGTH_M - 2 * finger_radius),
                                                     (0, 0, herb.FINGER_LENGTH_M / 2))], DARK))
        joints.append(Joint(f"{side}_{finger}_mount", "fixed", name["hand_palm"], name[finger],
                            (x, y, herb.PALM_LENGTH_M)))
    tool = herb.TOOL_LINKS[side]
    if side == "right":
        links.append(Link(herb.STAMP_LINK, 0.02, [Shape("cylinder", (herb.MARKER_RADIUS_M, herb.MARKER_LENGTH_M))],
                          STAMP_RED))
        centre = herb.MARKER_GRIP_IN_FLANGE_M + herb.MARKER_CENTRE_DROP_M * herb.TOOL_DOWN_AXIS_IN_FLANGE
        joints.append(Joint("right_stamp_grasp", "fixed", name["hand_palm"], herb.STAMP_LINK,
                            tuple(centre), herb.TOOL_FRAME_RPY_RAD))
        links.append(Link(tool, LIGHT_MASS_KG))
        joints.append(Joint(f"{tool}_frame", "fixed", herb.STAMP_LINK, tool, (0.0, 0.0, herb.MARKER_LENGTH_M / 2)))
    else:
        links.append(Link(tool, LIGHT_MASS_KG))
        joints.append(Joint(f"{tool}_frame", "fixed", name["hand_palm"], tool,
                            tuple(herb.PALM_CENTRE_IN_FLANGE_M), herb.TOOL_FRAME_RPY_RAD))
    return links, joints


def herb_urdf() -> str:
    """``urdf/herb.urdf``: base and torso, two arms mounted sideways (J1 forward), hands, stamp."""
    base = Link(herb.BASE_LINK, 100.0, [
        Shape("box", (0.6, 0.56, 0.35), (-0.05, 0.0, 0.175)),     # the mobile base
        Shape("box", (0.28, 0.44, 0.95), (-0.12, 0.0, 0.8)),      # the torso the arms hang on
        Shape("box", (0.06, 0.06, 0.2), (-0.1, 0.0, 1.375)),      # the mast
        Shape("box", (0.1, 0.3, 0.08), (-0.08, 0.0, 1.515)),      # the sensor head
    ], GREY)
    links, joints = [base], []
    for side in herb.SIDES:
        arm_links, arm_joints = _arm(side)
        links += arm_links
        joints += arm_joints
    return urdf_text("herb", links, joints,
                     "HERB-like: Barrett WAM 7-DOF kinematics (standard DH), joint limits, HERB's speeds, "
                     "link masses (FACTS.md); BarrettHand-sized hands; a marker in the right hand.")


# --- the person, the table, a box ----------------------------------------------------------------


def human_arm_urdf() -> str:
    """``urdf/human_arm.urdf``: seated torso and head (the base), right upper arm, forearm, hand."""
    along_x = (0.0, HALF_PI, 0.0)   # turns a shape's z axis onto the link's x
    torso = Link(human.BASE_LINK, 30.0, [Shape("box", (human.TORSO_DEPTH_M, human.SHOULDER_BREADTH_M - 0.04,
                                                       human.TORSO_HEIGHT_M),
                                               (0.0, human.SHOULDER_BREADTH_M / 2, -human.TORSO_HEIGHT_M / 2))],
                 SHIRT)
    links = [
        torso,
        Link(human.HEAD_LINK, 4.5, [Shape("sphere", (human.HEAD_RADIUS_M,))], SKIN),
        Link(human.SHOULDER_LINKS[0], LIGHT_MASS_KG),
        Link(human.SHOULDER_LINKS[1], LIGHT_MASS_KG),
        Link(human.UPPER_ARM_LINK, 2.0, [Shape("capsule", (human.UPPER_ARM_RADIUS_M, human.UPPER_ARM_LENGTH_M),
                                               (human.UPPER_ARM_LENGTH_M / 2, 0, 0), along_x)], SHIRT),
        Link(human.FOREARM_LINK, 1.2, [Shape("capsule", (human.FOREARM_RADIUS_M, human.FOREARM_LENGTH_M),
                                             (human.FOREARM_LENGTH_M / 2, 0, 0), along_x)], SKIN),
        Link(human.HAND_LINK, 0.45, [Shape("box", (human.HAND_LENGTH_M, human.HAND_THICKNESS_M,
                                                   human.HAND_BREADTH_M))], SKIN),
    ]
    turning = (-math.pi, math.pi, 10.0)   # the body is placed by reset, never driven
    pitch, yaw, roll, elbow = human.ARM_JOINTS
    joints = [
        Joint("human_neck", "fixed", human.BASE_LINK, human.HEAD_LINK,
              (0.0, human.SHOULDER_BREADTH_M / 2, human.HEAD_ABOVE_SHOULDERS_M)),
        Joint(pitch, "revolute", human.BASE_LINK, human.SHOULDER_LINKS[0], axis=(0.0, 1.0, 0.0), limits=turning),
        Joint(yaw, "revolute", human.SHOULDER_LINKS[0], human.SHOULDER_LINKS[1], axis=(0.0, 0.0, 1.0),
              limits=turning),
        Joint(roll, "revolute", human.SHOULDER_LINKS[1], human.UPPER_ARM_LINK, axis=(1.0, 0.0, 0.0), limits=turning),
        Joint(elbow, "revolute", human.UPPER_ARM_LINK, human.FOREARM_LINK, (human.UPPER_ARM_LENGTH_M, 0.0, 0.0),
              axis=(0.0, 0.0, 1.0), limits=turning),
        Joint("human_wrist", "fixed", human.FOREARM_LINK, human.HAND_LINK, (human.FOREARM_TO_HAND_POINT_M, 0.0, 0.0)),
    ]
    return urdf_text("human_arm", links, joints,
                     "A seated person's torso, head and right arm, 50th-percentile male lengths (FACTS.md); "
                     "frame at the right shoulder, x forward, y to their left.")


def table_urdf() -> str:
    """``urdf/table.urdf``: the lab table, its frame on the floor under the top's centre."""
    depth, width = lab.TABLE_SIZE_M
    top, leg = lab.TABLE_TOP_THICKNESS_M, lab.TABLE_LEG_SIZE_M
    leg_height = lab.TABLE_HEIGHT_M - top
    shapes = [Shape("box", (depth, width, top), (0.0, 0.0, lab.TABLE_HEIGHT_M - top / 2))]
    for x in (-1, 1):
        for y in (-1, 1):
            shapes.append(Shape("box", (leg, leg, leg_height),
                                (x * (depth - leg) / 2, y * (width - leg) / 2, leg_height / 2)))
    return urdf_text("table", [Link("table", 0.0, shapes, WOOD)], [],
                     f"The {width} x {depth} m table, top at {lab.TABLE_HEIGHT_M} m (FACTS.md); static.")


def gift_box_urdf() -> str:
    """``urdf/gift_box.urdf``: one box, its frame at the centre of its bottom face."""
    along_y, along_x, height = lab.BOX_SIZE_M
    box = Link("gift_box", 0.0, [Shape("box", (along_x, along_y, height), (0.0, 0.0, height / 2))], GREY)
    return urdf_text("gift_box", [box], [], f"A {along_y} x {along_x} x {height} m gift box (FACTS.md); static.")


URDFS = {"herb.urdf": herb_urdf, "human_arm.urdf": human_arm_urdf, "table.urdf": table_urdf,
         "gift_box.urdf": gift_box_urdf}


def main(argv: Sequence[str] | None = None) -> int:
    """Write (or with --check, compare) every URDF; the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", type=Path, default=Path(__file__).resolve().parent.parent / "urdf")
    parser.add_argument("--check", action="store_true", help="exit 1 if a committed URDF differs")
    args = parser.parse_args(argv)
    stale = []
    for filename, make in URDFS.items():
        path = args.out_dir / filename
        text = make()
        if args.check:
            if not path.is_file() or path.read_text() != text:
                stale.append(filename)
        else:
            path.write_text(text)
    if stale:
        print(f"out of date: {', '.join(stale)}; run python -m tools.make_urdf", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
