// Meshes with answers known in closed form, generated for the tests.
#pragma once

#include <cmath>
#include <algorithm>
#include <map>
#include <utility>

#include "libtrace/mesh.h"

namespace analytic {

// Icosahedron subdivided `levels` times, vertices on the sphere; counter-clockwise seen from outside
// (or from inside when `inward`).
inline libtrace::Mesh sphere(glm::dvec3 c, double r, int levels, bool inward = false) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<glm::dvec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
    std::vector<glm::uvec3> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (auto& p : v) p = glm::normalize(p);
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back(glm::normalize(v[a] + v[b]));
            return mid[key] = uint32_t(v.size() - 1);
        };
        std::vector<glm::uvec3> g;
        for (const auto& tri : f) {
            uint32_t a = midpoint(tri.x, tri.y), b = midpoint(tri.y, tri.z), cc = midpoint(tri.z, tri.x);
            g.push_back({tri.x, a, cc});
            g.push_back({tri.y, b, a});
            g.push_back({tri.z, cc, b});
            g.push_back({a, b, cc});
        }
        f = g;
    }
    libtrace::Mesh m;
    for (const auto& p : v) {
        m.positions.push_back(c + p * r);
        m.normals.push_back(glm::vec3(inward ? -p : p));
    }
    for (auto tri : f) m.triangles.push_back(inward ? glm::uvec3(tri.x, tri.z, tri.y) : tri);
    return m;
}

// Axis-aligned cube [c - h, c + h]^3, each face an n x n grid of quads (two triangles each), outward.
inline libtrace::Mesh cube(glm::dvec3 c, double h, int n) {
    libtrace::Mesh m;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = -1; side <= 1; side += 2) {
            const int a = (axis + 1) % 3, b = (axis + 2) % 3;
            const uint32_t base = uint32_t(m.positions.size());
            for (int j = 0; j <= n; ++j)
                for (int i = 0; i <= n; ++i) {
                    glm::dvec3 p = c;
                    p[axis] += side * h;
                    p[a] += h * (2.0 * i / n - 1.0);
                    p[b] += h * (2.0 * j / n - 1.0);
                    m.positions.push_back(p);
                    glm::vec3 nn(0.0f);
                    nn[axis] = float(side);
                    m.normals.push_back(nn);
                }
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    uint32_t p00 = base + uint32_t(j * (n + 1) + i), p10 = p00 + 1,
                             p01 = p00 + uint32_t(n + 1), p11 = p01 + 1;
                    // (a, b, axis) is right-handed, so counter-clockwise in (a, b) faces +axis.
                    if (side > 0) {
                        m.triangles.push_back({p00, p10, p11});
                        m.triangles.push_back({p00, p11, p01});
                    } else {
                        m.triangles.push_back({p00, p11, p10});
                        m.triangles.push_back({p00, p01, p11});
                    }
                }
        }
    return m;
}

// Torus around the z axis: ring radius R, tube radius r, outward.
inline libtrace::Mesh torus(glm::dvec3 c, double R, double r, int ring, int tube) {
    libtrace::Mesh m;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < ring; ++i)
        for (int j = 0; j < tube; ++j) {
            double u = 2 * pi * i / ring, v = 2 * pi * j / tube;
            glm::dvec3 dir(std::cos(u), std::sin(u), 0.0);
            glm::dvec3 n = dir * std::cos(v) + glm::dvec3(0, 0, std::sin(v));
            m.positions.push_back(c + dir * R + n * r);
            m.normals.push_back(glm::vec3(n));
        }
    auto id = [&](int i, int j) { return uint32_t(((i + ring) % ring) * tube + (j + tube) % tube); };
    for (int i = 0; i < ring; ++i)
        for (int j = 0; j < tube; ++j) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return m;
}

// A single square in the plane z = c.z, facing +z: an open surface.
inline libtrace::Mesh quad(glm::dvec3 c, double h) {
    libtrace::Mesh m;
    m.positions = {c + glm::dvec3(-h, -h, 0), c + glm::dvec3(h, -h, 0), c + glm::dvec3(h, h, 0),
                   c + glm::dvec3(-h, h, 0)};
    m.normals.assign(4, glm::vec3(0, 0, 1));
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
}

// cube() with a colour per face (vertex colours, linear RGBA): -x, +x, -y, +y, -z, +z in that order.
inline const glm::vec4* faceColours() {
    static const glm::vec4 c[6] = {{0.8f, 0.1f, 0.1f, 1.0f}, {0.1f, 0.7f, 0.1f, 1.0f}, {0.1f, 0.1f, 0.8f, 1.0f},
                                   {0.9f, 0.8f, 0.1f, 1.0f}, {0.7f, 0.1f, 0.8f, 1.0f}, {0.1f, 0.8f, 0.8f, 1.0f}};
    return c;
}
inline libtrace::Mesh colouredCube(glm::dvec3 c, double h, int n) {
    libtrace::Mesh m = cube(c, h, n);
    const size_t per_face = size_t(n + 1) * size_t(n + 1);
    for (size_t v = 0; v < m.positions.size(); ++v) {
        const size_t face = v / per_face;  // cube(): axis-major, side -1 then +1
        m.colors.push_back(faceColours()[face]);
    }
    return m;
}

