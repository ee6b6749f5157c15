#!/usr/bin/env python3
"""Writes the twin's MJCF (models/twin.xml) and nominal URDF (models/twin_nominal.urdf).

One source for both files, so that the MuJoCo twin, the URDF and the DH formulas in
core/kinematics agree by construction; tests/sim/kinematics_agreement_test.cpp checks
that they do, to 1e-9 m / 1e-9 rad, over 1000 random joint vectors.

Run from the repository root:  python3 tools/gen_models.py
The generated files are committed; re-run this script after changing anything below.
"""
import math
import os

# --------------------------------------------------------------------------------------
# Nominal kinematics (SI units). See models/README.md for the conventions.
# --------------------------------------------------------------------------------------

# Right arm, modified DH (Khalil-Dombre, Eq. 4.3-4.4): (d, theta_offset, a, alpha).
# alpha_4 = +pi/2 as in DLR's later publication on the same arm (see models/README.md).
ARM_DH = [
    (0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, math.pi / 2),
    (0.40, -math.pi / 2, 0.0, -math.pi / 2),
    (0.0, 0.0, 0.0, math.pi / 2),
    (0.39, -math.pi, 0.0, -math.pi / 2),
    (0.0, math.pi / 2, 0.0, math.pi / 2),
    (0.0, -math.pi / 2, 0.0, math.pi / 2),
]
# Joint ranges (deg). Joint 6 is centred on +90 deg, where the hand is in line with the
# forearm (its DH offset of +pi/2 puts the hand at a right angle at q6 = 0).
ARM_RANGE_DEG = [(-170, 170), (-120, 120), (-170, 170), (-120, 120), (-170, 170),
                 (-30, 210), (-170, 170)]

# Head pan-tilt, Table 4.2.
HEAD_DH = [(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, -math.pi / 2)]
HEAD_RANGE_DEG = [(-90, 90), (-20, 40)]

# Fixed transforms: (translation, rotation as a 3x3 row-major matrix).
T_TORSO_HEADBASE = ((0.0, 0.0, 1.45), ((1, 0, 0), (0, 1, 0), (0, 0, 1)))
# Arm base (docking, Eq. 4.7): z (joint 1) points to the robot's right, y up.
T_TORSO_ARMBASE = ((0.0, -0.20, 1.25), ((1, 0, 0), (0, 0, -1), (0, 1, 0)))
# Head frame after the tilt joint: x forward, y down, z left (at zero pan and tilt).
# Sensor = left camera optical frame: x right, y down, z along the line of sight.
SENSOR_IN_HEAD = (0.09, -0.05, 0.025)
R_HEAD_SENSOR = ((0, 0, 1), (0, 1, 0), (-1, 0, 0))  # columns: x_s=-z_h, y_s=y_h, z_s=x_h
BASELINE = 0.05
# Tool centre point: a virtual frame on the palm's inner surface (Fig. 5.16).
T_FLANGE_TCP = ((-0.016, 0.0, 0.125), ((1, 0, 0), (0, 1, 0), (0, 0, 1)))

# Stereo camera: 780x580 px, f = 732.5 px.
WIDTH, HEIGHT, FOCAL = 780, 580, 732.5
FOVY_DEG = 2.0 * math.degrees(math.atan((HEIGHT / 2.0) / FOCAL))

# Link masses (kg): 14 kg arm, 2 kg hand.
ARM_MASS = [2.5, 2.5, 2.5, 2.0, 2.0, 1.5, 1.0]


# --------------------------------------------------------------------------------------
# Small rigid-body helpers (no numpy on a fresh machine).
# --------------------------------------------------------------------------------------
def mat_mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def mat_vec(a, v):
    return tuple(sum(a[i][k] * v[k] for k in range(3)) for i in range(3))


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return ((1, 0, 0), (0, c, -s), (0, s, c))


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return ((c, -s, 0), (s, c, 0), (0, 0, 1))


def transpose(a):
    return tuple(tuple(a[j][i] for j in range(3)) for i in range(3))


