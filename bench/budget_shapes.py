#!/usr/bin/env python3
"""Generated shapes for bench/budget_table.sh, written as OBJ into the folder given: a unit sphere
(icosphere, 5 subdivisions), a torus (R 0.7, r 0.25, 48 x 24) and three stacked boards 0.04 thick with a
rod 0.03 wide beside them (thin parts at every screen size)."""
import math
import os
import sys


def write(path, vs, fs):
    with open(path, "w") as o:
        for p in vs:
            o.write("v %r %r %r\n" % p)
        for t in fs:
            o.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


def icosphere(levels):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
         (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
         (6, 2, 10), (8, 6, 7), (9, 8, 1)]

    def unit(p):
        n = math.sqrt(sum(c * c for c in p))
        return tuple(c / n for c in p)

    v = [unit(p) for p in v]
    for _ in range(levels):
        mid = {}
        g = []

        def m(a, b):
            k = (min(a, b), max(a, b))
            if k not in mid:
                v.append(unit(tuple((v[a][i] + v[b][i]) / 2 for i in range(3))))
                mid[k] = len(v) - 1
            return mid[k]

        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            g += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = g
    return v, f


def torus(R, r, ring, tube):
    vs, fs = [], []
    for i in range(ring):
        for j in range(tube):
            u, w = 2 * math.pi * i / ring, 2 * math.pi * j / tube
            vs.append(((R + r * math.cos(w)) * math.cos(u), (R + r * math.cos(w)) * math.sin(u), r * math.sin(w)))
    for i in range(ring):
        for j in range(tube):
            a, b = i * tube + j, ((i + 1) % ring) * tube + j
            c, d = ((i + 1) % ring) * tube + (j + 1) % tube, i * tube + (j + 1) % tube
            fs += [(a, b, c), (a, c, d)]
    return vs, fs


def boxes(specs):
    vs, fs = [], []
    for c, h in specs:
        x0, y0, z0 = (c[k] - h[k] for k in range(3))
        x1, y1, z1 = (c[k] + h[k] for k in range(3))
        base = len(vs)
        vs += [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1),
               (x0, y1, z1)]
        for t in [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (2, 3, 7), (2, 7, 6),
                  (1, 2, 6), (1, 6, 5), (0, 4, 7), (0, 7, 3)]:
            fs.append(tuple(base + k for k in t))
    return vs, fs


out = sys.argv[1]
os.makedirs(out, exist_ok=True)
write(os.path.join(out, "sphere.obj"), *icosphere(5))
write(os.path.join(out, "torus.obj"), *torus(0.7, 0.25, 48, 24))
write(os.path.join(out, "boards.obj"),
      *boxes([((0, -0.3 + 0.3 * k, 0), (0.6, 0.02, 0.4)) for k in range(3)] + [((0.65, 0, 0), (0.015, 0.5, 0.015))]))
