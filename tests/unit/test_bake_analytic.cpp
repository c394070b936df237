// Bakes of meshes whose layers are known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "analytic.h"
#include "libbake/bake.h"
#include "libbake/error.h"

using namespace libbake;

namespace {

BakeResult bakeMesh(const libtrace::Mesh& m, int res, int axis, int layers = 0,
                    DepthFormat f = DepthFormat::F32) {
    BakeSettings s;
    s.resolution = res;
    s.axis = axis;
    if (layers) s.layers = layers;  // 0: auto
    s.depth_format = f;
    return bake(m, s);
}

int layerCount(const LayerStack& st, int x, int y) {
    int n = 0;
    for (int l = 0; l < st.layers; ++l)
        if (st.depth[st.index(l, x, y)] < 1.0f) ++n;
    return n;
}

// u, v of texel (x, y) in world units along the two texture axes.
glm::dvec2 texelWorld(const BakeResult& r, int x, int y) {
    const double n = r.stack().resolution;
    return {((x + 0.5) / n - 0.5) * 2.0 * r.volume.half_size,
            ((y + 0.5) / n - 0.5) * 2.0 * r.volume.half_size};
}

}  // namespace

TEST(BakeSphere, DepthsMatchTheClosedForm) {
    const double R = 1.0;
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), R, 4);
    BakeResult r = bakeMesh(m, 128, 2);
    ASSERT_EQ(r.stack().layers, 2);
    EXPECT_EQ(r.primary().stats.truncated_texels, 0u);
    EXPECT_EQ(r.primary().stats.open_surface_hits, 0u);
    const glm::dvec3 c = r.volume.toCube(glm::dvec3(0.0));
    const double rc = R / (2.0 * r.volume.half_size);
    // How far the tessellation lies inside the true sphere: the deepest triangle plane.
    double deepest = 0.0;
    for (const auto& t : m.triangles) {
        glm::dvec3 a = m.positions[t.x], b = m.positions[t.y], cc = m.positions[t.z];
        glm::dvec3 n = glm::normalize(glm::cross(b - a, cc - a));
        deepest = std::max(deepest, R - std::fabs(glm::dot(n, a)));
    }
    const double sagitta = deepest / (2.0 * r.volume.half_size);
    double worst = 0.0, worst_normal = 0.0;
    int checked = 0;
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x) {
            double u = (x + 0.5) / 128.0 - c.x, v = (y + 0.5) / 128.0 - c.y;
            double e = rc * rc - u * u - v * v;
            int n = layerCount(r.stack(), x, y);
            if (e < 0.0) {
                EXPECT_EQ(n, 0) << x << "," << y;
                continue;
            }
            double half = std::sqrt(e);
            if (half < rc * 0.06) continue;  // the tessellated rim: in or out
            ASSERT_EQ(n, 2) << x << "," << y;
            if (half < rc * 0.3) continue;  // grazing: depth error grows as 1 / cos
            double d0 = r.stack().depth[r.stack().index(0, x, y)],
                   d1 = r.stack().depth[r.stack().index(1, x, y)];
            worst = std::max({worst, std::fabs(d0 - (c.z - half)), std::fabs(d1 - (c.z + half))});
            glm::dvec3 p(u, v, -half);
            glm::vec3 expect = glm::vec3(glm::normalize(p));
            glm::vec3 got = r.stack().normalAt(r.stack().index(0, x, y));
            worst_normal = std::max(worst_normal, double(std::acos(std::min(1.0f, glm::dot(expect, got)))));
            ++checked;
        }
    EXPECT_GT(checked, 5000);
    EXPECT_LT(worst, sagitta / 0.3 + 1e-5) << "texel = " << 1.0 / 128;
    EXPECT_LT(worst_normal * 180.0 / 3.14159265, 1.0);
}

TEST(BakeSphere, AllThreeAxesAgree) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.2, -0.1, 0.3), 0.5, 3);
    BakeResult a = bakeMesh(m, 64, 0), b = bakeMesh(m, 64, 1), c = bakeMesh(m, 64, 2);
    EXPECT_EQ(a.primary().stats.covered_texels, b.primary().stats.covered_texels);
    EXPECT_NEAR(double(a.primary().stats.covered_texels), double(c.primary().stats.covered_texels), 8.0);
    EXPECT_EQ(a.stack().layers, 2);
    EXPECT_EQ(c.stack().layers, 2);
}

