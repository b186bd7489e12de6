#!/usr/bin/env python3
"""Writes the 'files from other tools' fixtures next to this script (issue 11).

One procedural walk, written the ways other labs' tools write motion files. Nothing here comes
from a real file or from mograph: the walk, its forward kinematics and the file writers are this
script's own, so the values below are independent truth for the tests.

The walk (design values the tests check against):
  * a 19-joint biped, bones in cm: thigh 43, shin 42, foot to toe (0, -6, 14), spine 10 + 15,
    neck 22, head 8 + 17; standing height (toe to head top, legs straight) 169 cm;
  * walks an arc of radius 3 m at 1.1 m/s for 6 s at 30 fps (181 frames): 6.6 m travelled,
    turning left (from +x toward +z) by 1.1 * 6 / 3 rad = 126 degrees;
  * gait period 1 s; the hips height is set per frame so that the lowest foot point (ankle or
    toe) of the two legs is exactly on the floor (y = 0).

BVH files (Y up, cm, every rotation "Zrotation Xrotation Yrotation"):
  six_channels.bvh  every joint has 6 channels, the position channels repeat the OFFSET on every
                    frame (game-industry datasets, MotionBuilder exports); ROOT Hips OFFSET 0,
                    absolute positions. Adding them to the OFFSETs doubles every bone.
  static_root.bvh   a ROOT "Reference" that stays at the origin (6 channels, all 0); its child
                    Hips (OFFSET 0, 6 channels) carries the walk. A root-driven trajectory is 0 m.
  root_offset.bvh   ROOT Hips with OFFSET (0, 97, 0) (about 1 m, its rest height) and position
                    channels that already hold absolute positions. Adding floats the feet 0.97 m.
  game_export.bvh   all three at once: a static ROOT "Root", Hips below it with OFFSET (0, 97, 0)
                    and absolute local positions, 6 channels repeating the OFFSET everywhere else.
C3D files (Intel, float, mm, Z up, 30 Hz; 26 markers of the CMU set placed on the joints):
  walk_markers.c3d  the walk as markers (pelvis LFWT RFWT LBWT RBWT, knees, ankles, heels, toes,
                    head, C7, CLAV, shoulders, elbows, wrists).
  latin1_label.c3d  the same, with the subject prefix of one label in Latin-1: b"M\\xfcller:C7"
                    (0xFC, an u-umlaut, not valid UTF-8).
Run: python3 tests/data/other_tools/make_fixtures.py
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
FPS = 30
FRAMES = 181
RADIUS = 300.0     # cm
SPEED = 110.0      # cm/s
PERIOD = 1.0       # s, one stride (two steps)
HIP_SWING = 25.0   # degrees
HIPS_REST = 97.0   # cm: thigh + shin + ankle-to-sole + hip joint drop

# name, parent, offset (cm). End Sites have names ending in "_end".
SKELETON = [
    ("Hips", None, (0, 0, 0)),
    ("Spine", "Hips", (0, 10, 0)),
    ("Chest", "Spine", (0, 15, 0)),
    ("Neck", "Chest", (0, 22, 0)),
    ("Head", "Neck", (0, 8, 0)),
    ("Head_end", "Head", (0, 17, 0)),
    ("LeftArm", "Chest", (17, 18, 0)),
    ("LeftForeArm", "LeftArm", (0, -29, 0)),
    ("LeftHand", "LeftForeArm", (0, -26, 0)),
    ("LeftHand_end", "LeftHand", (0, -9, 0)),
    ("RightArm", "Chest", (-17, 18, 0)),
    ("RightForeArm", "RightArm", (0, -29, 0)),
    ("RightHand", "RightForeArm", (0, -26, 0)),
    ("RightHand_end", "RightHand", (0, -9, 0)),
    ("LeftUpLeg", "Hips", (9, -6, 0)),
    ("LeftLeg", "LeftUpLeg", (0, -43, 0)),
    ("LeftFoot", "LeftLeg", (0, -42, 0)),
    ("LeftFoot_end", "LeftFoot", (0, -6, 14)),
    ("RightUpLeg", "Hips", (-9, -6, 0)),
    ("RightLeg", "RightUpLeg", (0, -43, 0)),
    ("RightFoot", "RightLeg", (0, -42, 0)),
    ("RightFoot_end", "RightFoot", (0, -6, 14)),
]
INDEX = {n: i for i, (n, _, _) in enumerate(SKELETON)}
CHILDREN = {n: [c for c, p, _ in SKELETON if p == n] for n, _, _ in SKELETON}


# ---- rotations (3x3 lists) ----------------------------------------------------------------------
def rx(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def ry(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def apply(m, v):
    return tuple(sum(m[i][k] * v[k] for k in range(3)) for i in range(3))


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


# ---- the walk -------------------------------------------------------------------------------------
def pose(f):
    """Local rotations: {joint: (axis, degrees)} (one axis each, so Euler ZXY angles are exact),
    the hips' world position (cm) and yaw (degrees)."""
    t = f / FPS
    w = 2 * math.pi * t / PERIOD
    phi = SPEED * t / RADIUS                     # angle travelled on the arc
    yaw = 90.0 - math.degrees(phi)               # heading: +x at the start, turning toward +z
    rot = {}
    for side, sign in (("Left", 1), ("Right", -1)):
        ph = w if sign > 0 else w + math.pi
        hip = -HIP_SWING * math.sin(ph)          # negative X rotation swings the leg forward
        knee = 5 + 45 * max(0.0, math.cos(ph)) ** 2  # bent while the leg swings forward
        rot[side + "UpLeg"] = ("X", hip)
        rot[side + "Leg"] = ("X", knee)
        rot[side + "Foot"] = ("X", -(hip + knee))  # the sole stays parallel to the floor
        rot[side + "Arm"] = ("X", 0.6 * HIP_SWING * math.sin(ph))  # against the leg on its side
        rot[side + "ForeArm"] = ("X", -15.0)
    rot["Spine"] = ("Y", 6 * math.sin(w))
    rot["Chest"] = ("Y", -4 * math.sin(w))
    x = RADIUS * math.sin(phi)
    z = RADIUS * (1 - math.cos(phi))
    hips = (x, 0.0, z)
    # Hips height: the lowest foot point on the floor.
    world = fk(rot, hips, yaw)
    low = min(world[INDEX[n]][0][1] for n in ("LeftFoot", "LeftFoot_end", "RightFoot", "RightFoot_end"))
    return rot, (x, -low, z), yaw