def quat_from_mat(r):
    """(w, x, y, z) from a rotation matrix (Shepperd's method)."""
    tr = r[0][0] + r[1][1] + r[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]) * 2
        w, x, y, z = (r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s
    elif r[1][1] > r[2][2]:
        s = math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]) * 2
        w, x, y, z = (r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s
    else:
        s = math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]) * 2
        w, x, y, z = (r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s
    n = math.sqrt(w * w + x * x + y * y + z * z)
    q = [w / n, x / n, y / n, z / n]
    if q[0] < 0:
        q = [-c for c in q]
    return tuple(q)


def rpy_from_mat(r):
    """URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.atan2(-r[2][0], math.hypot(r[0][0], r[1][0]))
    if abs(math.cos(pitch)) > 1e-12:
        roll = math.atan2(r[2][1], r[2][2])
        yaw = math.atan2(r[1][0], r[0][0])
    else:  # gimbal lock: put everything into yaw
        roll = 0.0
        yaw = math.atan2(-r[0][1], r[1][1])
    return (roll, pitch, yaw)


def dh_fixed_part(row):
    """Body pose of a modified-DH link before its joint rotation: Rx(alpha) Tx(a) Rz(off) Tz(d).

    Rz(q) commutes with Tz(d), so the joint at the body origin about body z gives Eq. 4.4.
    """
    d, off, a, alpha = row
    rot = mat_mul(rot_x(alpha), rot_z(off))
    pos = (a, -math.sin(alpha) * d, math.cos(alpha) * d)
    return pos, rot


def fmt(v):
    return " ".join(repr(float(round(x, 17))) if abs(x) > 1e-15 else "0" for x in v)


def fq(r):
    return fmt(quat_from_mat(r))


# --------------------------------------------------------------------------------------
# MJCF
# --------------------------------------------------------------------------------------
def tex(name, rgb1, rgb2, builtin="checker", mark="random", random=0.15, size=256,
        markrgb="1 1 1", kind="cube"):
    return (f'    <texture name="{name}" type="{kind}" builtin="{builtin}" mark="{mark}" '
            f'random="{random}" rgb1="{rgb1}" rgb2="{rgb2}" markrgb="{markrgb}" '
            f'width="{size}" height="{size}"/>\n')


def assets():
    s = "  <asset>\n"
    # Robot textures: a cube texture spans each face of a geom's bounding box, so its size
    # sets the size of the random marks. 64 texels on the 9-10 cm palm give 1.5 mm marks
    # (2 px at 0.5 m; finer on the shorter phalanges), 128 on the links 1-2 mm; at 512 texels
    # the marks average out to flat grey once the texture is minified. With these sizes
    # SGBM (3-way, 5x5 blocks, three hand-in-view poses) puts 87-90% of the palm pixels and
    # 76-80% of the finger pixels within 2 mm of the rendered depth, against 76-82% and
    # 52-64% with 512 texels.
    s += tex("tex_link", "0.55 0.57 0.6", "0.35 0.37 0.4", random=0.35, size=128,
             markrgb="0.1 0.1 0.1")
    s += tex("tex_palm", "0.30 0.28 0.26", "0.55 0.52 0.48", random=0.5, size=64,
             markrgb="0.95 0.95 0.9")
    s += tex("tex_finger", "0.75 0.72 0.65", "0.45 0.43 0.40", random=0.5, size=64,
             markrgb="0.1 0.1 0.1")
    s += tex("tex_head", "0.2 0.2 0.25", "0.3 0.3 0.35", random=0.05)
    s += tex("tex_floor", "0.45 0.42 0.38", "0.35 0.33 0.3", kind="2d", random=0.05)
    s += tex("tex_wall", "0.8 0.78 0.74", "0.7 0.68 0.64", builtin="gradient", random=0.08,
             markrgb="0.3 0.3 0.3")
    s += tex("tex_wood", "0.55 0.4 0.25", "0.45 0.32 0.2", random=0.2, markrgb="0.2 0.1 0.05")
    s += tex("tex_clutter_a", "0.8 0.2 0.2", "0.9 0.8 0.2", random=0.2)
    s += tex("tex_clutter_b", "0.2 0.4 0.8", "0.9 0.9 0.9", random=0.2)
    s += tex("tex_clutter_c", "0.2 0.6 0.3", "0.1 0.1 0.1", random=0.2)
    s += '    <material name="mat_link" texture="tex_link" specular="0.3" shininess="0.3"/>\n'
    s += '    <material name="mat_palm" texture="tex_palm" specular="0" shininess="0" reflectance="0"/>\n'
    s += '    <material name="mat_finger" texture="tex_finger" specular="0.9" shininess="0.9"/>\n'
    s += '    <material name="mat_head" texture="tex_head" specular="0.2"/>\n'
    s += '    <material name="mat_floor" texture="tex_floor" texrepeat="8 8" specular="0.1"/>\n'
    s += '    <material name="mat_wall" texture="tex_wall" specular="0.05"/>\n'
    s += '    <material name="mat_wood" texture="tex_wood" specular="0.2"/>\n'
    for c in "abc":
        s += f'    <material name="mat_clutter_{c}" texture="tex_clutter_{c}" specular="0.3"/>\n'
    s += "  </asset>\n"
    return s


def inertial(pos, mass, size):
    """Solid-box inertia of the given size, placed at pos."""
    x, y, z = size
    ixx = mass * (y * y + z * z) / 12.0
    iyy = mass * (x * x + z * z) / 12.0
    izz = mass * (x * x + y * y) / 12.0
    return f'<inertial pos="{fmt(pos)}" mass="{mass}" diaginertia="{ixx:.6g} {iyy:.6g} {izz:.6g}"/>'


# Link geometry in each link's own frame: list of geom strings, and inertial.
def arm_link_geoms(i):
    g = []
    if i == 0:  # shoulder housing about joint 1 axis
        g.append('<geom type="cylinder" size="0.06 0.05" pos="0 0 -0.04" material="mat_link"/>')
        inert = inertial((0, 0, -0.04), ARM_MASS[0], (0.12, 0.12, 0.1))
    elif i == 1:  # shoulder joint and start of the upper arm (upper arm runs along +y here)
        g.append('<geom type="sphere" size="0.065" material="mat_link"/>')
        g.append('<geom type="capsule" size="0.055" fromto="0 0.06 0 0 0.16 0" material="mat_link"/>')
        inert = inertial((0, 0.08, 0), ARM_MASS[1], (0.11, 0.16, 0.11))
    elif i == 2:  # upper arm, ends at this frame's origin (elbow), along -z
        g.append('<geom type="capsule" size="0.055" fromto="0 0 -0.24 0 0 -0.07" material="mat_link"/>')
        inert = inertial((0, 0, -0.16), ARM_MASS[2], (0.11, 0.11, 0.25))
    elif i == 3:  # elbow; forearm runs along +y here
        g.append('<geom type="sphere" size="0.06" material="mat_link"/>')
        g.append('<geom type="capsule" size="0.047" fromto="0 0.06 0 0 0.15 0" material="mat_link"/>')
        inert = inertial((0, 0.07, 0), ARM_MASS[3], (0.1, 0.15, 0.1))
    elif i == 4:  # forearm, ends at the wrist (this frame's origin), along -z
        g.append('<geom type="capsule" size="0.045" fromto="0 0 -0.23 0 0 -0.07" material="mat_link"/>')
        inert = inertial((0, 0, -0.15), ARM_MASS[4], (0.09, 0.09, 0.24))
    elif i == 5:  # wrist
        g.append('<geom type="sphere" size="0.05" material="mat_link"/>')
        inert = inertial((0, 0, 0), ARM_MASS[5], (0.1, 0.1, 0.1))
    else:  # last link: flange along +z
        g.append('<geom type="cylinder" size="0.04 0.02" pos="0 0 0.02" material="mat_link"/>')
        inert = inertial((0, 0, 0.02), ARM_MASS[6], (0.08, 0.08, 0.04))
    return g, inert


def finger(name, pos, euler_deg, lengths, bends_deg, radius, ind):
    """A finger as a chain of rigid phalanx bodies, flexed toward -x (the palm side)."""
    s = f'{ind}<body name="{name}_1" pos="{fmt(pos)}" euler="{fmt(euler_deg)}">\n'
    depth = 1
    for k, (length, bend) in enumerate(zip(lengths, bends_deg)):
        pad = ind + "  " * k
        if k > 0:
            s += f'{pad}<body name="{name}_{k + 1}" pos="0 0 {lengths[k - 1]}" euler="0 {-bend} 0">\n'
            depth += 1
        elif bend:
            s = s.replace(f'euler="{fmt(euler_deg)}"',
                          f'euler="{fmt((euler_deg[0], euler_deg[1] - bend, euler_deg[2]))}"')
        mass = 0.05 * length / 0.04
        s += (f'{pad}  <geom name="{name}_{k + 1}" type="capsule" size="{radius}" '
              f'fromto="0 0 0 0 0 {length}" material="mat_finger"/>\n')
        s += (f'{pad}  <inertial pos="0 0 {length / 2}" mass="{mass:.4g}" '
              f'diaginertia="{mass * length * length / 12:.4g} {mass * length * length / 12:.4g} '
              f'{mass * radius * radius / 2:.4g}"/>\n')
    for k in reversed(range(depth)):
        s += f'{ind + "  " * k}</body>\n'
    return s


def hand(ind):
    s = f'{ind}<body name="hand" pos="0 0 0.04">\n'
    s += f'{ind}  <inertial pos="0 0 0.05" mass="1.3" diaginertia="0.0012 0.0011 0.0004"/>\n'
    s += (f'{ind}  <geom name="wrist_adapter" type="cylinder" size="0.037 0.012" pos="0 0 0.012" '
          f'material="mat_link"/>\n')
    # Palm: 10 cm long (z), 9 cm wide (y), 3 cm thick (x); inner surface at x = -0.016.
    s += (f'{ind}  <geom name="palm" type="box" size="0.015 0.045 0.05" pos="0 0 0.075" '
          f'material="mat_palm"/>\n')
    s += (f'{ind}  <geom name="palm_back" type="box" size="0.006 0.038 0.04" pos="0.02 0 0.07" '
          f'material="mat_link"/>\n')
    s += f'{ind}</body>\n'
    # Fingers from the end of the palm (z = 0.04 + 0.125), thumb from the palm side.
    tip = 0.04 + 0.122
    s += finger("finger_index", (-0.004, -0.03, tip), (0, -8, 0), (0.045, 0.032, 0.026),
                (0, 25, 20), 0.0095, ind)
    s += finger("finger_middle", (-0.004, 0.0, tip + 0.004), (0, -10, 0), (0.048, 0.034, 0.027),
                (0, 28, 22), 0.0095, ind)
    s += finger("finger_ring", (-0.004, 0.03, tip), (0, -12, 0), (0.044, 0.031, 0.025),
                (0, 32, 24), 0.0095, ind)
    s += finger("finger_thumb", (-0.012, -0.045, 0.04 + 0.045), (60, -35, 0),
                (0.042, 0.032, 0.026), (0, 20, 15), 0.010, ind)
    return s


def robot_mjcf():
    ind = "    "
    s = '  <worldbody>\n'
    s += ('    <body name="torso" pos="0 0 0">\n'
          '      <joint name="torso_yaw" type="hinge" axis="0 0 1" limited="true" range="-180 180" damping="50"/>\n'
          '      <inertial pos="0 0 0.7" mass="40" diaginertia="4 4 1"/>\n'
          '      <geom name="torso_base" type="cylinder" size="0.3 0.2" pos="0 0 0.2" material="mat_link"/>\n'
          '      <geom name="torso_column" type="box" size="0.12 0.16 0.4" pos="-0.05 0 0.75" material="mat_link"/>\n'
          '      <geom name="torso_shoulders" type="box" size="0.1 0.16 0.06" pos="-0.05 0 1.2" material="mat_link"/>\n')
    # Head: base, pan, tilt; cameras on the tilted head.
    tp, tr = T_TORSO_HEADBASE
    s += f'      <body name="head_base" pos="{fmt(tp)}" quat="{fq(tr)}">\n'
    s += '        <inertial pos="0 0 0" mass="0.5" diaginertia="0.001 0.001 0.001"/>\n'
    s += '        <geom name="neck" type="cylinder" size="0.035 0.1" pos="0 0 -0.1" material="mat_link"/>\n'
    p, r = dh_fixed_part(HEAD_DH[0])
    s += f'        <body name="head_pan" pos="{fmt(p)}" quat="{fq(r)}">\n'
    lo, hi = HEAD_RANGE_DEG[0]
    s += f'          <joint name="head_pan" type="hinge" axis="0 0 1" limited="true" range="{lo} {hi}" damping="5"/>\n'
    s += '          <inertial pos="0 0 0" mass="0.6" diaginertia="0.001 0.001 0.001"/>\n'
    p, r = dh_fixed_part(HEAD_DH[1])
    s += f'          <body name="head" pos="{fmt(p)}" quat="{fq(r)}">\n'
    lo, hi = HEAD_RANGE_DEG[1]
    s += f'            <joint name="head_tilt" type="hinge" axis="0 0 1" limited="true" range="{lo} {hi}" damping="5"/>\n'
    s += '            <inertial pos="0.03 -0.04 0" mass="1.5" diaginertia="0.006 0.006 0.006"/>\n'
    # Head shell behind the cameras: x forward, y down, z left.
    s += '            <geom name="head_shell" type="box" size="0.06 0.07 0.09" pos="-0.0 -0.06 0" material="mat_head"/>\n'
    s += '            <geom name="head_visor" type="box" size="0.01 0.025 0.07" pos="0.07 -0.05 0" material="mat_head"/>\n'
    # Cameras: MuJoCo cameras look along their -z with +y up: x_cam = x_s, y_cam = -y_s.
    r_s = R_HEAD_SENSOR
    x_s = tuple(r_s[i][0] for i in range(3))
    y_s = tuple(r_s[i][1] for i in range(3))
    left = SENSOR_IN_HEAD
    right = tuple(left[i] + BASELINE * x_s[i] for i in range(3))
    xy = fmt(x_s + tuple(-c for c in y_s))
    for name, pos in (("left", left), ("right", right)):
        s += (f'            <camera name="{name}" mode="fixed" pos="{fmt(pos)}" xyaxes="{xy}" '
              f'fovy="{FOVY_DEG!r}"/>\n')
    s += f'            <site name="sensor" pos="{fmt(left)}" quat="{fq(r_s)}" size="0.005"/>\n'
    s += '          </body>\n        </body>\n      </body>\n'
    # Arm.
    ap, ar = T_TORSO_ARMBASE
    s += f'      <body name="arm_base" pos="{fmt(ap)}" quat="{fq(ar)}">\n'
    s += '        <inertial pos="0 0 -0.03" mass="0.8" diaginertia="0.002 0.002 0.002"/>\n'
    ind = "        "
    for i, row in enumerate(ARM_DH):
        p, r = dh_fixed_part(row)
        lo, hi = ARM_RANGE_DEG[i]
        geoms, inert = arm_link_geoms(i)
        s += f'{ind}<body name="link{i + 1}" pos="{fmt(p)}" quat="{fq(r)}">\n'
        s += (f'{ind}  <joint name="arm{i + 1}" type="hinge" axis="0 0 1" limited="true" '
              f'range="{lo} {hi}" damping="2"/>\n')
        s += f'{ind}  {inert}\n'
        for k, g in enumerate(geoms):
            named = g.replace("<geom ", '<geom name="link%d_%d" ' % (i + 1, k))
            s += f'{ind}  {named}\n'
        ind += "  "
    tp, tr = T_FLANGE_TCP
    s += hand(ind)
    s += f'{ind}<site name="tcp" pos="{fmt(tp)}" quat="{fq(tr)}" size="0.004"/>\n'
    for i in reversed(range(len(ARM_DH))):
        ind = ind[:-2]
        s += f'{ind}</body>\n'
    s += '      </body>\n'  # arm_base
    s += '    </body>\n'  # torso
    return s


def room_mjcf():
    """Floor, walls, lights (group 1), table (group 2), semi-cluttered (3), cluttered (4)."""
    s = ('    <light name="ceiling_a" pos="1.0 -0.5 2.8" dir="-0.2 0.1 -1" directional="false" '
         'diffuse="0.6 0.6 0.6" specular="0.3 0.3 0.3" castshadow="true"/>\n'
         '    <light name="ceiling_b" pos="-0.5 1.0 2.8" dir="0.3 -0.2 -1" directional="false" '
         'diffuse="0.4 0.4 0.4" specular="0.2 0.2 0.2" castshadow="false"/>\n'
         '    <light name="front" pos="2.0 0 1.8" dir="-1 0 -0.3" directional="false" '
         'diffuse="0.35 0.35 0.35" specular="0.1 0.1 0.1" castshadow="false"/>\n')
    s += '    <geom name="floor" type="plane" size="3 3 0.1" material="mat_floor" group="1"/>\n'
    for name, pos, size in (("wall_front", (3.0, 0, 1.5), (0.05, 3, 1.5)),
                            ("wall_back", (-3.0, 0, 1.5), (0.05, 3, 1.5)),
                            ("wall_left", (0, 3.0, 1.5), (3, 0.05, 1.5)),
                            ("wall_right", (0, -3.0, 1.5), (3, 0.05, 1.5))):
        s += (f'    <geom name="{name}" type="box" pos="{fmt(pos)}" size="{fmt(size)}" '
              f'material="mat_wall" group="1"/>\n')
    # Table in front of the robot.
    s += ('    <geom name="table_top" type="box" pos="1.1 0 0.72" size="0.4 0.7 0.02" material="mat_wood" group="2"/>\n')
    for k, (x, y) in enumerate(((0.75, 0.65), (0.75, -0.65), (1.45, 0.65), (1.45, -0.65))):
        s += (f'    <geom name="table_leg{k}" type="box" pos="{x} {y} 0.35" size="0.03 0.03 0.35" '
              f'material="mat_wood" group="2"/>\n')
    # Semi-cluttered: a few objects on the table and a shelf on the left wall.
    semi = [("box", (1.0, 0.3, 0.82), (0.08, 0.06, 0.08), "a"),
            ("cylinder", (1.2, -0.35, 0.86), (0.05, 0.12, 0), "b"),
            ("box", (2.6, 1.2, 1.0), (0.3, 0.5, 1.0), "c"),
            ("sphere", (1.3, 0.05, 0.82), (0.08, 0, 0), "a")]
    # Cluttered: more objects, also to the robot's sides and back (torso rotations).
    clut = [("box", (0.9, -0.2, 0.8), (0.05, 0.05, 0.06), "b"),
            ("cylinder", (0.95, 0.55, 0.9), (0.04, 0.16, 0), "c"),
            ("box", (1.35, -0.6, 0.95), (0.1, 0.08, 0.21), "a"),
            ("box", (0.4, 2.6, 0.6), (0.6, 0.3, 0.6), "b"),
            ("cylinder", (-0.8, 2.4, 0.7), (0.2, 0.7, 0), "a"),
            ("box", (1.0, -2.6, 0.9), (0.5, 0.3, 0.9), "c"),
            ("sphere", (0.2, -2.2, 0.4), (0.3, 0, 0), "b"),
            ("box", (-2.5, 0.0, 1.1), (0.3, 1.0, 1.1), "a"),
            ("box", (2.4, -1.3, 0.5), (0.4, 0.4, 0.5), "b")]
    for group, items, tag in ((3, semi, "semi"), (4, clut, "clutter")):
        for k, (kind, pos, size, mat) in enumerate(items):
            sz = " ".join(f"{v}" for v in size[: {"box": 3, "cylinder": 2, "sphere": 1}[kind]])
            s += (f'    <geom name="{tag}{k}" type="{kind}" pos="{fmt(pos)}" size="{sz}" '
                  f'material="mat_clutter_{mat}" group="{group}"/>\n')
    return s


def write_mjcf(path):
    s = '<!-- Generated by tools/gen_models.py: edit that script, not this file. -->\n'
    s += '<mujoco model="twinbench_twin">\n'
    s += '  <compiler angle="degree" autolimits="false"/>\n'
    s += '  <option gravity="0 0 -9.81" timestep="0.002"><flag contact="disable"/></option>\n'
    s += ('  <visual>\n'
          f'    <global offwidth="{WIDTH}" offheight="{HEIGHT}"/>\n'
          '    <quality offsamples="0" shadowsize="1024"/>\n'
          '    <map znear="0.01" zfar="50"/>\n'
          '    <headlight ambient="0.15 0.15 0.15" diffuse="0.1 0.1 0.1" specular="0 0 0"/>\n'
          '  </visual>\n')
    s += '  <statistic extent="1" center="0 0 1"/>\n'
    s += assets()
    s += robot_mjcf()
    s += room_mjcf()
    s += '  </worldbody>\n'
    s += '  <actuator>\n'
    for i in range(7):
        s += f'    <position name="arm{i + 1}" joint="arm{i + 1}" kp="2000"/>\n'
    s += '    <position name="head_pan" joint="head_pan" kp="200"/>\n'
    s += '    <position name="head_tilt" joint="head_tilt" kp="200"/>\n'
    s += '  </actuator>\n'
    s += '</mujoco>\n'
    with open(path, "w") as f:
        f.write(s)


# --------------------------------------------------------------------------------------
# URDF (nominal kinematics only; no visuals needed)
# --------------------------------------------------------------------------------------
def urdf_joint(name, kind, parent, child, pos, rot, lim=None):
    rpy = rpy_from_mat(rot)
    s = f'  <joint name="{name}" type="{kind}">\n'
    s += f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    s += f'    <origin xyz="{fmt(pos)}" rpy="{fmt(rpy)}"/>\n'
    if kind == "revolute":
        lo, hi = lim
        s += '    <axis xyz="0 0 1"/>\n'
        s += (f'    <limit lower="{math.radians(lo)!r}" upper="{math.radians(hi)!r}" '
              f'effort="200" velocity="2"/>\n')
    s += '  </joint>\n'
    return s


def write_urdf(path):
    links = ["world", "torso", "head_base", "head_pan", "head", "sensor", "sensor_right",
             "arm_base"] + [f"link{i + 1}" for i in range(7)] + ["tcp"]
    s = '<?xml version="1.0"?>\n<!-- Generated by tools/gen_models.py: edit that script. -->\n'
    s += '<robot name="twinbench_nominal">\n'
    for l in links:
        s += f'  <link name="{l}"/>\n'
    eye = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
    s += urdf_joint("torso_yaw", "revolute", "world", "torso", (0, 0, 0), eye, (-180, 180))
    s += urdf_joint("head_base_fixed", "fixed", "torso", "head_base", *T_TORSO_HEADBASE)
    for i, (parent, child, jname) in enumerate((("head_base", "head_pan", "head_pan"),
                                                 ("head_pan", "head", "head_tilt"))):
        p, r = dh_fixed_part(HEAD_DH[i])
        s += urdf_joint(jname, "revolute", parent, child, p, r, HEAD_RANGE_DEG[i])
    s += urdf_joint("sensor_fixed", "fixed", "head", "sensor", SENSOR_IN_HEAD, R_HEAD_SENSOR)
    s += urdf_joint("sensor_right_fixed", "fixed", "sensor", "sensor_right", (BASELINE, 0, 0), eye)
    s += urdf_joint("arm_base_fixed", "fixed", "torso", "arm_base", *T_TORSO_ARMBASE)
    parent = "arm_base"
    for i, row in enumerate(ARM_DH):
        p, r = dh_fixed_part(row)
        s += urdf_joint(f"arm{i + 1}", "revolute", parent, f"link{i + 1}", p, r, ARM_RANGE_DEG[i])
        parent = f"link{i + 1}"
    s += urdf_joint("tcp_fixed", "fixed", "link7", "tcp", *T_FLANGE_TCP)
    s += '</robot>\n'
    with open(path, "w") as f:
        f.write(s)


if __name__ == "__main__":
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    write_mjcf(os.path.join(root, "models", "twin.xml"))
    write_urdf(os.path.join(root, "models", "twin_nominal.urdf"))
    print(f"fovy = {FOVY_DEG:.6f} deg; wrote models/twin.xml and models/twin_nominal.urdf")