TEST(BakeCube, SubdividedCubeIsAlwaysTwoLayers) {
    // 16 x 16 quads per face: many texel rays run within float rounding of shared edges and vertices.
    libtrace::Mesh m = analytic::cube(glm::dvec3(0.0), 1.0, 16);
    for (int axis = 0; axis < 3; ++axis) {
        BakeResult r = bakeMesh(m, 200, axis);
        ASSERT_EQ(r.stack().layers, 2);
        EXPECT_EQ(r.primary().stats.open_surface_hits, 0u) << axis;
        ASSERT_GE(r.primary().stats.depth_complexity_histogram.size(), 3u);
        EXPECT_EQ(r.primary().stats.depth_complexity_histogram.size(), 3u);
        EXPECT_EQ(r.primary().stats.depth_complexity_histogram[1], 0u);
        for (int y = 0; y < 200; ++y)
            for (int x = 0; x < 200; ++x) {
                glm::dvec2 w = texelWorld(r, x, y);
                if (std::fabs(w.x) < 1.0 - 1e-6 && std::fabs(w.y) < 1.0 - 1e-6) {
                    ASSERT_EQ(layerCount(r.stack(), x, y), 2)
                        << "axis " << axis << " texel " << x << "," << y;
                } else if (std::fabs(w.x) > 1.0 + 1e-6 || std::fabs(w.y) > 1.0 + 1e-6) {
                    ASSERT_EQ(layerCount(r.stack(), x, y), 0);
                }
            }
    }
}

TEST(BakeNested, HollowShellHasFourLayers) {
    libtrace::Mesh m = analytic::merged(analytic::sphere(glm::dvec3(0.0), 1.0, 4),
                                        analytic::sphere(glm::dvec3(0.0), 0.5, 4, /*inward=*/true));
    BakeResult r = bakeMesh(m, 96, 2);
    ASSERT_EQ(r.stack().layers, 4);
    EXPECT_EQ(r.primary().stats.open_surface_hits, 0u);
    const glm::dvec3 c = r.volume.toCube(glm::dvec3(0.0));
    const double scale = 1.0 / (2.0 * r.volume.half_size);
    int four = 0;
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) {
            double u = (x + 0.5) / 96.0 - c.x, v = (y + 0.5) / 96.0 - c.y;
            double rho = std::sqrt(u * u + v * v) / scale;  // world distance from the axis
            int n = layerCount(r.stack(), x, y);
            if (rho < 0.47) {
                ASSERT_EQ(n, 4) << x << "," << y;
                // The inner surface: exit at the inner sphere's near side, re-entry at its far side.
                double hi = std::sqrt(0.25 - rho * rho) * scale;
                EXPECT_NEAR(r.stack().depth[r.stack().index(1, x, y)], c.z - hi, 2e-3);
                EXPECT_NEAR(r.stack().depth[r.stack().index(2, x, y)], c.z + hi, 2e-3);
                ++four;
            } else if (rho > 0.53 && rho < 0.97) {
                ASSERT_EQ(n, 2) << x << "," << y;
            }
        }
    EXPECT_GT(four, 500);
}

TEST(BakeNested, SolidInsideSolidIsTheirUnion) {
    libtrace::Mesh m = analytic::merged(analytic::sphere(glm::dvec3(0.0), 1.0, 3),
                                        analytic::sphere(glm::dvec3(0.0), 0.5, 3));
    BakeResult r = bakeMesh(m, 64, 2);
    EXPECT_EQ(r.stack().layers, 2);
    EXPECT_EQ(r.primary().stats.max_depth_complexity, 2);
}

