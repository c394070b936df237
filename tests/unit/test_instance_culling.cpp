// The CPU's instance culling (libpreview/src/render/instance_culling.h) against a brute-force oracle of the
// shader's own rule: an instance may be left out only where no pixel centre on screen falls in its quad
// (off screen) or where, at every pixel centre its quad covers, some kept instance's occluder ball is hit
// nearer (view-axis depth) than the quad there (impostor.frag's occlusion test, which would discard it).
#include "render/instance_culling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace {

using libpreview::CullInstance;

// The square impostor.vert draws for a sphere (centre c relative to the eye, radius R; Duff et al.'s basis):
// perspective, on the plane touching it facing the eye; orthographic, half-size R facing the view (forward).
struct Square {
    glm::dvec3 mid, t1, t2, along;
    double half;
};

Square square(const glm::dvec3& c, double R, bool ortho = false, const glm::dvec3& forward = glm::dvec3(0.0)) {
    const double d = glm::length(c);
    Square s;
    s.along = ortho ? -forward : -c / d;
    const double sine = R / d;
    s.half = ortho ? R : (d - R) * sine / std::sqrt(1.0 - sine * sine);
    const glm::dvec3 n = s.along;
    const double sg = n.z >= 0.0 ? 1.0 : -1.0, a = -1.0 / (sg + n.z), b = n.x * n.y * a;
    s.t1 = glm::dvec3(1.0 + sg * n.x * n.x * a, sg * b, -sg * n.x);
    s.t2 = glm::dvec3(b, sg + n.y * n.y * a, -n.y);
    s.mid = c + s.along * R;
    return s;
}

// Where the ray from `o` (relative to the eye) along dir meets the square's plane inside the square: its
// view-axis depth, else -1.
double squareDepth(const Square& s, const glm::dvec3& o, const glm::dvec3& dir, const glm::dvec3& forward) {
    const double den = glm::dot(dir, s.along);
    if (std::abs(den) < 1e-12) return -1.0;
    const double t = glm::dot(s.mid - o, s.along) / den;
    if (t <= 0.0) return -1.0;
    const glm::dvec3 p = o + dir * t - s.mid;
    if (std::abs(glm::dot(p, s.t1)) > s.half || std::abs(glm::dot(p, s.t2)) > s.half) return -1.0;
    return glm::dot(o + dir * t, forward);
}

// Whether the ray from `o` (world) along dir meets the instance's sphere (hit_radius) and its box (an
// orthographic ray: the whole line).
bool canShow(const CullInstance& c, const glm::dvec3& o, const glm::dvec3& dir, bool ortho = false) {
    const glm::dvec3 u = glm::normalize(dir), oc = c.centre - o;
    const double along = glm::dot(oc, u);
    if ((!ortho && along <= 0.0) || glm::dot(oc, oc) - along * along > c.hit_radius * c.hit_radius) return false;
    if (!c.has_box) return true;
    double t0 = ortho ? -1e300 : 0.0, t1 = 1e300;
    for (int k = 0; k < 3; ++k) {
        const glm::dvec3 a = c.box_axes[k] / glm::dot(c.box_axes[k], c.box_axes[k]);
        const double oa = glm::dot(o - c.box_centre, a), d = glm::dot(u, a);
        double ta = (-1.0 - oa) / d, tb = (1.0 - oa) / d;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t0 <= t1;
}

// The view-axis depth of the ray's first hit on a ball (centre b, ray origin o, both relative to the eye),
// else infinity.
double ballDepth(const glm::dvec3& b, double r, const glm::dvec3& o, const glm::dvec3& dir, const glm::dvec3& forward) {
    const glm::dvec3 u = glm::normalize(dir), ob = b - o;
    const double along = glm::dot(ob, u), disc = along * along - (glm::dot(ob, ob) - r * r);
    if (disc < 0.0) return std::numeric_limits<double>::infinity();
    return glm::dot(o + u * (along - std::sqrt(disc)), forward);
}

struct Scene {
    libtrace::Camera cam;
    std::vector<CullInstance> instances;
};

// A crowd seen from its side: a few large instances near, many small ones behind and beside them, some off
// screen, sorted front to back as the renderer sorts them.
Scene crowd(unsigned seed) {
    Scene s;
    s.cam = libtrace::Camera::orbit(glm::dvec3(0.0), 20.0, 10.0, 30.0);
    s.cam.width = 96;
    s.cam.height = 72;
    s.cam.far_plane = 200.0;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 240; ++i) {
        CullInstance c;
        const bool big = i < 12;
        c.centre = big ? glm::dvec3(u(rng) * 4.0, u(rng) * 2.0, u(rng) * 2.0) + s.cam.eye * 0.5
                       : glm::dvec3(u(rng) * 14.0, u(rng) * 7.0, u(rng) * 14.0);
        c.radius = big ? 1.5 + u(rng) * 0.5 : 0.4 + 0.2 * u(rng);
        c.ball = c.centre + glm::dvec3(u(rng), u(rng), u(rng)) * 0.1 * c.radius;
        c.ball_radius = (i % 7 == 3) ? 0.0 : 0.6 * c.radius;  // some without a ball
        c.hit_radius = c.radius / 1.02 * 1.001;
        if (i % 3 != 0) {  // a box about the centre, turned: its corners may reach beyond the sphere
            c.has_box = true;
            c.box_centre = c.centre + glm::dvec3(u(rng), u(rng), u(rng)) * 0.1 * c.radius;
            const glm::dvec3 a = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)) + glm::dvec3(0.0, 0.0, 2.0));
            const glm::dvec3 b = glm::normalize(glm::cross(a, glm::dvec3(0.3, 1.0, 0.1)));
            const glm::dvec3 e = glm::cross(a, b);
            c.box_axes[0] = a * c.radius * (0.5 + 0.4 * std::abs(u(rng)));
            c.box_axes[1] = b * c.radius * (0.5 + 0.4 * std::abs(u(rng)));
            c.box_axes[2] = e * c.radius * (0.5 + 0.4 * std::abs(u(rng)));
        }
        s.instances.push_back(c);
    }
    std::sort(s.instances.begin(), s.instances.end(), [&](const CullInstance& a, const CullInstance& b) {
        return glm::length(a.centre - s.cam.eye) < glm::length(b.centre - s.cam.eye);
    });
    return s;
}

