#!/usr/bin/env python3
"""Writes the simplified Panda link meshes and panda.urdf (python3 stdlib only).

Franka's own meshes are not redistributable here, so every link is a small union of closed
prisms (cylinders and convex polygon extrusions) placed in the link frame. Arm links are
written as OBJ (polygon caps, so the loader's fan triangulation is exercised), the hand and
fingers as binary STL. The same primitive table gives the URDF <collision> primitives and
the <inertial> blocks (mass spread over the primitives by volume), so the three always agree.

Kinematics: Craig (modified) DH parameters published by Franka Emika for the Panda
(d1 = 0.333, d3 = 0.316, a4 = 0.0825, a5 = -0.0825, d5 = 0.384, a7 = 0.088, flange
d = 0.107; hand rotated -45 deg about the flange z; fingers 0.0584 above the hand base,
TCP 0.1034). A modified-DH row (a, d, alpha) becomes a URDF origin
xyz = (a, -sin(alpha) d, cos(alpha) d), rpy = (alpha, 0, 0).

Run from anywhere:  python3 assets/robots/panda/make_meshes.py
Output is deterministic (fixed formatting, no timestamps).
"""

import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
MESH_DIR = os.path.join(HERE, "meshes")
SEGMENTS = 24  # polygon sides of every cylinder

# ---------------------------------------------------------------------------------------------
# Primitives. A primitive is a convex polygon (in its local x-y plane, counter-clockwise) swept
# along local z from -h/2 to h/2, then rotated by rpy and moved to xyz in the link frame.
# ("cyl", r, h, xyz, rpy) | ("box", sx, sy, sz, xyz, rpy) | ("prism", [(x, y)...], h, xyz, rpy)
# ---------------------------------------------------------------------------------------------
HALF_PI = math.pi / 2


def cyl_z(r, z0, z1, x=0.0, y=0.0):
    return ("cyl", r, z1 - z0, (x, y, 0.5 * (z0 + z1)), (0.0, 0.0, 0.0))


def cyl_y(r, y0, y1, x=0.0, z=0.0):
    # local z -> link y: rotate -90 deg about x.
    return ("cyl", r, y1 - y0, (x, 0.5 * (y0 + y1), z), (-HALF_PI, 0.0, 0.0))


def cyl_x(r, x0, x1, y=0.0, z=0.0):
    # local z -> link x: rotate +90 deg about y.
    return ("cyl", r, x1 - x0, (0.5 * (x0 + x1), y, z), (0.0, HALF_PI, 0.0))


def rounded_finger_section(y0, y1, z0, z1):
    """Finger cross-section in the (y, z) plane: a rectangle with a half-disc tip at z1."""
    r = 0.5 * (y1 - y0)
    yc = 0.5 * (y0 + y1)
    zc = z1 - r
    pts = [(y0, z0), (y1, z0)]
    n = 8
    for i in range(n + 1):
        a = math.pi * i / n  # 0 at +y side, pi at -y side, over the top
        pts.append((yc + r * math.cos(a), zc + r * math.sin(a)))
    return pts


# Finger: 22 mm wide (x), 18 mm thick (y), 54 mm long (z), inner face on the finger's y = 0
# plane, rounded tip. The prism's local (x, y) = link (y, z), local z = link x.
FINGER_SECTION = rounded_finger_section(0.0, 0.018, 0.0, 0.054)
FINGER = ("prism", FINGER_SECTION, 0.022, (0.0, 0.0, 0.0), (HALF_PI, 0.0, HALF_PI))

# Hand: 60 mm deep (x), 200 mm wide (y, the finger travel direction), 58 mm tall, with the two
# top edges chamfered. Local (x, y) = link (x, z), local z = link -y.
HAND_SECTION = [(-0.03, 0.0), (0.03, 0.0), (0.03, 0.045), (0.018, 0.058), (-0.018, 0.058),
                (-0.03, 0.045)]
HAND = ("prism", HAND_SECTION, 0.2, (0.0, 0.0, 0.0), (HALF_PI, 0.0, 0.0))

