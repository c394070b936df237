#!/usr/bin/env python3
"""Writes asteroid.obj: a lumpy rock (a UV sphere of 32 x 64 cells with one vertex at each pole, 3968 triangles, displaced by twelve
random low-frequency bumps, seeded), the model examples/asteroids/run.sh bakes.
Run once; the OBJ is kept beside it so the example needs nothing but the impostor tool."""
import math
import random

rng = random.Random(2007)  # the paper's year
bumps = []
for _ in range(12):
    d = [rng.uniform(-1, 1) for _ in range(3)]
    n = math.sqrt(sum(c * c for c in d))
    bumps.append(([c / n for c in d], rng.uniform(-0.16, 0.16)))
rings, segs = 32, 64


def radius(d, i, j):
    r = 1.0
    for b, a in bumps:
        r += a * math.exp(4.0 * (sum(x * y for x, y in zip(d, b)) - 1.0))
    return r


with open("asteroid.obj", "w") as o:
    o.write("# examples/asteroids/make_asteroid.py: a generated asteroid, public domain\n")
    # One vertex at each pole (so no degenerate fans), rings - 1 rings of segs vertices between.
    verts = [(0.0, radius((0.0, 1.0, 0.0), 0, 0), 0.0)]
    for i in range(1, rings):
        for j in range(segs):
            th, ph = math.pi * i / rings, 2 * math.pi * j / segs
            d = (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph))
            r = radius(d, i, j)
            verts.append(tuple(c * r for c in d))
    verts.append((0.0, -radius((0.0, -1.0, 0.0), 0, 0), 0.0))
    for v in verts:
        o.write("v %.6f %.6f %.6f\n" % v)
    ring = lambda i, j: 2 + (i - 1) * segs + j % segs  # 1-based index of ring i (1 .. rings - 1), column j
    south = len(verts)
    for j in range(segs):
        o.write("f 1 %d %d\n" % (ring(1, j + 1), ring(1, j)))
        o.write("f %d %d %d\n" % (south, ring(rings - 1, j), ring(rings - 1, j + 1)))
    for i in range(1, rings - 1):
        for j in range(segs):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
            o.write("f %d %d %d\nf %d %d %d\n" % (a, b, d, a, d, c))
