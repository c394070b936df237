#include "render/instance_culling.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace libpreview {

namespace {

// Duff et al.'s branchless orthonormal basis, as impostor.vert builds its quad's (the same square).
void duffBasis(const glm::dvec3& n, glm::dvec3& t1, glm::dvec3& t2) {
    const double s = n.z >= 0.0 ? 1.0 : -1.0;
    const double a = -1.0 / (s + n.z);
    const double b = n.x * n.y * a;
    t1 = glm::dvec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    t2 = glm::dvec3(b, s + n.y * n.y * a, -n.y);
}

struct Projector {
    glm::dvec3 right, up, forward;
    double tan_y = 1.0, tan_x = 1.0;  // perspective
    bool ortho = false;
    double half_w = 1.0, half_h = 1.0;  // orthographic: the view's half width and height (world)
    int width = 0, height = 0;
    // Pixel coordinates (x from the left, y from the top; pixel centres at k + 0.5, as Camera::pixelRay) of
    // a point `q` relative to the eye (in front of it, perspective).
    glm::dvec2 project(const glm::dvec3& q) const {
        double sx = glm::dot(q, right) / half_w, sy = glm::dot(q, up) / half_h;
        if (!ortho) {
            const double z = glm::dot(q, forward);
            sx = glm::dot(q, right) / (z * tan_x), sy = glm::dot(q, up) / (z * tan_y);
        }
        return {(sx + 1.0) * 0.5 * width, (1.0 - sy) * 0.5 * height};
    }
    // Per column and row: the ray through pixel centre (x, y) is, perspective, from the eye along columns[x] +
    // rows[y] (not normalised; rows hold `forward`), orthographic from the eye + columns[x] + rows[y] along
    // `forward`.
    std::vector<glm::dvec3> columns, rows;
    void prepare() {
        columns.resize(size_t(width));
        rows.resize(size_t(height));
        const double sx = ortho ? half_w : tan_x, sy = ortho ? half_h : tan_y;
        for (int x = 0; x < width; ++x) columns[size_t(x)] = right * (((x + 0.5) / width * 2.0 - 1.0) * sx);
        for (int y = 0; y < height; ++y)
            rows[size_t(y)] = (ortho ? glm::dvec3(0.0) : forward) + up * ((1.0 - (y + 0.5) / height * 2.0) * sy);
    }
    // The ray through pixel centre (x, y): its origin relative to the eye and its direction (not normalised).
    void ray(int x, int y, glm::dvec3& origin, glm::dvec3& dir) const {
        const glm::dvec3 v = rows[size_t(y)] + columns[size_t(x)];
        origin = ortho ? v : glm::dvec3(0.0);
        dir = ortho ? forward : v;
    }
};

// The pixel centres inside the bounding rectangle of `points` (relative to the eye, each in front of it by
// at least `min_z`), widened by a pixel, clipped to the screen: [x0, x1) x [y0, y1). False where a point is
// not in front.
bool pixelRect(const Projector& p, const glm::dvec3* points, int count, double min_z, int& x0, int& x1, int& y0,
               int& y1) {
    glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (int i = 0; i < count; ++i) {
        if (!(glm::dot(points[i], p.forward) > min_z)) return false;
        const glm::dvec2 s = p.project(points[i]);
        lo = glm::min(lo, s);
        hi = glm::max(hi, s);
    }
    // Pixel centres k + 0.5 in [lo - 1, hi + 1].
    const auto first = [](double v, int n) { return int(std::clamp(std::ceil(v - 1.5), 0.0, double(n))); };
    const auto end = [](double v, int n) { return int(std::clamp(std::floor(v + 0.5) + 1.0, 0.0, double(n))); };
    x0 = first(lo.x, p.width);
    x1 = end(hi.x, p.width);
    y0 = first(lo.y, p.height);
    y1 = end(hi.y, p.height);
    return true;
}

// The four corners (relative to the eye) of the square on the plane touching a sphere (centre `c` relative
// to the eye, radius r, eye distance d > r) on the eye's side that holds its projection, as impostor.vert
// and occluder.vert draw it: perspective, half-size (d - r) tan(asin(r / d)) facing the eye; orthographic,
// half-size r facing the view.
void tangentSquare(const Projector& p, const glm::dvec3& c, double r, double d, glm::dvec3 corners[4]) {
    const glm::dvec3 along = p.ortho ? -p.forward : -c / d;  // towards the eye
    const double sine = r / d;
    const double half = p.ortho ? r : (d - r) * sine / std::sqrt(1.0 - sine * sine);
    glm::dvec3 t1, t2;
    duffBasis(along, t1, t2);
    const glm::dvec3 mid = c + along * r;
    for (int k = 0; k < 4; ++k)
        corners[k] = mid + t1 * ((k & 1) ? half : -half) + t2 * ((k & 2) ? half : -half);
}

// Whether the ray (origin relative to the eye, direction `ray`, any length; orthographic: the whole line) can
// show the instance: it meets its sphere (perspective: within its cone from the eye, axis towards its centre,
// hit_cos2 cos^2 of its angular radius; orthographic: within the hit radius of its centre) and, where it has
// one, its box.
struct Reach {
    glm::dvec3 axis{0.0}, centre{0.0}, box_o{0.0}, box_a[3];  // box_o: the eye in the box's frame (faces at +-1); box_a: duals
    double hit_cos2 = 1.0, hit_r2 = 0.0;
    bool has_box = false, ortho = false;