TEST(BakeInterpenetrating, OverlapIsOneIntervalNotTwo) {
    // Spheres of radius 0.6 at x = -0.4 and 0.4 overlap in a lens of radius sqrt(0.2) around the x axis.
    // Rays along x through the lens enter A, enter B, leave A, leave B: one solid interval, 2 layers.
    // Rays outside the lens cross two separate caps: 4 layers.
    libtrace::Mesh m = analytic::merged(analytic::sphere(glm::dvec3(-0.4, 0, 0), 0.6, 4),
                                        analytic::sphere(glm::dvec3(0.4, 0, 0), 0.6, 4));
    BakeResult r = bakeMesh(m, 96, 0);  // bake x: u = y, v = z
    EXPECT_EQ(r.stack().layers, 4);
    EXPECT_EQ(r.primary().stats.open_surface_hits, 0u);
    const glm::dvec3 c = r.volume.toCube(glm::dvec3(0.0));
    const double scale = 1.0 / (2.0 * r.volume.half_size);
    int lens = 0, caps = 0;
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) {
            double wy = ((x + 0.5) / 96.0 - c.y) / scale, wz = ((y + 0.5) / 96.0 - c.z) / scale;
            double rho = std::sqrt(wy * wy + wz * wz);
            int n = layerCount(r.stack(), x, y);
            if (rho < 0.43) {
                ASSERT_EQ(n, 2) << x << "," << y;
                double s = std::sqrt(0.36 - rho * rho);
                EXPECT_NEAR(r.stack().depth[r.stack().index(0, x, y)], c.x + (-0.4 - s) * scale, 2e-3);
                EXPECT_NEAR(r.stack().depth[r.stack().index(1, x, y)], c.x + (0.4 + s) * scale, 2e-3);
                ++lens;
            } else if (rho > 0.47 && rho < 0.58) {
                ASSERT_EQ(n, 4) << x << "," << y;
                ++caps;
            }
        }
    EXPECT_GT(lens, 300);
    EXPECT_GT(caps, 100);
}

TEST(BakeTorus, EdgeOnHasFourLayersAtTheClosedFormDepths) {
    const double Rr = 0.6, rr = 0.25;
    libtrace::Mesh m = analytic::torus(glm::dvec3(0.0), Rr, rr, 128, 48);
    BakeResult r = bakeMesh(m, 128, 0);  // rays along x: u = y, v = z
    ASSERT_EQ(r.stack().layers, 4);
    const glm::dvec3 c = r.volume.toCube(glm::dvec3(0.0));
    const double scale = 1.0 / (2.0 * r.volume.half_size);
    int checked = 0;
    for (int yy = 0; yy < 128; ++yy)
        for (int xx = 0; xx < 128; ++xx) {
            double wy = ((xx + 0.5) / 128.0 - c.y) / scale, wz = ((yy + 0.5) / 128.0 - c.z) / scale;
            // Through both tubes when |y| < R - r and |z| < r: x = +-sqrt((R +- sqrt(r^2 - z^2))^2 - y^2).
            if (std::fabs(wy) > 0.2 || std::fabs(wz) > 0.8 * rr) continue;
            double s = std::sqrt(rr * rr - wz * wz);
            double outer = std::sqrt((Rr + s) * (Rr + s) - wy * wy),
                   inner = std::sqrt((Rr - s) * (Rr - s) - wy * wy);
            ASSERT_EQ(layerCount(r.stack(), xx, yy), 4) << xx << "," << yy;
            const double expect[4] = {-outer, -inner, inner, outer};
            for (int l = 0; l < 4; ++l)
                EXPECT_NEAR(r.stack().depth[r.stack().index(l, xx, yy)], c.x + expect[l] * scale, 2e-3) << l;
            ++checked;
        }
    EXPECT_GT(checked, 50);
}

TEST(BakeOpen, SingleQuadBecomesAThinShell) {
    for (bool flip : {false, true}) {
        libtrace::Mesh m = analytic::quad(glm::dvec3(0.0), 1.0);
        if (flip)
            for (auto& t : m.triangles) std::swap(t.y, t.z);
        BakeSettings s;
        s.resolution = 64;
        s.axis = 2;
        s.depth_format = DepthFormat::F32;
        s.shell_thickness = 1.5f;
        BakeResult r = bake(m, s);
        ASSERT_EQ(r.stack().layers, 2);
        EXPECT_EQ(r.primary().stats.open_surface_hits, r.primary().stats.covered_texels);
        EXPECT_GT(r.primary().stats.covered_texels, 1000u);
        const float h = 1.5f / 64.0f, w = float(r.volume.toCube(glm::dvec3(0.0)).z);
        const int x = 32, y = 32;
        ASSERT_EQ(layerCount(r.stack(), x, y), 2);
        // The quad faces +z and the rays run along +z: they meet its back, and the solid lies before it.
        // Flipped, they meet its front, and the solid lies behind it.
        float d0 = r.stack().depth[r.stack().index(0, x, y)], d1 = r.stack().depth[r.stack().index(1, x, y)];
        EXPECT_NEAR(d0, flip ? w : w - h, 1e-5f);
        EXPECT_NEAR(d1, flip ? w + h : w, 1e-5f);
        // Entry faces the viewer (-w), exit faces away.
        EXPECT_LT(r.stack().normalAt(r.stack().index(0, x, y)).z, -0.99f);
        EXPECT_GT(r.stack().normalAt(r.stack().index(1, x, y)).z, 0.99f);
    }
}

