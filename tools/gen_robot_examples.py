#!/usr/bin/env python3
"""Writes the example robots that are not the twin (models/robots/*.urdf).

- panda.urdf: a 7-DOF arm after the Franka Emika Panda's published kinematics (modified DH
  in Craig's convention, Franka's documentation of the robot's kinematics: a, d, alpha and
  joint limits below) and its dynamic parameters as identified by Gaz et al., "Dynamic
  Identification of the Franka Emika Panda Robot With Retrieval of Feasible Parameters
  Using Penalty-Based Optimization", IEEE RA-L 4(4), 2019 (masses, centres of mass and
  inertia tensors below). Kinematics and inertials only: no meshes.
- dual_arm_torso.urdf: two such arms and a pan-tilt head on a torso with a yaw joint, two
  pitch joints and a passive pitch joint coupled as q4 = -(q2 + q3), which keeps the
  shoulders level (URDF's mimic takes one master, so the passive joint is two coaxial
  joints at one origin, mimicking q2 and q3 with multiplier -1 each).

Every moving joint's origin is a modified DH row Rx(alpha) Tx(a) Rz(theta) Tz(d) and it
turns about its z, so that the bench's dh parameter group applies.

Run from the repository root:  python3 tools/gen_robot_examples.py
"""
import math
import os

from gen_models import dh_fixed_part, fmt, rot_x, rpy_from_mat

# Franka's documented modified DH table: (a, d, alpha) per joint, theta = q.
PANDA_DH = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -math.pi / 2),
    (0.0, 0.316, math.pi / 2),
    (0.0825, 0.0, math.pi / 2),
    (-0.0825, 0.384, -math.pi / 2),
    (0.0, 0.0, math.pi / 2),
    (0.088, 0.0, math.pi / 2),
]
PANDA_FLANGE_D = 0.107
PANDA_LIMITS = [(-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698),
                (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973)]
PANDA_EFFORT = [87, 87, 87, 87, 12, 12, 12]
PANDA_VELOCITY = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]

# Gaz et al. 2019: mass (kg), centre of mass (m, link frame), inertia about it (kg m^2:
# xx, xy, xz, yy, yz, zz).
PANDA_INERTIALS = [
    (4.970684, (3.875e-03, 2.081e-03, -4.762e-02),
     (7.0337e-01, -1.39e-04, 6.772e-03, 7.0661e-01, 1.9169e-02, 9.117e-03)),
    (0.646926, (-3.141e-03, -2.872e-02, 3.495e-03),
     (7.962e-03, -3.925e-03, 1.0254e-02, 2.811e-02, 7.04e-04, 2.5995e-02)),
    (3.228604, (2.7518e-02, 3.9252e-02, -6.6502e-02),
     (3.7242e-02, -4.761e-03, -1.1396e-02, 3.6155e-02, -1.2805e-02, 1.083e-02)),
    (3.587895, (-5.317e-02, 1.04419e-01, 2.7454e-02),
     (2.5853e-02, 7.796e-03, -1.332e-03, 1.9552e-02, 8.641e-03, 2.8323e-02)),
    (1.225946, (-1.1953e-02, 4.1065e-02, -3.8437e-02),
     (3.5549e-02, -2.117e-03, -4.037e-03, 2.9474e-02, 2.29e-04, 8.627e-03)),
    (1.666555, (6.0149e-02, -1.4117e-02, -1.0517e-02),
     (1.964e-03, 1.09e-04, -1.158e-03, 4.354e-03, 3.41e-04, 5.433e-03)),
    (0.735522, (1.0517e-02, -4.252e-03, 6.1597e-02),
     (1.2516e-02, -4.28e-04, -1.196e-03, 1.0027e-02, -7.41e-04, 4.815e-03)),
]

IDENTITY = ((1, 0, 0), (0, 1, 0), (0, 0, 1))


def link(name, inertial=None):
    if inertial is None:
        return f'  <link name="{name}"/>\n'
    mass, com, i = inertial
    return (f'  <link name="{name}">\n'
            f'    <inertial>\n'
            f'      <origin xyz="{fmt(com)}" rpy="0 0 0"/>\n'
            f'      <mass value="{mass!r}"/>\n'
            f'      <inertia ixx="{i[0]!r}" ixy="{i[1]!r}" ixz="{i[2]!r}" iyy="{i[3]!r}" '
            f'iyz="{i[4]!r}" izz="{i[5]!r}"/>\n'
            f'    </inertial>\n'
            f'  </link>\n')


def joint(name, kind, parent, child, pos, rot, limit=None, mimic=None):
    s = f'  <joint name="{name}" type="{kind}">\n'
    s += f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    s += f'    <origin xyz="{fmt(pos)}" rpy="{fmt(rpy_from_mat(rot))}"/>\n'
    if kind != "fixed":
        s += '    <axis xyz="0 0 1"/>\n'
    if limit is not None:
        lo, hi, effort, velocity = limit
        s += f'    <limit lower="{lo!r}" upper="{hi!r}" effort="{effort!r}" velocity="{velocity!r}"/>\n'
    if mimic is not None:
        s += f'    <mimic joint="{mimic[0]}" multiplier="{mimic[1]!r}" offset="0"/>\n'
    s += '  </joint>\n'
    return s


def dh_origin(a, d, alpha, theta=0.0):
    # gen_models' rows are (d, theta_offset, a, alpha).
    return dh_fixed_part((d, theta, a, alpha))