    Reach(const CullInstance& in, const glm::dvec3& eye, const glm::dvec3& c, double d, bool orthographic)
        : centre(c), has_box(in.has_box), ortho(orthographic) {
        axis = c / d;
        const double hit_radius = in.hit_radius > 0.0 ? in.hit_radius : in.radius;  // unset: the quad's sphere
        const double hit_sine = std::min(hit_radius / d, 1.0);
        hit_cos2 = 1.0 - hit_sine * hit_sine;
        hit_r2 = hit_radius * hit_radius;
        if (has_box)
            for (int k = 0; k < 3; ++k) {
                box_a[k] = in.box_axes[k] / glm::dot(in.box_axes[k], in.box_axes[k]);
                box_o[k] = glm::dot(eye - in.box_centre, box_a[k]);
            }
    }
    bool shows(const glm::dvec3& origin, const glm::dvec3& ray) const {
        if (ortho) {
            const glm::dvec3 oc = centre - origin;
            const double along = glm::dot(oc, ray);  // ray: the unit view direction
            if (glm::dot(oc, oc) - along * along > hit_r2) return false;
        } else {
            const double along = glm::dot(ray, axis);
            if (!(along > 0.0) || along * along < hit_cos2 * glm::dot(ray, ray)) return false;
        }
        if (!has_box) return true;
        double t0 = ortho ? -std::numeric_limits<double>::infinity() : 0.0, t1 = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 3; ++k) {
            const double dk = glm::dot(ray, box_a[k]), ok = box_o[k] + glm::dot(origin, box_a[k]);
            if (std::abs(dk) < 1e-300) {
                if (std::abs(ok) > 1.0) return false;
                continue;
            }
            double ta = (-1.0 - ok) / dk, tb = (1.0 - ok) / dk;
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
        }
        return t0 <= t1;
    }
};

// The screen's pixel centres and, per pixel, the view-axis depth where its ray enters the nearest of the
// balls marked so far (each a little smaller than the pre-pass draws it, floats rounded up: an upper bound on
// the pre-pass's depth there, and the depth the renderer hands the shader in its place).
struct Screen {
    Projector p;
    std::vector<float> occluded;