// The view-axis depth of the nearest hit on a kept instance's ball along the ray from `o` (world) along dir:
// what the occlusion pre-pass holds there.
double nearestKeptBall(const Scene& s, const std::vector<uint8_t>& keep, const glm::dvec3& o, const glm::dvec3& dir,
                       const glm::dvec3& forward, double scale = 1.0) {
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < s.instances.size(); ++i)
        if (keep[i] && s.instances[i].ball_radius > 0.0)
            nearest = std::min(nearest, ballDepth(s.instances[i].ball - s.cam.eye, s.instances[i].ball_radius * scale,
                                                  o - s.cam.eye, dir, forward));
    return nearest;
}

// The scene with each ball shrunk (a hundredth short of touching) to lie within its instance's box and hit
// sphere, as the renderer's do (a ball inside the solid): what the walk in bands needs to give the result of
// one walk over the whole screen (instance_culling.h).
Scene ballsInside(Scene s) {
    for (CullInstance& c : s.instances) {
        double room = (c.hit_radius > 0.0 ? c.hit_radius : c.radius) - glm::length(c.ball - c.centre);
        if (c.has_box)
            for (const glm::dvec3& a : c.box_axes)
                room = std::min(room, glm::length(a) - std::abs(glm::dot(c.ball - c.box_centre, glm::normalize(a))));
        c.ball_radius = std::clamp(std::min(c.ball_radius, 0.99 * room), 0.0, c.ball_radius);
    }
    return s;
}