TEST(BakeDegenerate, DegenerateTrianglesChangeNothing) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 3);
    BakeResult clean = bakeMesh(m, 64, 2);
    const uint32_t n = uint32_t(m.positions.size());
    m.positions.push_back({0.0, 0.0, 0.0});
    m.positions.push_back({0.5, 0.5, 0.5});
    m.triangles.push_back({n, n, n + 1});
    m.triangles.push_back({n, n + 1, n});
    m.triangles.push_back({0, 0, 0});
    BakeResult dirty = bakeMesh(m, 64, 2);
    EXPECT_EQ(dirty.times.degenerate_triangles, 3u);
    EXPECT_EQ(clean.stack().depth, dirty.stack().depth);
}

TEST(BakeStability, OffsetAndScaleDoNotChangeTheLayers) {
    libtrace::Mesh base = analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 24);
    BakeResult ref = bakeMesh(base, 64, 0);
    const std::pair<double, glm::dvec3> cases[] = {{1.0, glm::dvec3(1e6, -2e6, 3e6)},
                                                   {1e-6, glm::dvec3(0.0)},
                                                   {1e6, glm::dvec3(0.0)},
                                                   {1e-6, glm::dvec3(1.0, 2.0, 3.0)}};
    for (const auto& [scale, offset] : cases) {
        BakeResult r = bakeMesh(analytic::transformed(base, scale, offset), 64, 0);
        ASSERT_EQ(r.stack().layers, ref.stack().layers) << scale;
        EXPECT_EQ(r.primary().stats.covered_texels, ref.primary().stats.covered_texels) << scale;
        double worst = 0.0;
        for (size_t i = 0; i < ref.stack().depth.size(); ++i)
            worst = std::max(worst, double(std::fabs(r.stack().depth[i] - ref.stack().depth[i])));
        EXPECT_LT(worst, 1e-5) << "scale " << scale << " offset " << offset.x;
        EXPECT_NEAR(r.volume.sphere.radius / scale, ref.volume.sphere.radius,
                    1e-9 * ref.volume.sphere.radius);
    }
}

TEST(BakeLayers, FixedCountTruncatesAndCounts) {
    libtrace::Mesh m = analytic::merged(analytic::sphere(glm::dvec3(0.0), 1.0, 3),
                                        analytic::sphere(glm::dvec3(0.0), 0.5, 3, true));
    BakeSettings s;
    s.resolution = 64;
    s.axis = 2;
    s.layers = 2;
    BakeResult r = bake(m, s);
    EXPECT_EQ(r.stack().layers, 2);
    EXPECT_GT(r.primary().stats.truncated_texels, 100u);
    EXPECT_EQ(r.primary().stats.max_depth_complexity, 4);
    // The kept interval runs from the outer entry to the outer exit: the outside surfaces survive.
    const glm::dvec3 c = r.volume.toCube(glm::dvec3(0.0));
    const double rc = 1.0 / (2.0 * r.volume.half_size);
    EXPECT_NEAR(r.stack().depth[r.stack().index(0, 32, 32)], c.z - rc, 0.01);
    EXPECT_NEAR(r.stack().depth[r.stack().index(1, 32, 32)], c.z + rc, 0.01);
    s.layers.reset();
    s.max_layers = 2;
    EXPECT_EQ(bake(m, s).primary().stats.truncated_texels, r.primary().stats.truncated_texels);
}

TEST(BakeAxis, AutoPicksTheAxisWithoutTruncation) {
    // A torus around z: along z the rays cross the ring twice at most (2-4 boundaries... 2 per tube
    // section), along x and y up to 4. With max-layers 2 only z bakes without truncation.
    libtrace::Mesh m = analytic::torus(glm::dvec3(0.0), 0.6, 0.25, 64, 24);
    BakeSettings s;
    s.resolution = 64;
    s.max_layers = 2;
    BakeResult r = bake(m, s);
    EXPECT_EQ(int(r.volume.axis), 2);
    EXPECT_EQ(r.primary().stats.truncated_texels, 0u);
    ASSERT_EQ(r.probes.size(), 3u);
    EXPECT_GT(r.probes[0].truncated_texels, 0u);
}