    // Whether every pixel centre in [x0, x1) x [y0, y1) where `reach` shows holds a bound below `limit`, with a
    // margin of 1e-4: compared as floats against the limit over (1 + 1e-4), rounded down, which only ever asks
    // for more. Where some does not, and `shown` is given, it receives the smallest rectangle [x0, x1) x [y0,
    // y1) of pixel centres that holds every such pixel (the rest of the square's fragments the shader would
    // discard).
    // `centre`: a pixel tried first (where the instance's centre projects: in a crowd that hides little, most
    // instances show there, and the scan ends at once unless `shown` asks for the rectangle).
    bool hidden(int x0, int x1, int y0, int y1, double limit, const Reach& reach, glm::ivec2 centre,
                glm::ivec4* shown = nullptr) const {
        const float below = std::nextafter(float(limit / (1.0 + 1e-4)), -std::numeric_limits<float>::infinity());
        auto shows = [&](int x, int y) {
            if (occluded[size_t(y) * size_t(p.width) + size_t(x)] < below) return false;
            glm::dvec3 origin, dir;
            p.ray(x, y, origin, dir);
            return reach.shows(origin, dir);
        };
        if (!shown) {
            if (centre.x >= x0 && centre.x < x1 && centre.y >= y0 && centre.y < y1 && shows(centre.x, centre.y)) return false;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x)
                    if (shows(x, y)) return false;
            return true;
        }
        return !boundingRect(x0, x1, y0, y1, shows, *shown);
    }
    // The smallest rectangle of the pixel centres in [x0, x1) x [y0, y1) whose rays `reach` shows (the bounds
    // aside); false where there is none.
    bool reachable(int x0, int x1, int y0, int y1, const Reach& reach, glm::ivec4& out) const {
        auto reaches = [&](int x, int y) {
            glm::dvec3 origin, dir;
            p.ray(x, y, origin, dir);
            return reach.shows(origin, dir);
        };
        return boundingRect(x0, x1, y0, y1, reaches, out);
    }
    // The smallest rectangle [x0, x1) x [y0, y1) (out: x0, y0, x1, y1) of the pixels in the given one where
    // `holds` is true: the first and last rows that hold one, then in the rows between them the first and
    // last columns (each scan stops at the first pixel that holds). False where none does.
    template <typename Holds>
    static bool boundingRect(int x0, int x1, int y0, int y1, const Holds& holds, glm::ivec4& out) {
        auto row = [&](int y) {
            for (int x = x0; x < x1; ++x)
                if (holds(x, y)) return true;
            return false;
        };
        int top = y0;
        while (top < y1 && !row(top)) ++top;
        if (top == y1) return false;
        int bottom = y1 - 1;
        while (bottom > top && !row(bottom)) --bottom;
        auto column = [&](int x) {
            for (int y = top; y <= bottom; ++y)
                if (holds(x, y)) return true;
            return false;
        };
        int left = x0;
        while (!column(left)) ++left;
        int right = x1 - 1;
        while (right > left && !column(right)) --right;
        out = glm::ivec4(left, top, right + 1, bottom + 1);
        return true;
    }
    // A kept instance's ball (centre b relative to the eye, radius r, drawn where the eye is at least near4
    // from it; orthographic, where its quad lies that far in front of the eye's plane): marks, in rows [row0,
    // row1), the pixel centres whose rays pass inside a slightly smaller ball, at an upper bound of the
    // view-axis depth where they enter it (that smaller ball's front, in double, rounded up to a float): what
    // the occlusion pre-pass draws there, or a little deeper.
    void markBall(const glm::dvec3& b, double radius, double near4, double near, int row0, int row1) {
        const double db = glm::length(b);
        if (!(radius > 0.0) || !((p.ortho ? glm::dot(b, p.forward) - radius : db - radius) >= near4)) return;
        const double r = radius * 0.999, r2 = r * r, bb = db * db;
        glm::dvec3 corners[4];
        tangentSquare(p, b, r, db, corners);
        int x0, x1, y0, y1;
        if (!pixelRect(p, corners, 4, near, x0, x1, y0, y1)) return;
        y0 = std::max(y0, row0);
        y1 = std::min(y1, row1);
        for (int y = y0; y < y1; ++y) {
            float* row = &occluded[size_t(y) * size_t(p.width)];
            for (int x = x0; x < x1; ++x) {
                glm::dvec3 origin, ray;
                p.ray(x, y, origin, ray);
                double depth;
                if (p.ortho) {
                    // Along the unit view direction from the eye's plane (origin in it): depth is the distance.
                    const glm::dvec3 ob = b - origin;
                    const double along = glm::dot(ob, ray), miss2 = glm::dot(ob, ob) - along * along;
                    if (!(miss2 <= r2)) continue;
                    depth = along - std::sqrt(r2 - miss2);
                } else {
                    // From the eye along `ray`, whose view-axis component is 1: the parameter is the depth.
                    const double vb = glm::dot(ray, b), vv = glm::dot(ray, ray), disc = vb * vb - vv * (bb - r2);
                    if (!(vb > 0.0) || !(disc >= 0.0)) continue;
                    depth = (vb - std::sqrt(disc)) / vv;
                }
                const float bound = std::nextafter(float(depth), std::numeric_limits<float>::infinity());
                row[x] = std::min(row[x], bound);
            }
        }
    }
};