// The depth cullInstances hands the shader in place of the pre-pass (its walk in `bands` bands, which kept
// `keep`), and the walk in bands against one band.
void checkDepthAndBands(const Scene& s, const std::vector<uint8_t>& keep, const char* what, int bands) {
    glm::dvec3 right, up, forward;
    s.cam.basis(right, up, forward);
    // The depth it hands the shader in place of the pre-pass: where it holds one, some kept instance's ball is
    // entered there no deeper (so the shader's test on it culls only what a nearer solid hides); and it is no
    // deeper than where the kept balls two thousandths smaller are entered (it marks the front of balls one
    // thousandth smaller: not their backs, nor too few).
    std::vector<float> depth;
    EXPECT_EQ(libpreview::cullInstances(s.cam, s.instances, nullptr, nullptr, bands, &depth), keep) << what;
    ASSERT_EQ(depth.size(), size_t(s.cam.width) * size_t(s.cam.height));
    const bool one_walk = (bands > 0 ? bands : s.cam.height / 48) <= 1;
    size_t marked = 0;
    for (int y = 0; y < s.cam.height; ++y)
        for (int x = 0; x < s.cam.width; ++x) {
            glm::dvec3 o, dir;
            s.cam.pixelRay(x, y, o, dir);
            const double d = depth[size_t(y) * size_t(s.cam.width) + size_t(x)];
            if (one_walk) {  // in bands, a ball poking out of its box may go unmarked where its instance is hidden
                EXPECT_LE(d, nearestKeptBall(s, keep, o, dir, forward, 0.998) * (1.0 + 1e-6)) << what << " pixel " << x << "," << y;
            }
            if (std::isinf(d)) continue;
            ++marked;
            ASSERT_LE(nearestKeptBall(s, keep, o, dir, forward), d) << what << " pixel " << x << "," << y;
        }
    EXPECT_GT(marked, 0u) << what;
    // Where every ball lies within its instance's box and sphere, the walk in bands of rows (in parallel)
    // against one band: the same instances kept, the same rectangles and the same depth. (These crowds' balls
    // may poke out of their boxes; there a band where an instance is hidden may leave out marks one walk would
    // make, so the result may keep more: still the shader's rule, checked above in 1 and 7 bands. Balls a
    // half larger made the bands differ here.)
    const Scene fit = ballsInside(s);
    std::vector<float> one_depth;
    std::vector<glm::vec4> one_clip;
    const std::vector<uint8_t> one = libpreview::cullInstances(fit.cam, fit.instances, nullptr, &one_clip, 1, &one_depth);
    for (int n : {3, 7, fit.cam.height}) {
        std::vector<float> banded_depth;
        std::vector<glm::vec4> banded_clip;
        EXPECT_EQ(libpreview::cullInstances(fit.cam, fit.instances, nullptr, &banded_clip, n, &banded_depth), one)
            << what << " in " << n << " bands";
        EXPECT_EQ(banded_clip, one_clip) << what << " in " << n << " bands";
        EXPECT_EQ(banded_depth, one_depth) << what << " in " << n << " bands";
    }

}

// Every instance cullInstances leaves out (its walk in `bands` bands of rows), checked pixel by pixel against
// the shader's rule; returns how many it left out as hidden and off screen.
void checkAgainstTheShader(const Scene& s, const char* what, size_t& hidden, size_t& off_screen, size_t& clipped_sides,
                           int bands = 0) {
    libpreview::CullCounts counts;
    const std::vector<uint8_t> keep = libpreview::cullInstances(s.cam, s.instances, &counts, nullptr, bands);
    ASSERT_EQ(keep.size(), s.instances.size());
    glm::dvec3 right, up, forward;
    s.cam.basis(right, up, forward);
    size_t left_out = 0;
    for (size_t j = 0; j < s.instances.size(); ++j) {
        if (keep[j]) continue;
        ++left_out;
        const Square q = square(s.instances[j].centre - s.cam.eye, s.instances[j].radius, s.cam.ortho, forward);
        for (int y = 0; y < s.cam.height; ++y)
            for (int x = 0; x < s.cam.width; ++x) {
                glm::dvec3 o, dir;
                s.cam.pixelRay(x, y, o, dir);
                const double qd = squareDepth(q, o - s.cam.eye, dir, forward);
                if (qd < 0.0) continue;  // not a pixel of its quad
                if (!canShow(s.instances[j], o, dir, s.cam.ortho)) continue;  // discarded as a miss anyway
                // Some kept instance's ball is nearer here than the quad, with the shader's tolerance.
                ASSERT_LT(nearestKeptBall(s, keep, o, dir, forward), qd * (1.0 - 1e-5) - 1e-6 * s.cam.far_plane)
                    << what << " instance " << j << " pixel " << x << "," << y << " left out but shows";
            }
    }
    EXPECT_EQ(left_out, counts.hidden + counts.off_screen) << what;
    hidden += counts.hidden;
    off_screen += counts.off_screen;

    checkDepthAndBands(s, keep, what, bands);

    // The clip rectangles (impostor.vert clips each kept quad to its own): the same instances kept, and every
    // pixel centre of a kept instance's quad outside its rectangle one where the shader would discard it (the
    // ray misses it, or a kept ball is nearer there), each rectangle's sides on pixel edges.
    std::vector<glm::vec4> clip;
    libpreview::CullCounts clip_counts;
    EXPECT_EQ(libpreview::cullInstances(s.cam, s.instances, &clip_counts, &clip, bands), keep) << what;
    ASSERT_EQ(clip.size(), s.instances.size());
    for (size_t j = 0; j < s.instances.size(); ++j) {
        if (!keep[j]) continue;
        const glm::vec4 r = clip[j];
        ASSERT_TRUE(r.x < r.z && r.y < r.w) << what << " instance " << j;
        for (int side = 0; side < 4; ++side) {
            const double v = r[side], n = side % 2 == 0 ? s.cam.width : s.cam.height;
            if (std::abs(v) >= libpreview::kNoClip) continue;
            const double edge = (side % 2 == 0 ? v + 1.0 : 1.0 - v) * 0.5 * n;  // in pixels from the left or top
            EXPECT_NEAR(edge, std::round(edge), 1e-4) << what << " instance " << j << " side " << side;
            ++clipped_sides;
        }
        const Square q = square(s.instances[j].centre - s.cam.eye, s.instances[j].radius, s.cam.ortho, forward);
        for (int y = 0; y < s.cam.height; ++y)
            for (int x = 0; x < s.cam.width; ++x) {
                const double nx = (x + 0.5) / s.cam.width * 2.0 - 1.0, ny = 1.0 - (y + 0.5) / s.cam.height * 2.0;
                if (nx > r.x && nx < r.z && ny > r.y && ny < r.w) continue;  // inside: drawn
                glm::dvec3 o, dir;
                s.cam.pixelRay(x, y, o, dir);
                const double qd = squareDepth(q, o - s.cam.eye, dir, forward);
                if (qd < 0.0 || !canShow(s.instances[j], o, dir, s.cam.ortho)) continue;
                ASSERT_LT(nearestKeptBall(s, keep, o, dir, forward), qd * (1.0 - 1e-5) - 1e-6 * s.cam.far_plane)
                    << what << " instance " << j << " pixel " << x << "," << y << " clipped away but shows";
            }
    }
}