TEST(BakeSettingsCheck, RejectsBadValues) {
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 1);
    BakeSettings s;
    for (int res : {0, -1, 16385}) {
        s.resolution = res;
        EXPECT_THROW(bake(m, s), Error);
    }
    s.resolution = 16;
    s.layers = 3;
    EXPECT_THROW(bake(m, s), Error);
    s.layers.reset();
    s.max_layers = 1;
    EXPECT_THROW(bake(m, s), Error);
    s.max_layers = 8;
    s.resolution = 16384;
    s.max_layers = 64;
    try {
        validateSettings(s);
        ADD_FAILURE() << "a 16384^2 x 64-layer bake must not fit";
    } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::TooLarge);
    }
}

TEST(BakeInsideOut, APieceWoundTheWrongWayRoundBakesSolid) {
    // Two spheres of radius 0.5 at x = -0.6 and +0.6, the second wound inward. Rays along z through the
    // second's centre: by topology the piece is counted as if turned right, one interval from -0.5 to 0.5
    // with normals facing out of it; by rays its first crossing is a back face met from outside and its
    // last a front face never closed: two shells, hollow.
    libtrace::Mesh m = analytic::sphere(glm::dvec3(-0.6, 0.0, 0.0), 0.5, 4);
    libtrace::Mesh flipped = analytic::sphere(glm::dvec3(0.6, 0.0, 0.0), 0.5, 4);
    for (auto& t : flipped.triangles) std::swap(t.y, t.z);
    m.appendGeometry(flipped);
    for (OpenSurfaces rule : {OpenSurfaces::Topology, OpenSurfaces::Rays}) {
        BakeSettings s;
        s.resolution = 128;
        s.axis = 2;
        s.depth_format = DepthFormat::F32;
        s.open_surfaces = rule;
        const BakeResult r = bake(m, s);
        const glm::dvec3 c = r.volume.toCube(glm::dvec3(0.6, 0.0, 0.0));
        const int x = int(c.x * 128.0), y = int(c.y * 128.0);
        const double scale = 1.0 / (2.0 * r.volume.half_size);
        const LayerStack& st = r.stack();
        if (rule == OpenSurfaces::Topology) {
            EXPECT_EQ(r.inside_out_triangles, flipped.triangles.size());
            ASSERT_EQ(layerCount(st, x, y), 2);
            EXPECT_NEAR(st.depth[st.index(0, x, y)], c.z - 0.5 * scale, 2e-3);
            EXPECT_NEAR(st.depth[st.index(1, x, y)], c.z + 0.5 * scale, 2e-3);
            EXPECT_LT(st.normalAt(st.index(0, x, y)).z, -0.95f);  // entry faces the rays' origin
            EXPECT_GT(st.normalAt(st.index(1, x, y)).z, 0.95f);
        } else {
            EXPECT_EQ(r.inside_out_triangles, 0u);
            EXPECT_EQ(layerCount(st, x, y), 4);
        }
        // The sphere wound outward bakes solid either way.
        const glm::dvec3 a = r.volume.toCube(glm::dvec3(-0.6, 0.0, 0.0));
        EXPECT_EQ(layerCount(st, int(a.x * 128.0), int(a.y * 128.0)), 2);
    }
}