// Each instance's own, found in parallel before the walk: its square's pixel centres, the depth its test
// compares with and the pixel its centre projects to.
enum : uint8_t { kKept, kOffScreen, kTested };
struct Test {
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    double limit = 0.0, d = 0.0;
    glm::ivec2 centre{0};
};

void prepareTests(const Projector& p, const libtrace::Camera& cam, const std::vector<CullInstance>& instances,
                  std::vector<uint8_t>& state, std::vector<Test>& tests) {
    state.assign(instances.size(), kKept);
    tests.assign(instances.size(), Test{});
    const double near4 = 4.0 * cam.near_plane, far = cam.far_plane;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, instances.size(), 4096), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t i = range.begin(); i < range.end(); ++i) {
            const CullInstance& in = instances[i];
            const glm::dvec3 c = in.centre - cam.eye;
            const double d = glm::length(c), R = in.radius;
            // The quad: on the sphere's front plane (impostor.vert's tangent case) and every corner in front of
            // the eye, or it is kept as it is (the near-plane fallback, whose pixels are not bounded here;
            // orthographic, the quad lifted to the near plane).
            if (!(R > 0.0) || !((cam.ortho ? glm::dot(c, p.forward) - R : d - R) >= near4)) continue;
            glm::dvec3 corners[4];
            tangentSquare(p, c, R, d, corners);
            Test& t = tests[i];
            if (!pixelRect(p, corners, 4, cam.near_plane, t.x0, t.x1, t.y0, t.y1)) continue;
            if (t.x0 >= t.x1 || t.y0 >= t.y1) {
                state[i] = kOffScreen;  // no pixel centre on screen: the GL draws no fragment of it
                continue;
            }
            // The quad's nearest view-axis depth (a plane: at a corner), then the shader's test with margins
            // beyond its float rounding (impostor.frag: culled where the pre-pass's depth < quadDepth (1 - 1e-5)
            // - 1e-6 far). Only pixels whose ray meets the sphere and the box can show it: those must be covered.
            double quad_min = std::numeric_limits<double>::infinity();
            for (const glm::dvec3& q : corners) quad_min = std::min(quad_min, glm::dot(q, p.forward));
            t.limit = quad_min * (1.0 - 1e-4) - 1e-5 * far;
            t.d = d;
            const glm::dvec2 at = p.project(c);
            t.centre = glm::ivec2(int(std::floor(at.x)), int(std::floor(at.y)));
            state[i] = kTested;
        }
    });
}