LINKS = {
    # name: (mesh file, primitives, mass in kg)
    "panda_link0": ("link0.obj", [cyl_z(0.10, 0.0, 0.03), cyl_z(0.07, 0.03, 0.15)], 2.92),
    "panda_link1": ("link1.obj", [cyl_z(0.065, -0.19, -0.065), cyl_y(0.065, -0.07, 0.07)],
                    4.97),
    "panda_link2": ("link2.obj", [cyl_z(0.065, -0.07, 0.07), cyl_y(0.06, -0.19, -0.07)], 0.65),
    "panda_link3": ("link3.obj", [cyl_z(0.06, -0.13, -0.055), cyl_x(0.055, -0.05, 0.03),
                                  cyl_y(0.06, -0.065, 0.065, x=0.0825)], 3.23),
    "panda_link4": ("link4.obj", [cyl_z(0.06, -0.065, 0.065), cyl_x(0.055, -0.06, -0.03),
                                  cyl_y(0.06, 0.065, 0.19, x=-0.0825)], 3.59),
    "panda_link5": ("link5.obj", [cyl_z(0.06, -0.25, -0.065), cyl_y(0.06, -0.065, 0.065)],
                    1.23),
    "panda_link6": ("link6.obj", [cyl_z(0.055, -0.06, 0.06), cyl_x(0.045, 0.055, 0.09),
                                  cyl_y(0.05, -0.05, 0.05, x=0.088)], 1.67),
    "panda_link7": ("link7.obj", [cyl_z(0.05, 0.045, 0.107), cyl_x(0.02, 0.05, 0.08, z=0.075)], 0.74),
    "panda_hand": ("hand.stl", [HAND], 0.73),
    "panda_leftfinger": ("finger.stl", [FINGER], 0.015),
    "panda_rightfinger": ("finger.stl", [FINGER], 0.015),
}
# The right finger uses the left finger's mesh turned half a turn about z (as in Franka's
# description), so both fingers' inner faces look at the TCP.
VISUAL_RPY = {"panda_rightfinger": (0.0, 0.0, math.pi)}

# ---------------------------------------------------------------------------------------------
# Small linear algebra.
# ---------------------------------------------------------------------------------------------


def rpy_matrix(rpy):
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y),
                              math.sin(y))
    # URDF: R = Rz(yaw) Ry(pitch) Rx(roll)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def mat_vec(m, v):
    return tuple(sum(m[i][k] * v[k] for k in range(3)) for i in range(3))


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(m):
    return [[m[j][i] for j in range(3)] for i in range(3)]


def section(prim):
    kind = prim[0]
    if kind == "cyl":
        r = prim[1]
        return [(r * math.cos(2 * math.pi * i / SEGMENTS), r * math.sin(2 * math.pi * i / SEGMENTS))
                for i in range(SEGMENTS)], prim[2], prim[3], prim[4]
    if kind == "box":
        sx, sy, sz = prim[1], prim[2], prim[3]
        return [(-sx / 2, -sy / 2), (sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2)], sz, \
            prim[4], prim[5]
    return prim[1], prim[2], prim[3], prim[4]


def prism_polys(prim):
    """Vertices and polygon faces (outward, counter-clockwise) of one primitive in link frame."""
    poly, h, xyz, rpy = section(prim)
    rot = rpy_matrix(rpy)
    n = len(poly)
    verts = []
    for z in (-h / 2, h / 2):
        for (x, y) in poly:
            p = mat_vec(rot, (x, y, z))
            verts.append((p[0] + xyz[0], p[1] + xyz[1], p[2] + xyz[2]))
    faces = [list(range(n - 1, -1, -1)), list(range(n, 2 * n))]  # bottom (reversed), top
    for i in range(n):
        j = (i + 1) % n
        faces.append([i, j, n + j, n + i])
    return verts, faces