// checkAgainstTheShader over the four crowds, each through the camera `view` makes of it (seed, the crowd's own
// camera); how many it left out as hidden and off screen, and of how many instances.
struct Totals {
    size_t hidden = 0, off_screen = 0, instances = 0, clipped_sides = 0;
};
template <typename View>
Totals checkCrowds(const char* what, View view) {
    Totals t;
    for (unsigned seed : {1u, 2u, 3u, 4u}) {
        Scene s = crowd(seed);
        s.cam = view(seed, s.cam);
        const std::string name = std::string(what) + " seed " + std::to_string(seed);
        checkAgainstTheShader(s, name.c_str(), t.hidden, t.off_screen, t.clipped_sides);
        size_t hidden = 0, off_screen = 0, sides = 0;  // the walk in 7 bands: the shader's rule too
        checkAgainstTheShader(s, (name + ", 7 bands").c_str(), hidden, off_screen, sides, 7);
        t.instances += s.instances.size();
    }
    std::printf("%s, instances %zu: %zu hidden, %zu off screen; %zu sides of the kept ones' quads clipped\n", what,
                t.instances, t.hidden, t.off_screen, t.clipped_sides);
    return t;
}

TEST(InstanceCulling, LeavesOutOnlyWhatTheShaderWouldDiscard) {
    const Totals t = checkCrowds("perspective", [](unsigned, const libtrace::Camera& c) { return c; });
    // It must also do its job: the large near ones hide a good share of the rest, and some lie off screen.
    EXPECT_GT(t.hidden, t.instances / 10);
    EXPECT_GT(t.off_screen, 0u);
    EXPECT_GT(t.clipped_sides, t.instances / 4);
}

TEST(InstanceCulling, OrthographicLeavesOutOnlyWhatTheShaderWouldDiscard) {
    // The same crowds through orthographic cameras (a view 24 units high, as an isometric game's), the last
    // looking straight down: the rays are parallel, each pixel's from its own point of the eye's plane.
    const Totals t = checkCrowds("orthographic", [](unsigned seed, const libtrace::Camera& c) {
        libtrace::Camera o = seed == 4 ? libtrace::Camera::orbit(glm::dvec3(0.0), 20.0, 90.0, 30.0) : c;
        o.width = c.width, o.height = c.height, o.far_plane = c.far_plane;
        o.ortho = true;
        o.ortho_height = 24.0;
        return o;
    });
    // Fewer than in perspective (the near ones are no larger on screen than the rest), but some.
    EXPECT_GT(t.hidden, t.instances / 40);
    EXPECT_GT(t.off_screen, 0u);
    EXPECT_GT(t.clipped_sides, t.instances / 8);
}