// Closed cylinder along +y: radius r, from y = c.y - h to c.y + h, `sides` facets, capped.
inline libtrace::Mesh cylinderY(glm::dvec3 c, double r, double h, int sides) {
    libtrace::Mesh m;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < sides; ++i) {  // side wall: its own vertices (radial normals)
        const double a = 2 * pi * i / sides;
        const glm::dvec3 d(std::cos(a), 0.0, std::sin(a));
        for (int e = -1; e <= 1; e += 2) {
            m.positions.push_back(c + d * r + glm::dvec3(0, e * h, 0));
            m.normals.push_back(glm::vec3(d));
        }
    }
    for (int i = 0; i < sides; ++i) {
        const uint32_t a0 = uint32_t(2 * i), a1 = a0 + 1, b0 = uint32_t(2 * ((i + 1) % sides)), b1 = b0 + 1;
        m.triangles.push_back({a0, a1, b1});
        m.triangles.push_back({a0, b1, b0});
    }
    for (int e = -1; e <= 1; e += 2) {  // caps: a centre fan
        const uint32_t centre = uint32_t(m.positions.size());
        m.positions.push_back(c + glm::dvec3(0, e * h, 0));
        m.normals.push_back(glm::vec3(0, float(e), 0));
        for (int i = 0; i < sides; ++i) {
            const double a = 2 * pi * i / sides;
            m.positions.push_back(c + glm::dvec3(std::cos(a) * r, e * h, std::sin(a) * r));
            m.normals.push_back(glm::vec3(0, float(e), 0));
        }
        for (int i = 0; i < sides; ++i) {
            const uint32_t p = centre + 1 + uint32_t(i), q = centre + 1 + uint32_t((i + 1) % sides);
            if (e > 0) m.triangles.push_back({centre, q, p});
            else m.triangles.push_back({centre, p, q});
        }
    }
    return m;
}

// An open cup: cylinderY's wall and bottom cap without the top cap (one open piece, one boundary loop
// at its rim y = c.y + h), outward-facing.
inline libtrace::Mesh openCup(glm::dvec3 c, double r, double h, int sides) {
    libtrace::Mesh m = cylinderY(c, r, h, sides);
    m.triangles.resize(size_t(3 * sides));  // wall (2 per side), then the bottom cap's fan
    return m;
}

// A pot with its lid, as the Utah teapot has them: an open cup of radius 0.4 from y = -0.4 to its rim at
// 0.3, and a closed lid (a disc 0.05 thick) of radius `lid_r` whose underside is `lift` above the rim. A
// lid narrower than the rim leaves a ring through which the cup's inside shows from above; a lift leaves
// a slit through which a side view sees past the rim.
inline libtrace::Mesh potWithLid(double lid_r, double lift, int sides = 96) {
    libtrace::Mesh m = openCup(glm::dvec3(0.0, -0.05, 0.0), 0.4, 0.35, sides);
    m.appendGeometry(cylinderY(glm::dvec3(0.0, 0.3 + lift + 0.025, 0.0), lid_r, 0.025, sides));
    return m;
}

// A Mobius strip of `n` quads: one side, one boundary loop, and no orientation that agrees everywhere.
inline libtrace::Mesh mobius(int n) {
    libtrace::Mesh m;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < n; ++i) {
        const double u = 2 * pi * i / n;
        for (int s = -1; s <= 1; s += 2) {
            const double w = 0.3 * s;
            m.positions.push_back({(1 + w * std::cos(u / 2)) * std::cos(u), (1 + w * std::cos(u / 2)) * std::sin(u),
                                   w * std::sin(u / 2)});
        }
    }
    for (int i = 0; i < n; ++i) {
        const uint32_t a0 = uint32_t(2 * i), a1 = a0 + 1;
        // the last quad joins the first with its two sides swapped: the half twist
        const uint32_t b0 = i + 1 < n ? a0 + 2 : 1, b1 = i + 1 < n ? a0 + 3 : 0;
        m.triangles.push_back({a0, b0, b1});
        m.triangles.push_back({a0, b1, a1});
    }
    return m;
}

inline libtrace::Mesh merged(libtrace::Mesh a, const libtrace::Mesh& b) {
    a.appendGeometry(b);
    return a;
}

inline libtrace::Mesh transformed(libtrace::Mesh m, double scale, glm::dvec3 offset) {
    for (auto& p : m.positions) p = p * scale + offset;
    return m;
}

// m turned by `degrees` about the z axis (through the origin), then moved by `offset`.
inline libtrace::Mesh turnedZ(libtrace::Mesh m, double degrees, glm::dvec3 offset) {
    const double a = degrees * 3.14159265358979323846 / 180.0, c = std::cos(a), s = std::sin(a);
    auto turn = [&](glm::dvec3 p) { return glm::dvec3(c * p.x - s * p.y, s * p.x + c * p.y, p.z); };
    for (auto& p : m.positions) p = turn(p) + offset;
    for (auto& n : m.normals) n = glm::vec3(turn(glm::dvec3(n)));
    return m;
}

// Thin parts at a known texel size `texel` (world units), inside the unit sphere: four rods one texel in
// radius, upright and leaning 30, 60 and 90 degrees, and a stack of three boards half a texel thick with
// two texels between them (the shapes a linear march steps over).
inline libtrace::Mesh thinParts(double texel) {
    libtrace::Mesh m;
    const double lean[4] = {0.0, 30.0, 60.0, 90.0};
    for (int i = 0; i < 4; ++i)
        m.appendGeometry(turnedZ(cylinderY(glm::dvec3(0.0), texel, 0.45, 12), lean[i],
                                 glm::dvec3(-0.45 + 0.3 * i, 0.2, -0.3 + 0.2 * i)));
    for (int b = 0; b < 3; ++b)
        m.appendGeometry(cylinderY(glm::dvec3(0.1, -0.45 + 2.5 * texel * b, 0.25), 0.35, 0.25 * texel, 48));
    return m;
}

}  // namespace analytic