def polygon_area_centroid(poly):
    a = cx = cy = 0.0
    for i in range(len(poly)):
        x0, y0 = poly[i]
        x1, y1 = poly[(i + 1) % len(poly)]
        c = x0 * y1 - x1 * y0
        a += c
        cx += (x0 + x1) * c
        cy += (y0 + y1) * c
    a *= 0.5
    return a, cx / (6 * a), cy / (6 * a)


def prism_inertia(prim):
    """Volume, centroid (link frame) and inertia about the centroid per unit density."""
    poly, h, xyz, rpy = section(prim)
    area, cx, cy = polygon_area_centroid(poly)
    # Second moments of the section about its centroid (shoelace formulas).
    ixx = iyy = ixy = 0.0
    for i in range(len(poly)):
        x0, y0 = poly[i][0] - cx, poly[i][1] - cy
        x1, y1 = poly[(i + 1) % len(poly)][0] - cx, poly[(i + 1) % len(poly)][1] - cy
        c = x0 * y1 - x1 * y0
        ixx += (y0 * y0 + y0 * y1 + y1 * y1) * c  # integral of y^2
        iyy += (x0 * x0 + x0 * x1 + x1 * x1) * c  # integral of x^2
        ixy += (x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * c  # integral of x y
    sy2, sx2, sxy = ixx / 12, iyy / 12, ixy / 24
    vol = area * h
    sz2 = area * h ** 3 / 12
    # Covariance (integral of r r^T) in the local frame, then inertia = tr(C) I - C.
    cov = [[sx2 * h, sxy * h, 0.0], [sxy * h, sy2 * h, 0.0], [0.0, 0.0, sz2]]
    rot = rpy_matrix(rpy)
    cov = mat_mul(mat_mul(rot, cov), transpose(rot))
    centre = mat_vec(rot, (cx, cy, 0.0))
    centre = (centre[0] + xyz[0], centre[1] + xyz[1], centre[2] + xyz[2])
    return vol, centre, cov


def link_inertial(prims, mass, visual_rpy):
    parts = [prism_inertia(p) for p in prims]
    total = sum(v for v, _, _ in parts)
    com = tuple(sum(v * c[i] for v, c, _ in parts) / total for i in range(3))
    cov = [[0.0] * 3 for _ in range(3)]
    for v, c, cv in parts:
        d = [c[i] - com[i] for i in range(3)]
        for i in range(3):
            for j in range(3):
                cov[i][j] += cv[i][j] + v * d[i] * d[j]
    rot = rpy_matrix(visual_rpy)
    cov = mat_mul(mat_mul(rot, cov), transpose(rot))
    com = mat_vec(rot, com)
    rho = mass / total
    tr = cov[0][0] + cov[1][1] + cov[2][2]
    inertia = [[rho * ((tr if i == j else 0.0) - cov[i][j]) for j in range(3)] for i in range(3)]
    # Products of inertia that are zero by symmetry come out as rounding noise; drop it.
    inertia = [[0.0 if abs(v) < 1e-12 else v for v in row] for row in inertia]
    return com, inertia


# ---------------------------------------------------------------------------------------------
# Writers.
# ---------------------------------------------------------------------------------------------


def fmt(x):
    """15 significant digits (pi / 2 to 1e-15), no negative zero."""
    if abs(x) < 1e-15:
        return "0"
    return "%.15g" % x


def write_obj(path, prims, name):
    lines = ["# %s: simplified Panda link, metres, link frame (make_meshes.py)" % name]
    base = 0
    for k, prim in enumerate(prims):
        verts, faces = prism_polys(prim)
        lines.append("o part%d" % k)
        lines += ["v %s %s %s" % tuple(fmt(c) for c in v) for v in verts]
        # Relative (negative) indices in odd parts, absolute in even ones: both OBJ forms.
        if k % 2 == 0:
            lines += ["f " + " ".join(str(base + i + 1) for i in f) for f in faces]
        else:
            lines += ["f " + " ".join(str(i - len(verts)) for i in f) for f in faces]
        base += len(verts)
    with open(path, "w", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")


def write_stl(path, prims, name):
    tris = []
    for prim in prims:
        verts, faces = prism_polys(prim)
        for f in faces:
            for i in range(1, len(f) - 1):
                tris.append((verts[f[0]], verts[f[i]], verts[f[i + 1]]))
    header = ("gendp simplified Panda %s (make_meshes.py)" % name).encode("ascii")
    out = bytearray(header.ljust(80, b" "))
    out += struct.pack("<I", len(tris))
    for a, b, c in tris:
        u = [b[i] - a[i] for i in range(3)]
        v = [c[i] - a[i] for i in range(3)]
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        ln = math.sqrt(sum(x * x for x in n)) or 1.0
        out += struct.pack("<3f", *(x / ln for x in n))
        for p in (a, b, c):
            out += struct.pack("<3f", *p)
        out += struct.pack("<H", 0)
    with open(path, "wb") as fh:
        fh.write(bytes(out))


# ---------------------------------------------------------------------------------------------
# URDF.
# ---------------------------------------------------------------------------------------------

# Modified DH rows (a_{i-1}, d_i, alpha_{i-1}) and limits (lower, upper, velocity, effort) of
# Franka's published Panda data.
ARM_JOINTS = [
    (0.0, 0.333, 0.0, (-2.8973, 2.8973, 2.1750, 87.0)),
    (0.0, 0.0, -HALF_PI, (-1.7628, 1.7628, 2.1750, 87.0)),
    (0.0, 0.316, HALF_PI, (-2.8973, 2.8973, 2.1750, 87.0)),
    (0.0825, 0.0, HALF_PI, (-3.0718, -0.0698, 2.1750, 87.0)),
    (-0.0825, 0.384, -HALF_PI, (-2.8973, 2.8973, 2.6100, 12.0)),
    (0.0, 0.0, HALF_PI, (-0.0175, 3.7525, 2.6100, 12.0)),
    (0.088, 0.0, HALF_PI, (-2.8973, 2.8973, 2.6100, 12.0)),
]
FLANGE_D = 0.107
FINGER_Z = 0.0584
TCP_Z = 0.1034


def origin(xyz, rpy):
    return '<origin xyz="%s %s %s" rpy="%s %s %s"/>' % tuple(fmt(c) for c in (*xyz, *rpy))


def prim_collision(prim, visual_rpy):
    if prim[0] == "cyl":
        geom = '<cylinder radius="%s" length="%s"/>' % (fmt(prim[1]), fmt(prim[2]))
        xyz, rpy = prim[3], prim[4]
    else:
        # Prisms (hand, finger) collide as their bounding box in the link frame.
        verts, _ = prism_polys(prim)
        lo = [min(v[i] for v in verts) for i in range(3)]
        hi = [max(v[i] for v in verts) for i in range(3)]
        geom = '<box size="%s %s %s"/>' % tuple(fmt(hi[i] - lo[i]) for i in range(3))
        xyz, rpy = tuple(0.5 * (lo[i] + hi[i]) for i in range(3)), (0.0, 0.0, 0.0)
    if visual_rpy != (0.0, 0.0, 0.0):
        rot = rpy_matrix(visual_rpy)
        xyz = mat_vec(rot, xyz)
        assert rpy == (0.0, 0.0, 0.0) and visual_rpy[:2] == (0.0, 0.0)
        rpy = visual_rpy
    return "      <collision>%s<geometry>%s</geometry></collision>" % (origin(xyz, rpy), geom)


def link_xml(name):
    mesh, prims, mass = LINKS[name]
    vrpy = VISUAL_RPY.get(name, (0.0, 0.0, 0.0))
    com, inertia = link_inertial(prims, mass, vrpy)
    out = ['  <link name="%s">' % name]
    out.append('    <visual>%s<geometry><mesh filename="meshes/%s" scale="1 1 1"/></geometry>'
               '</visual>' % (origin((0, 0, 0), vrpy), mesh))
    out += [prim_collision(p, vrpy) for p in prims]
    out.append('    <inertial>%s<mass value="%s"/>' % (origin(com, (0, 0, 0)), fmt(mass)))
    out.append('      <inertia ixx="%.4e" ixy="%.4e" ixz="%.4e" iyy="%.4e" iyz="%.4e" '
               'izz="%.4e"/></inertial>' % (inertia[0][0], inertia[0][1], inertia[0][2],
                                             inertia[1][1], inertia[1][2], inertia[2][2]))
    out.append("  </link>")
    return "\n".join(out)


def tiny_link(name):
    return ('  <link name="%s"><inertial><origin xyz="0 0 0"/><mass value="0.001"/>'
            '<inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial>'
            "</link>" % name)


def write_urdf(path):
    out = ['<?xml version="1.0"?>',
           "<!-- Generated by make_meshes.py (edit the script, not this file). A Franka-Panda-",
           "     like 7-DoF arm with parallel gripper from Franka's published kinematic data;",
           "     simplified meshes; see README.md for where every number comes from. -->",
           '<robot name="panda">']
    out.append(link_xml("panda_link0"))
    for i, (a, d, alpha, (lo, hi, vel, eff)) in enumerate(ARM_JOINTS):
        xyz = (a, -math.sin(alpha) * d, math.cos(alpha) * d)
        out.append(link_xml("panda_link%d" % (i + 1)))
        out.append('  <joint name="panda_joint%d" type="revolute">' % (i + 1))
        out.append('    <parent link="panda_link%d"/><child link="panda_link%d"/>' % (i, i + 1))
        out.append("    %s<axis xyz=\"0 0 1\"/>" % origin(xyz, (alpha, 0, 0)))
        out.append('    <limit lower="%s" upper="%s" velocity="%s" effort="%s"/>'
                   % (fmt(lo), fmt(hi), fmt(vel), fmt(eff)))
        out.append("  </joint>")
    out.append(tiny_link("panda_link8"))
    out.append('  <joint name="panda_joint8" type="fixed">'
               '<parent link="panda_link7"/><child link="panda_link8"/>'
               "%s</joint>" % origin((0, 0, FLANGE_D), (0, 0, 0)))
    out.append(link_xml("panda_hand"))
    out.append('  <joint name="panda_hand_joint" type="fixed">'
               '<parent link="panda_link8"/><child link="panda_hand"/>'
               "%s</joint>" % origin((0, 0, 0), (0, 0, -math.pi / 4)))
    for side, axis in (("left", "0 1 0"), ("right", "0 -1 0")):
        out.append(link_xml("panda_%sfinger" % side))
        j = 1 if side == "left" else 2
        out.append('  <joint name="panda_finger_joint%d" type="prismatic">' % j)
        out.append('    <parent link="panda_hand"/><child link="panda_%sfinger"/>' % side)
        out.append('    %s<axis xyz="%s"/>' % (origin((0, 0, FINGER_Z), (0, 0, 0)), axis))
        out.append('    <limit lower="0.0" upper="0.04" velocity="0.2" effort="20.0"/>')
        if j == 2:
            out.append('    <mimic joint="panda_finger_joint1" multiplier="1" offset="0"/>')
        out.append("  </joint>")
    out.append(tiny_link("panda_tcp"))
    out.append('  <joint name="panda_tcp_joint" type="fixed">'
               '<parent link="panda_hand"/><child link="panda_tcp"/>'
               "%s</joint>" % origin((0, 0, TCP_Z), (0, 0, 0)))
    out.append("</robot>")
    with open(path, "w", newline="\n") as fh:
        fh.write("\n".join(out) + "\n")


def main():
    os.makedirs(MESH_DIR, exist_ok=True)
    written = set()
    for name, (mesh, prims, _) in LINKS.items():
        if mesh in written:
            continue
        written.add(mesh)
        path = os.path.join(MESH_DIR, mesh)
        (write_obj if mesh.endswith(".obj") else write_stl)(path, prims, name)
    write_urdf(os.path.join(HERE, "panda.urdf"))


if __name__ == "__main__":
    main()