def panda(prefix, parent):
    """The arm's links and joints below `parent`, names prefixed."""
    s = ""
    for i, inertial in enumerate(PANDA_INERTIALS):
        s += link(f"{prefix}link{i + 1}", inertial)
    s += link(f"{prefix}flange")
    up = parent
    for i, (a, d, alpha) in enumerate(PANDA_DH):
        pos, rot = dh_origin(a, d, alpha)
        lo, hi = PANDA_LIMITS[i]
        s += joint(f"{prefix}joint{i + 1}", "revolute", up, f"{prefix}link{i + 1}", pos, rot,
                   (lo, hi, PANDA_EFFORT[i], PANDA_VELOCITY[i]))
        up = f"{prefix}link{i + 1}"
    s += joint(f"{prefix}flange_fixed", "fixed", up, f"{prefix}flange", (0, 0, PANDA_FLANGE_D),
               IDENTITY)
    return s


def write_panda(path):
    s = '<?xml version="1.0"?>\n'
    s += '<!-- Generated by tools/gen_robot_examples.py; do not edit. -->\n'
    s += '<robot name="panda">\n'
    s += link("base")
    s += panda("", "base")
    s += '</robot>\n'
    with open(path, "w") as f:
        f.write(s)


# The dual-arm torso: masses are round figures of a humanoid's upper body (not a
# published robot), with the arms' Panda inertials.
TORSO_INERTIALS = {
    "torso_link1": (8.0, (0.0, 0.0, 0.10), (0.10, 0, 0, 0.10, 0, 0.05)),
    "torso_link2": (6.0, (0.0, 0.0, 0.0), (0.08, 0, 0, 0.08, 0, 0.04)),  # turned by alpha
    "torso_link3": (5.0, (0.15, 0.0, 0.0), (0.05, 0, 0, 0.06, 0, 0.05)),
    "chest": (10.0, (0.10, 0.0, 0.0), (0.15, 0, 0, 0.12, 0, 0.10)),
    "head_link2": (1.5, (0.05, 0.0, 0.0), (0.01, 0, 0, 0.01, 0, 0.01)),
}


def write_dual_arm(path):
    s = '<?xml version="1.0"?>\n'
    s += '<!-- Generated by tools/gen_robot_examples.py; do not edit. -->\n'
    s += '<robot name="dual_arm_torso">\n'
    s += link("base")
    for name in ["torso_link1", "torso_link2", "torso_link3"]:
        s += link(name, TORSO_INERTIALS[name])
    s += link("torso_link4a")
    s += link("chest", TORSO_INERTIALS["chest"])
    s += link("head_base")
    s += link("head_link1")
    s += link("head_link2", TORSO_INERTIALS["head_link2"])
    s += link("left_mount")
    s += link("right_mount")
    torso_limit = (-2.0, 2.0, 300.0, 1.0)
    # Yaw about the base's z, at 0.8 m; then two pitch joints with parallel axes (alpha = -90
    # deg turns z sideways), 0.30 m apart; the passive pitch joint 0.35 m further.
    pos, rot = dh_origin(0.0, 0.8, 0.0)
    s += joint("torso_yaw", "revolute", "base", "torso_link1", pos, rot, torso_limit)
    pos, rot = dh_origin(0.0, 0.0, -math.pi / 2, -math.pi / 2)
    s += joint("torso_pitch1", "revolute", "torso_link1", "torso_link2", pos, rot, (-0.5, 1.2, 300, 1))
    pos, rot = dh_origin(0.30, 0.0, 0.0)
    s += joint("torso_pitch2", "revolute", "torso_link2", "torso_link3", pos, rot, (-1.8, 0.5, 300, 1))
    # q4 = -(q2 + q3): two coaxial joints at the same origin.
    pos, rot = dh_origin(0.35, 0.0, 0.0)
    s += joint("torso_pitch3a", "revolute", "torso_link3", "torso_link4a", pos, rot,
               (-3.0, 3.0, 300, 1), mimic=("torso_pitch1", -1.0))
    s += joint("torso_pitch3b", "revolute", "torso_link4a", "chest", (0, 0, 0), IDENTITY,
               (-3.0, 3.0, 300, 1), mimic=("torso_pitch2", -1.0))
    # The chest's x points up (along the spine at q = 0), y forward, z to the left. A
    # joint's z can never be its parent's x in modified DH, so the neck is a fixed joint
    # (0.25 m up the spine) to a head base with z up, x forward; pan about it, then tilt.
    neck = ((0.25, 0.0, 0.0), ((0, 0, 1), (1, 0, 0), (0, 1, 0)))
    s += joint("neck_fixed", "fixed", "chest", "head_base", *neck)
    pos, rot = dh_origin(0.0, 0.0, 0.0)
    s += joint("head_pan", "revolute", "head_base", "head_link1", pos, rot, (-1.5, 1.5, 20, 2))
    pos, rot = dh_origin(0.0, 0.0, -math.pi / 2)
    s += joint("head_tilt", "revolute", "head_link1", "head_link2", pos, rot, (-0.5, 0.8, 20, 2))
    # Shoulders 0.20 m up the spine and 0.22 m to either side, each arm's joint 1 pointing
    # outwards.
    left = ((0.20, 0.0, 0.22), IDENTITY)
    right = ((0.20, 0.0, -0.22), rot_x(math.pi))
    s += joint("left_mount_fixed", "fixed", "chest", "left_mount", *left)
    s += joint("right_mount_fixed", "fixed", "chest", "right_mount", *right)
    s += panda("left_", "left_mount")
    s += panda("right_", "right_mount")
    s += '</robot>\n'
    with open(path, "w") as f:
        f.write(s)


if __name__ == "__main__":
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    out = os.path.join(root, "models", "robots")
    os.makedirs(out, exist_ok=True)
    write_panda(os.path.join(out, "panda.urdf"))
    write_dual_arm(os.path.join(out, "dual_arm_torso.urdf"))
    print("wrote models/robots/panda.urdf and models/robots/dual_arm_torso.urdf")