TEST(InstanceCulling, KeepsWhatItCannotBound) {
    // Instances whose sphere the eye is against or inside are kept, and every instance whose only possible
    // occluder has no ball; orthographic, those whose quad would lie behind the near plane (lifted to it).
    Scene s = crowd(5);
    libtrace::Camera ortho = s.cam;
    ortho.ortho = true;
    ortho.ortho_height = 24.0;
    std::vector<CullInstance> behind_eye(2);
    for (CullInstance& c : behind_eye) {
        c.centre = s.cam.eye + glm::normalize(s.cam.target - s.cam.eye) * 0.5;  // its sphere through the eye's plane
        c.radius = 1.0;
        c.ball = c.centre;
        c.ball_radius = 0.8;
    }
    EXPECT_EQ(libpreview::cullInstances(ortho, behind_eye), (std::vector<uint8_t>{1, 1}));
    // A small one behind the first, whose ball's quad lies behind the near plane (clipped: not drawn): kept.
    behind_eye[1].centre = behind_eye[1].ball = s.cam.target;
    behind_eye[1].radius = 0.3;
    behind_eye[1].ball_radius = 0.2;
    EXPECT_EQ(libpreview::cullInstances(ortho, behind_eye), (std::vector<uint8_t>{1, 1}));
    behind_eye[0].centre = behind_eye[0].ball = glm::mix(s.cam.eye, s.cam.target, 0.5);  // now it is drawn: left out
    EXPECT_EQ(libpreview::cullInstances(ortho, behind_eye), (std::vector<uint8_t>{1, 0}));
    // Behind the ball's front on its middle line but in front of it near its rim (where the front curves back
    // towards the centre's depth): kept; behind its whole ball: left out.
    glm::dvec3 right, up, forward;
    s.cam.basis(right, up, forward);
    // (Sizes of several pixels: a pixel is a third of a unit here, and an instance no pixel centre's ray meets
    // is left out as a miss.)
    behind_eye[0].radius = 6.0;
    behind_eye[0].ball_radius = 5.4;
    behind_eye[1].radius = 0.5;
    behind_eye[1].centre = behind_eye[0].centre + right * (0.87 * 5.4) + forward * (-0.45 * 5.4 + 0.5);
    behind_eye[1].ball = behind_eye[1].centre;
    behind_eye[1].ball_radius = 0.3;
    EXPECT_EQ(libpreview::cullInstances(ortho, behind_eye), (std::vector<uint8_t>{1, 1}));
    behind_eye[1].centre += forward * 12.0;
    behind_eye[1].ball = behind_eye[1].centre;
    EXPECT_EQ(libpreview::cullInstances(ortho, behind_eye), (std::vector<uint8_t>{1, 0}));
    std::vector<CullInstance> two(2);
    two[0].centre = s.cam.eye + glm::dvec3(0.0, 0.0, 0.0);  // the eye at its centre
    two[0].radius = 1.0;
    two[0].ball = two[0].centre;
    two[0].ball_radius = 0.5;
    two[1].centre = s.cam.target;
    two[1].radius = 0.5;
    two[1].ball = two[1].centre;
    two[1].ball_radius = 0.3;
    EXPECT_EQ(libpreview::cullInstances(s.cam, two), (std::vector<uint8_t>{1, 1}));
    // One in front of another: the far one is left out; without the near one's ball, kept.
    two[0].centre = glm::mix(s.cam.eye, s.cam.target, 0.5);
    two[0].radius = 2.0;
    two[0].ball = two[0].centre;
    two[0].ball_radius = 1.8;
    EXPECT_EQ(libpreview::cullInstances(s.cam, two), (std::vector<uint8_t>{1, 0}));
    two[0].ball_radius = 0.0;
    EXPECT_EQ(libpreview::cullInstances(s.cam, two), (std::vector<uint8_t>{1, 1}));
    // Near the ball's rim, a small instance just behind the ball's front on its middle ray (by 0.01): where
    // the front curves back towards the centre's depth, beyond its middle, it is in front of it: kept. Nearer
    // the middle of the ball's disc it is behind the front at every pixel centre it may show at, though in
    // front of the ball's centre's depth plus its radius (the bound taken before the CPU's depth replaced the
    // pre-pass, 2026-12-25): left out, as the shader's rule says (checked against the oracle). Behind its
    // whole ball: left out.
    const CullInstance behind = two[1];
    two[0].ball_radius = 1.8;
    two[1].radius = 0.09;
    two[1].ball_radius = 0.05;
    const auto nearRim = [&](double f, double beyond) {  // at f of the ball's radius from its middle, sideways
        const double front = std::sqrt(1.0 - f * f) * 1.8;
        two[1].centre = two[0].centre + right * (f * 1.8) + forward * (-front + two[1].radius + beyond);
        two[1].ball = two[1].centre;
        Scene t = s;
        t.instances = two;
        size_t hidden = 0, off_screen = 0, sides = 0;
        checkAgainstTheShader(t, "near the rim", hidden, off_screen, sides);
        return libpreview::cullInstances(s.cam, two);
    };
    EXPECT_EQ(nearRim(0.9, 0.01), (std::vector<uint8_t>{1, 1}));
    EXPECT_EQ(nearRim(0.87, 0.01), (std::vector<uint8_t>{1, 0}));
    EXPECT_LT(glm::dot(two[1].centre - s.cam.eye, forward) - two[1].radius,
              glm::dot(two[0].ball - s.cam.eye, forward) + two[0].ball_radius);  // in front of the old bound
    EXPECT_EQ(nearRim(0.9, 3.0), (std::vector<uint8_t>{1, 0}));
    two[1] = behind;
    // Behind, but peeking out beside it: kept.
    two[1].centre = two[1].centre + right * 5.0;
    two[1].ball = two[1].centre;
    EXPECT_EQ(libpreview::cullInstances(s.cam, two), (std::vector<uint8_t>{1, 1}));
}

