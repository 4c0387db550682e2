#!/usr/bin/env python3
"""Writes the vehicle's meshes (OBJ + MTL) into this folder: truck.obj, turntable.obj, basket.obj.

The meshes are ours, built from boxes and cylinders with flat normals so that assimp needs to
generate nothing. Units are metres; y is up, the boom plane is z = 0 and the turntable's pivot
(where boom 1 is pinned) is the origin. The cab is towards -x. Run it again after editing; the
output is deterministic and checked in.
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))

MATERIALS = {
    # name: diffuse colour (linear-ish sRGB)
    "chassis": (0.18, 0.19, 0.21),
    "body": (0.92, 0.93, 0.95),
    "cab": (0.85, 0.16, 0.12),
    "glass": (0.20, 0.30, 0.38),
    "tyre": (0.07, 0.07, 0.08),
    "rim": (0.62, 0.63, 0.66),
    "outrigger": (0.95, 0.72, 0.10),
    "pad": (0.25, 0.25, 0.27),
    "turntable": (0.35, 0.37, 0.40),
    "stripe": (0.95, 0.72, 0.10),
    # The basket's colour is distinctive on purpose: tests look for it at the projected platform.
    "basket": (1.00, 0.45, 0.00),
    "rail": (0.96, 0.96, 0.96),
}


class Mesh:
    def __init__(self):
        self.v, self.n, self.faces = [], [], []  # faces: (material, [(vi, ni), ...])

    def quad(self, material, corners, normal):
        base = len(self.v)
        self.v.extend(corners)
        self.n.append(normal)
        ni = len(self.n) - 1
        self.faces.append((material, [(base + i, ni) for i in range(len(corners))]))

    def box(self, material, lo, hi):
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        self.quad(material, [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (1, 0, 0))
        self.quad(material, [(x0, y0, z1), (x0, y1, z1), (x0, y1, z0), (x0, y0, z0)], (-1, 0, 0))
        self.quad(material, [(x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)], (0, 1, 0))
        self.quad(material, [(x0, y0, z1), (x0, y0, z0), (x1, y0, z0), (x1, y0, z1)], (0, -1, 0))
        self.quad(material, [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], (0, 0, 1))
        self.quad(material, [(x1, y0, z0), (x0, y0, z0), (x0, y1, z0), (x1, y1, z0)], (0, 0, -1))

    def cylinder(self, material, centre, radius, z0, z1, sides, cap_material=None, axis="z"):
        """A prism of `sides` faces along z (or y) through `centre` = (a, b)."""
        cap_material = cap_material or material

        def point(a, b, z):
            return (a, b, z) if axis == "z" else (a, z, b)

        def normal(a, b, z):
            return (a, b, z) if axis == "z" else (a, z, b)

        ca, cb = centre
        ring = [(ca + radius * math.cos(2 * math.pi * k / sides),
                 cb + radius * math.sin(2 * math.pi * k / sides)) for k in range(sides)]
        for k in range(sides):
            (a0, b0), (a1, b1) = ring[k], ring[(k + 1) % sides]
            mid = math.pi * (2 * k + 1) / sides
            nrm = normal(math.cos(mid), math.sin(mid), 0)
            corners = [point(a0, b0, z0), point(a1, b1, z0), point(a1, b1, z1), point(a0, b0, z1)]
            if axis == "y":
                corners.reverse()
            self.quad(material, corners, nrm)
        top = [point(a, b, z1) for a, b in ring]
        bottom = [point(a, b, z0) for a, b in reversed(ring)]
        if axis == "y":
            top, bottom = list(reversed(top)), list(reversed(bottom))
        self.quad(cap_material, top, normal(0, 0, 1))
        self.quad(cap_material, bottom, normal(0, 0, -1))

    def write(self, name, comment):
        obj_path = os.path.join(HERE, name + ".obj")
        used = sorted({m for m, _ in self.faces}, key=list(MATERIALS).index)
        with open(os.path.join(HERE, name + ".mtl"), "w") as mtl:
            mtl.write("# boomsim %s materials, written by make_meshes.py\n" % name)
            for m in used:
                r, g, b = MATERIALS[m]
                mtl.write("newmtl %s\nKd %.3f %.3f %.3f\nKa 0 0 0\nKs 0.2 0.2 0.2\nNs 32\n\n"
                          % (m, r, g, b))
        with open(obj_path, "w") as obj:
            obj.write("# boomsim %s: %s\n# written by make_meshes.py; metres, y up\n"
                      % (name, comment))
            obj.write("mtllib %s.mtl\n" % name)
            for x, y, z in self.v:
                obj.write("v %.4f %.4f %.4f\n" % (x, y, z))
            for x, y, z in self.n:
                obj.write("vn %.4f %.4f %.4f\n" % (x, y, z))
            current = None
            for m, idx in self.faces:
                if m != current:
                    obj.write("usemtl %s\n" % m)
                    current = m
                obj.write("f " + " ".join("%d//%d" % (v + 1, n + 1) for v, n in idx) + "\n")


GROUND = -2.4   # ground level below the pivot [m]
DECK = -0.75    # top of the truck's deck


def truck():
    m = Mesh()
    # Frame rails and deck body (rear at x = +2.6, cab behind x = -4.4).
    m.box("chassis", (-6.6, -1.65, -0.55), (2.8, -1.25, 0.55))
    m.box("body", (-4.3, -1.25, -1.2), (2.6, DECK, 1.2))
    m.box("stripe", (-4.3, -1.25, 1.2), (2.6, -1.1, 1.21))
    m.box("stripe", (-4.3, -1.25, -1.21), (2.6, -1.1, -1.2))
    # Cab with windscreen and side windows.
    m.box("cab", (-6.6, -1.65, -1.2), (-4.45, 0.55, 1.2))
    m.box("glass", (-6.62, -0.35, -1.0), (-6.58, 0.35, 1.0))
    m.box("glass", (-6.2, -0.35, 1.2), (-4.9, 0.35, 1.22))
    m.box("glass", (-6.2, -0.35, -1.22), (-4.9, 0.35, -1.2))
    m.box("chassis", (-6.75, -1.75, -1.25), (-6.55, -1.45, 1.25))  # bumper
    # Wheels: front axle and a rear tandem.
    r = 0.55
    for x in (-5.6, 0.4, 1.7):
        for side in (-1, 1):
            z_in, z_out = (0.75, 1.15) if side > 0 else (-1.15, -0.75)
            m.cylinder("tyre", (x, GROUND + r), r, z_in, z_out, 16)
            hub_z = (z_out, z_out + 0.02) if side > 0 else (z_in - 0.02, z_in)
            m.cylinder("rim", (x, GROUND + r), 0.3, hub_z[0], hub_z[1], 12)
    # Outriggers: beams out to both sides, legs down to pads on the ground.
    for x in (-3.9, 2.3):
        m.box("outrigger", (x - 0.15, -1.55, -2.3), (x + 0.15, -1.25, 2.3))
        for side in (-1, 1):
            z = 2.1 * side
            m.box("outrigger", (x - 0.12, GROUND + 0.1, z - 0.12), (x + 0.12, -1.25, z + 0.12))
            m.box("pad", (x - 0.35, GROUND, z - 0.35), (x + 0.35, GROUND + 0.1, z + 0.35))
    # Boom rest on the cab roof side.
    m.box("chassis", (-4.4, DECK, -0.1), (-4.2, 0.2, 0.1))
    m.write("truck", "chassis, cab, wheels and outriggers")


def turntable():
    m = Mesh()
    m.cylinder("turntable", (0, 0), 1.0, DECK, DECK + 0.25, 24, axis="y")
    # Mast carrying boom 1's pin at the origin.
    m.box("turntable", (-0.45, DECK + 0.25, -0.5), (0.45, 0.25, -0.3))
    m.box("turntable", (-0.45, DECK + 0.25, 0.3), (0.45, 0.25, 0.5))
    m.cylinder("chassis", (0, 0), 0.12, -0.55, 0.55, 12)  # the pin
    m.write("turntable", "slewing ring and mast with boom 1's pin at the origin")


def basket():
    m = Mesh()
    # Origin: the platform point (tip of boom 2). A bracket encloses the boom's end there, the
    # basket hangs below and in front of it and stays level.
    m.box("basket", (-0.35, -0.35, -0.45), (0.35, 0.35, 0.45))
    m.box("basket", (-0.1, -1.1, -0.15), (0.1, -0.35, 0.15))
    floor = -1.25
    x0, x1, z0, z1 = -0.2, 1.2, -0.9, 0.9
    m.box("basket", (x0, floor - 0.1, z0), (x1, floor, z1))
    # Toe boards and mid panel in the basket colour, railing in white.
    for lo, hi in (((x0, floor, z0), (x1, floor + 0.55, z0 + 0.04)),
                   ((x0, floor, z1 - 0.04), (x1, floor + 0.55, z1)),
                   ((x1 - 0.04, floor, z0), (x1, floor + 0.55, z1)),
                   ((x0, floor, z0), (x0 + 0.04, floor + 0.55, z1))):
        m.box("basket", lo, hi)
    top = floor + 1.1
    for x in (x0, x1):
        for z in (z0, z1):
            m.box("rail", (x - 0.03, floor, z - 0.03), (x + 0.03, top, z + 0.03))
    for lo, hi in (((x0, top - 0.05, z0), (x1, top, z0 + 0.05)),
                   ((x0, top - 0.05, z1 - 0.05), (x1, top, z1)),
                   ((x1 - 0.05, top - 0.05, z0), (x1, top, z1)),
                   ((x0, top - 0.05, z0), (x0 + 0.05, top, z1))):
        m.box("rail", lo, hi)
    m.write("basket", "work platform with railing; origin at the tip of boom 2")


if __name__ == "__main__":
    truck()
    turntable()
    basket()