// An instance that may show in a band, and (with rectangles asked for) the pixel centres there where it may.
struct Shown {
    size_t i;
    glm::ivec4 rect;
};

// The front-to-back walk, in bands of rows at once (in parallel): within a band, each instance is tested on
// its square's pixel centres there, and its ball marks the band's pixels only where it may show in the band.
// Where it is hidden in a band, its mark there would change no bound: each pixel centre whose ray enters its
// ball is one where its ray meets its sphere and box (the ball lies within both), so one its test found
// bounded nearer than its quad's front, and the ball lies behind the quad's plane, so it would mark a deeper
// depth. So the result is that of one walk over the whole screen (tests/unit compares them; where a ball
// pokes out of its box that may not hold, and the result only keeps more: the header). (A ball's pixels lie
// within its sphere's square's rectangle, so the bands that square spans.) Per band, what may show there.
std::vector<std::vector<Shown>> walkInBands(Screen& screen, const libtrace::Camera& cam,
                                            const std::vector<CullInstance>& instances, const std::vector<uint8_t>& state,
                                            const std::vector<Test>& tests, int bands, bool rects) {
    const auto bandRow = [&](int b) { return int(int64_t(cam.height) * b / bands); };  // its first row
    std::vector<std::vector<uint32_t>> in_band{size_t(bands)};  // each band's instances, in order
    for (size_t i = 0; i < instances.size(); ++i) {
        if (state[i] != kTested) continue;
        const Test& t = tests[i];
        int b = int(int64_t(t.y0) * bands / cam.height);
        while (b > 0 && bandRow(b) > t.y0) --b;
        for (; b < bands && bandRow(b) < t.y1; ++b)
            if (bandRow(b + 1) > t.y0) in_band[size_t(b)].push_back(uint32_t(i));
    }
    const double near4 = 4.0 * cam.near_plane;
    std::vector<std::vector<Shown>> shown_in{size_t(bands)};
    tbb::parallel_for(0, bands, [&](int b) {
        const int row0 = bandRow(b), row1 = bandRow(b + 1);
        for (const uint32_t i : in_band[size_t(b)]) {
            const Test& t = tests[i];
            const CullInstance& in = instances[i];
            glm::ivec4 rect(0);
            if (screen.hidden(t.x0, t.x1, std::max(t.y0, row0), std::min(t.y1, row1), t.limit,
                              Reach(in, cam.eye, in.centre - cam.eye, t.d, cam.ortho), t.centre, rects ? &rect : nullptr))
                continue;
            shown_in[size_t(b)].push_back({i, rect});
            screen.markBall(in.ball - cam.eye, in.ball_radius, near4, cam.near_plane, row0, row1);
        }
    });
    return shown_in;
}

// Clipped only where nearer instances hide a quarter or more of the rectangle where its rays meet its sphere
// and box (a scan of its own, in parallel): a clipped quad is a polygon of up to eight corners, and llvmpipe
// pays for it more than the few fragments a smaller cut saves (3 000 scattered ducks, hiding little: 416-433
// ms with every quad clipped against 294-309 unclipped; with this rule 306-309, and the ring 1.09-1.10 s
// against 1.18-1.20 with every quad clipped; docs/benchmarks.md). The box's projected rectangle in place of
// the scan was tried: it is larger than where the rays meet both, so every quad was clipped.
void clipRectangles(const Screen& screen, const libtrace::Camera& cam, const std::vector<CullInstance>& instances,
                    const std::vector<Test>& tests, const std::vector<size_t>& kept, const std::vector<glm::ivec4>& shown,
                    std::vector<glm::vec4>& clip) {
    const Projector& p = screen.p;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, kept.size(), 256), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t k = range.begin(); k < range.end(); ++k) {
            const size_t i = kept[k];
            const Test& t = tests[i];
            const Reach reach(instances[i], cam.eye, instances[i].centre - cam.eye, t.d, cam.ortho);
            glm::ivec4 reachable(0);
            screen.reachable(t.x0, t.x1, t.y0, t.y1, reach, reachable);  // holds `shown`, so not empty
            const glm::ivec4& sh = shown[i];
            const auto area = [](const glm::ivec4& r) { return double(r.z - r.x) * double(r.w - r.y); };
            if (area(sh) > 0.75 * area(reachable)) continue;
            // The sides of the rectangle that cut the square's (pixel edges, normalised device coordinates: y up).
            glm::vec4& r = clip[i];
            if (sh.x > t.x0) r.x = float(2.0 * sh.x / p.width - 1.0);
            if (sh.z < t.x1) r.z = float(2.0 * sh.z / p.width - 1.0);
            if (sh.w < t.y1) r.y = float(1.0 - 2.0 * sh.w / p.height);
            if (sh.y > t.y0) r.w = float(1.0 - 2.0 * sh.y / p.height);
        }
    });
}

}  // namespace