TEST(InstanceCulling, ClipsOnlyQuadsAQuarterOfWhichIsHidden) {
    // A small instance behind a large near one's ball, moved sideways step by step: first left out (behind the
    // ball everywhere), then kept and clipped (the ball hides a quarter of it or more), then kept whole (it
    // hides less; clipping there costs llvmpipe more than it saves). Never clipped with nothing in front.
    Scene s = crowd(6);
    glm::dvec3 right, up, forward;
    s.cam.basis(right, up, forward);
    std::vector<CullInstance> two(2);
    two[0].centre = glm::mix(s.cam.eye, s.cam.target, 0.5);
    two[0].radius = 2.0;
    two[0].ball = two[0].centre;
    two[0].ball_radius = 1.8;
    two[1].radius = 0.8;
    two[1].ball_radius = 0.5;
    auto clipped = [](const glm::vec4& r) {
        return std::abs(r.x) < libpreview::kNoClip || std::abs(r.y) < libpreview::kNoClip ||
               std::abs(r.z) < libpreview::kNoClip || std::abs(r.w) < libpreview::kNoClip;
    };
    int state = 0;  // 0 left out, 1 clipped, 2 whole: it only moves forward
    int seen[3] = {0, 0, 0};
    for (double offset = 0.0; offset < 6.0; offset += 0.05) {
        two[1].centre = s.cam.target + right * offset;
        two[1].ball = two[1].centre;
        std::vector<glm::vec4> clip;
        const std::vector<uint8_t> keep = libpreview::cullInstances(s.cam, two, nullptr, &clip);
        ASSERT_EQ(keep[0], 1);
        EXPECT_FALSE(clipped(clip[0])) << offset;  // nothing in front of it
        const int now = !keep[1] ? 0 : clipped(clip[1]) ? 1 : 2;
        EXPECT_GE(now, state) << "offset " << offset;
        state = std::max(state, now);
        ++seen[now];
        std::vector<CullInstance> alone{two[1]};
        alone[0].centre += forward * -10.0;  // the far one alone, nearer: no ball in front of it
        alone[0].ball = alone[0].centre;
        std::vector<glm::vec4> alone_clip;
        libpreview::cullInstances(s.cam, alone, nullptr, &alone_clip);
        EXPECT_FALSE(clipped(alone_clip[0])) << offset;
    }
    std::printf("left out at %d offsets, clipped at %d, whole at %d\n", seen[0], seen[1], seen[2]);
    EXPECT_GT(seen[0], 0);
    EXPECT_GT(seen[1], 0);
    EXPECT_GT(seen[2], 0);
}

}  // namespace