TEST(BakeOpen, AnOpenPotsWallsAreShellsAndItsLidStaysSolid) {
    // potWithLid: an open cup of radius 0.4 (wall and bottom: one open piece) and a closed lid above it.
    // Rays along x through the cup's axis at mid-height cross the near and far walls. By topology each
    // wall is a shell and the cup's inside is empty; counted as one interval (rays), the inside is solid
    // from wall to wall -- what closed the Utah teapot's ring from above. Through the lid, either rule keeps
    // the lid solid.
    const libtrace::Mesh pot = analytic::potWithLid(0.3, 0.0);
    for (OpenSurfaces rule : {OpenSurfaces::Topology, OpenSurfaces::Rays}) {
        BakeSettings s;
        s.resolution = 128;
        s.axis = 0;  // x: u = y, v = z
        s.depth_format = DepthFormat::F32;
        s.open_surfaces = rule;
        const BakeResult r = bake(pot, s);
        const glm::dvec3 c = r.volume.toCube(glm::dvec3(0.0));
        const double scale = 1.0 / (2.0 * r.volume.half_size), texel = 1.0 / 128.0;
        const int zc = int(c.z * 128.0);
        const int y_mid = int(r.volume.toCube(glm::dvec3(0.0, -0.05, 0.0)).y * 128.0);
        const int y_lid = int(r.volume.toCube(glm::dvec3(0.0, 0.325, 0.0)).y * 128.0);
        const double wall = std::sqrt(0.16 - std::pow(((zc + 0.5) / 128.0 - c.z) / scale, 2.0));
        const LayerStack& st = r.stack();
        if (rule == OpenSurfaces::Topology) {
            EXPECT_EQ(r.open_triangles, uint64_t(3 * 96));
            ASSERT_EQ(layerCount(st, y_mid, zc), 4);
            // The wall faces outward: met from outside, the shell lies behind it (in the cup); at the far
            // wall, met from inside, before it. A shell is a texel thick plus the depth its facet spans across
            // a texel: the facet there faces the rays within half a facet's angle (pi / 96).
            const double thick_max = texel * (1.0 + std::tan(3.14159265358979 / 96.0)) + 1e-6;
            EXPECT_NEAR(st.depth[st.index(0, y_mid, zc)], c.x - wall * scale, 1e-3);
            EXPECT_NEAR(st.depth[st.index(3, y_mid, zc)], c.x + wall * scale, 1e-3);
            for (int l : {0, 2}) {
                const double thick = st.depth[st.index(l + 1, y_mid, zc)] - st.depth[st.index(l, y_mid, zc)];
                EXPECT_GE(thick, texel - 1e-6) << l;
                EXPECT_LE(thick, thick_max) << l;
            }
        } else {
            EXPECT_EQ(r.open_triangles, 0u);
            ASSERT_EQ(layerCount(st, y_mid, zc), 2);
            EXPECT_NEAR(st.depth[st.index(0, y_mid, zc)], c.x - wall * scale, 1e-3);
            EXPECT_NEAR(st.depth[st.index(1, y_mid, zc)], c.x + wall * scale, 1e-3);
        }
        ASSERT_EQ(layerCount(st, y_lid, zc), 2);
        EXPECT_NEAR(st.depth[st.index(1, y_lid, zc)] - st.depth[st.index(0, y_lid, zc)], 0.6 * scale, 2e-3);
    }
}

TEST(BakeOpen, AMobiusStripIsShellsWhereverItIsCrossed) {
    // One side, one boundary, no orientation that agrees everywhere: its crossings' facing says nothing
    // about inside. By topology every crossing is a shell; the counter (rays) pairs some of them and fills
    // what lies between two turns of the strip.
    const libtrace::Mesh strip = analytic::mobius(96);
    BakeSettings s;
    s.resolution = 96;
    s.axis = 0;  // along x: rays cross the strip's two sides of the loop
    s.depth_format = DepthFormat::F32;
    const BakeResult topo = bake(strip, s);
    EXPECT_EQ(topo.open_triangles, strip.triangles.size());
    EXPECT_EQ(topo.primary().stats.open_surface_hits, topo.primary().stats.hits);
    s.open_surfaces = OpenSurfaces::Rays;
    const BakeResult rays = bake(strip, s);
    EXPECT_EQ(rays.open_triangles, 0u);
    EXPECT_LT(rays.primary().stats.open_surface_hits, rays.primary().stats.hits);  // some were paired
    // By topology every interval is one shell thick (a texel, or two back-to-back copies within one);
    // paired, some span the gap between two turns of the strip.
    const float h = 1.0f / 96.0f;
    auto thickest = [](const LayerStack& st) {
        float t = 0.0f;
        for (int y = 0; y < st.height; ++y)
            for (int x = 0; x < st.width; ++x)
                for (int l = 0; l + 1 < st.layers; l += 2) {
                    const float a = st.depth[st.index(l, x, y)], b = st.depth[st.index(l + 1, x, y)];
                    if (a < 1.0f) t = std::max(t, b - a);
                }
        return t;
    };
    EXPECT_LE(thickest(topo.stack()), 2.0f * h + 1e-5f);
    EXPECT_GT(thickest(rays.stack()), 10.0f * h);
}