def local_matrix(rot, name):
    if name not in rot:
        return [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    axis, deg = rot[name]
    return rx(deg) if axis == "X" else ry(deg)


def fk(rot, hips, yaw):
    """World (position, rotation) of every joint, the hips at `hips` turned by `yaw` about Y."""
    out = []
    for name, parent, off in SKELETON:
        if parent is None:
            r = ry(yaw)
            out.append((hips, r))
            continue
        pp, pr = out[INDEX[parent]]
        out.append((add(pp, apply(pr, off)), mul(pr, local_matrix(rot, name))))
    return out


FRAMES_DATA = [pose(f) for f in range(FRAMES)]


# ---- BVH writers ----------------------------------------------------------------------------------
def num(v):
    s = "%.4f" % v
    return "0" if s in ("-0.0000", "0.0000") else s.rstrip("0").rstrip(".")


def zxy(rot, name, yaw=None):
    """Zrotation Xrotation Yrotation values of a one-axis rotation."""
    if yaw is not None:
        return [0.0, 0.0, yaw]
    if name not in rot:
        return [0.0, 0.0, 0.0]
    axis, deg = rot[name]
    return [0.0, deg, 0.0] if axis == "X" else [0.0, 0.0, deg]


POS6 = "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
ROT3 = "CHANNELS 3 Zrotation Xrotation Yrotation"


def write_bvh(path, six_everywhere, static_root, hips_offset):
    """hips_offset: the Hips OFFSET written; its position channels hold absolute positions."""
    lines = ["HIERARCHY"]
    order = []  # (name, kind) in file order: kind = "static", "hips", "six", "three"

    def joint(name, depth, keyword):
        ind = "  " * depth
        kids = CHILDREN[name]
        off = hips_offset if name == "Hips" else SKELETON[INDEX[name]][2]
        lines.append(ind + keyword + " " + name)
        lines.append(ind + "{")
        lines.append(ind + "  OFFSET " + " ".join(num(v) for v in off))
        kind = "hips" if name == "Hips" else ("six" if six_everywhere else "three")
        lines.append(ind + "  " + (POS6 if kind != "three" else ROT3))
        order.append((name, kind))
        for k in kids:
            if k.endswith("_end"):
                lines.append(ind + "  End Site")
                lines.append(ind + "  {")
                lines.append(ind + "    OFFSET " + " ".join(num(v) for v in SKELETON[INDEX[k]][2]))
                lines.append(ind + "  }")
            else:
                joint(k, depth + 1, "JOINT")
        lines.append(ind + "}")

    if static_root:
        root = "Reference" if static_root is True else static_root
        lines += ["ROOT " + root, "{", "  OFFSET 0 0 0", "  " + POS6]
        order.append((root, "static"))
        joint("Hips", 1, "JOINT")
        lines.append("}")
    else:
        joint("Hips", 0, "ROOT")
    lines += ["MOTION", "Frames: %d" % FRAMES, "Frame Time: %.8f" % (1.0 / FPS)]
    for rot, hips, yaw in FRAMES_DATA:
        vals = []
        for name, kind in order:
            if kind == "static":
                vals += [0] * 6
            elif kind == "hips":
                vals += list(hips) + zxy(rot, name, yaw)
            elif kind == "six":
                vals += list(SKELETON[INDEX[name]][2]) + zxy(rot, name)
            else:
                vals += zxy(rot, name)
        lines.append(" ".join(num(v) for v in vals))
    with open(path, "w", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


# ---- C3D writer (Intel, float storage, one parameter block list) -----------------------------------
MARKERS = [  # label, joint, offset in the joint's frame (cm)
    ("LFWT", "Hips", (10, 4, 8)), ("RFWT", "Hips", (-10, 4, 8)),
    ("LBWT", "Hips", (8, 6, -9)), ("RBWT", "Hips", (-8, 6, -9)),
    ("LKNE", "LeftLeg", (5, 0, 0)), ("RKNE", "RightLeg", (-5, 0, 0)),
    ("LANK", "LeftFoot", (4, 0, 0)), ("RANK", "RightFoot", (-4, 0, 0)),
    ("LHEE", "LeftFoot", (0, -4, -6)), ("RHEE", "RightFoot", (0, -4, -6)),
    ("LTOE", "LeftFoot_end", (0, 2, 0)), ("RTOE", "RightFoot_end", (0, 2, 0)),
    ("LFHD", "Head", (6, 10, 8)), ("RFHD", "Head", (-6, 10, 8)),
    ("LBHD", "Head", (6, 10, -8)), ("RBHD", "Head", (-6, 10, -8)),
    ("C7", "Neck", (0, 2, -6)), ("CLAV", "Neck", (0, -4, 7)),
    ("LSHO", "LeftArm", (0, 4, 0)), ("RSHO", "RightArm", (0, 4, 0)),
    ("LELB", "LeftForeArm", (4, 0, 0)), ("RELB", "RightForeArm", (-4, 0, 0)),
    ("LWRA", "LeftHand", (3, 0, 2)), ("RWRA", "RightHand", (-3, 0, 2)),
    ("LWRB", "LeftHand", (3, 0, -2)), ("RWRB", "RightHand", (-3, 0, -2)),
]


def c3d_group(gid, name):
    n = name.encode()
    return struct.pack("<bb", len(n), -gid) + n + struct.pack("<hB", 3, 0)


def c3d_param(gid, name, ptype, dims, data):
    n = name.encode()
    body = struct.pack("<bB", ptype, len(dims)) + bytes(dims) + data + b"\0"
    return struct.pack("<bb", len(n), gid) + n + struct.pack("<h", 2 + len(body)) + body


def write_c3d(path, labels):
    used = len(labels)
    width = max(len(l) for l in labels)
    lab = b"".join(l.ljust(width, b" ") for l in labels)
    params = b"".join([
        c3d_group(1, "POINT"),
        c3d_param(1, "USED", 2, [], struct.pack("<H", used)),
        c3d_param(1, "DATA_START", 2, [], struct.pack("<H", 4)),
        c3d_param(1, "SCALE", 4, [], struct.pack("<f", -1.0)),
        c3d_param(1, "RATE", 4, [], struct.pack("<f", float(FPS))),
        c3d_param(1, "FRAMES", 2, [], struct.pack("<H", FRAMES)),
        c3d_param(1, "UNITS", -1, [2], b"mm"),
        c3d_param(1, "LABELS", -1, [width, used], lab),
    ]) + b"\0\0"
    assert 4 + len(params) <= 2 * 512
    header = struct.pack("<BBHHHHHfHHf", 2, 0x50, used, 0, 1, FRAMES, 0, -1.0, 4, 0, float(FPS))
    out = header.ljust(512, b"\0")
    out += (struct.pack("<BBBB", 1, 0x50, 2, 84) + params).ljust(2 * 512, b"\0")
    for rot, hips, yaw in FRAMES_DATA:
        world = fk(rot, hips, yaw)
        for _, j, off in MARKERS:
            p, r = world[INDEX[j]]
            x, y, z = (10.0 * v for v in add(p, apply(r, off)))  # cm -> mm
            out += struct.pack("<4f", x, -z, y, 1.0)              # Y up -> Z up
    with open(path, "wb") as f:
        f.write(out)


if __name__ == "__main__":
    write_bvh(os.path.join(HERE, "six_channels.bvh"), True, False, (0, 0, 0))
    write_bvh(os.path.join(HERE, "static_root.bvh"), False, True, (0, 0, 0))
    write_bvh(os.path.join(HERE, "root_offset.bvh"), False, False, (0, HIPS_REST, 0))
    write_bvh(os.path.join(HERE, "game_export.bvh"), True, "Root", (0, HIPS_REST, 0))
    labels = [m[0].encode() for m in MARKERS]
    write_c3d(os.path.join(HERE, "walk_markers.c3d"), labels)
    labels[labels.index(b"C7")] = b"M\xfcller:C7"
    write_c3d(os.path.join(HERE, "latin1_label.c3d"), labels)
    print("wrote 6 files to", os.path.relpath(HERE))