std::vector<uint8_t> cullInstances(const libtrace::Camera& cam, const std::vector<CullInstance>& instances,
                                   CullCounts* counts, std::vector<glm::vec4>* clip, int bands, std::vector<float>* occluder) {
    std::vector<uint8_t> keep(instances.size(), 1);
    if (clip) clip->assign(instances.size(), glm::vec4(-kNoClip, -kNoClip, kNoClip, kNoClip));
    if (cam.width <= 0 || cam.height <= 0 || instances.empty()) return keep;
    Screen screen;
    Projector& p = screen.p;
    cam.basis(p.right, p.up, p.forward);
    p.width = cam.width;
    p.height = cam.height;
    p.tan_y = std::tan(glm::radians(cam.fov_deg) * 0.5);
    p.tan_x = p.tan_y * double(cam.width) / double(cam.height);
    p.ortho = cam.ortho;
    p.half_h = cam.ortho_height * 0.5;
    p.half_w = p.half_h * double(cam.width) / double(cam.height);
    p.prepare();
    screen.occluded.assign(size_t(cam.width) * size_t(cam.height), std::numeric_limits<float>::infinity());

    std::vector<uint8_t> state;
    std::vector<Test> tests;
    prepareTests(p, cam, instances, state, tests);
    bands = std::clamp(bands > 0 ? bands : cam.height / 48, 1, cam.height);
    const std::vector<std::vector<Shown>> shown_in = walkInBands(screen, cam, instances, state, tests, bands, clip != nullptr);

    // Kept where it may show in some band; its rectangle is the union of the bands'.
    CullCounts n;
    for (size_t i = 0; i < instances.size(); ++i) {
        if (state[i] == kOffScreen) ++n.off_screen;
        if (state[i] != kKept) keep[i] = 0;
    }
    constexpr int kBig = std::numeric_limits<int>::max();
    std::vector<glm::ivec4> shown(clip ? instances.size() : 0, glm::ivec4(kBig, kBig, -kBig, -kBig));
    std::vector<size_t> tested_kept;  // with `clip`
    for (const std::vector<Shown>& band : shown_in)
        for (const Shown& s : band) {
            if (!keep[s.i] && clip) tested_kept.push_back(s.i);
            keep[s.i] = 1;
            if (clip) {
                glm::ivec4& r = shown[s.i];
                r = glm::ivec4(std::min(r.x, s.rect.x), std::min(r.y, s.rect.y), std::max(r.z, s.rect.z), std::max(r.w, s.rect.w));
            }
        }
    for (size_t i = 0; i < instances.size(); ++i)
        if (state[i] == kTested && !keep[i]) ++n.hidden;
    if (clip) clipRectangles(screen, cam, instances, tests, tested_kept, shown, *clip);
    if (counts) *counts = n;
    if (occluder) *occluder = std::move(screen.occluded);
    return keep;
}

}  // namespace libpreview
