#include "render/instance_culling.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

// The screen's pixel centres and, per pixel, an upper bound on the occlusion pre-pass's depth there
// (view-axis), from the balls marked so far that certainly cover its centre (floats rounded up, so each stays
// an upper bound: half the memory the scans walk).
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
                glm::ivec4* shown = nullptr, glm::ivec4* reachable = nullptr) const {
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
        if (!boundingRect(x0, x1, y0, y1, shows, *shown)) return true;
        if (reachable) {
            auto reaches = [&](int x, int y) {
                glm::dvec3 origin, dir;
                p.ray(x, y, origin, dir);
                return reach.shows(origin, dir);
            };
            boundingRect(x0, x1, y0, y1, reaches, *reachable);  // holds `shown`, so not empty
        }
        return false;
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
    // from it; orthographic, where its quad lies that far in front of the eye's plane): it marks the pixel
    // centres whose rays pass inside a slightly smaller ball, at an upper bound of its front's depth (its
    // centre's plus its radius).
    void markBall(const glm::dvec3& b, double radius, double near4, double near) {
        const double db = glm::length(b), r = radius * 0.999;
        if (!(r > 0.0) || !((p.ortho ? glm::dot(b, p.forward) - radius : db - radius) >= near4)) return;
        glm::dvec3 corners[4];
        tangentSquare(p, b, r, db, corners);
        int x0, x1, y0, y1;
        if (!pixelRect(p, corners, 4, near, x0, x1, y0, y1)) return;
        const glm::dvec3 axis = b / db;
        const double sine = r / db, cos2 = 1.0 - sine * sine;
        const float depth = std::nextafter(float(glm::dot(b, p.forward) + radius), std::numeric_limits<float>::infinity());
        for (int y = y0; y < y1; ++y) {
            float* row = &occluded[size_t(y) * size_t(p.width)];
            for (int x = x0; x < x1; ++x) {
                glm::dvec3 origin, ray;
                p.ray(x, y, origin, ray);
                bool inside;
                if (p.ortho) {
                    const glm::dvec3 ob = b - origin;
                    const double along = glm::dot(ob, ray);
                    inside = glm::dot(ob, ob) - along * along <= r * r;
                } else {
                    const double along = glm::dot(ray, axis);
                    inside = along > 0.0 && along * along >= cos2 * glm::dot(ray, ray);
                }
                if (inside) row[x] = std::min(row[x], depth);
            }
        }
    }
};

}  // namespace

std::vector<uint8_t> cullInstances(const libtrace::Camera& cam, const std::vector<CullInstance>& instances,
                                   CullCounts* counts, std::vector<glm::vec4>* clip) {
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
    const double near4 = 4.0 * cam.near_plane, far = cam.far_plane;
    CullCounts n;
    for (size_t i = 0; i < instances.size(); ++i) {
        const CullInstance& in = instances[i];
        const glm::dvec3 c = in.centre - cam.eye;
        const double d = glm::length(c), R = in.radius;
        // The quad: on the sphere's front plane (impostor.vert's tangent case) and every corner in front of the
        // eye, or it is kept as it is (the near-plane fallback, whose pixels are not bounded here; orthographic,
        // the quad lifted to the near plane).
        if (!(R > 0.0) || !((cam.ortho ? glm::dot(c, p.forward) - R : d - R) >= near4)) continue;
        glm::dvec3 corners[4];
        tangentSquare(p, c, R, d, corners);
        int x0, x1, y0, y1;
        if (!pixelRect(p, corners, 4, cam.near_plane, x0, x1, y0, y1)) continue;
        if (x0 >= x1 || y0 >= y1) {
            keep[i] = 0;  // no pixel centre on screen: the GL draws no fragment of it
            ++n.off_screen;
            continue;
        }
        // The quad's nearest view-axis depth (a plane: at a corner), then the shader's test with margins
        // beyond its float rounding (impostor.frag: culled where the pre-pass's depth < quadDepth (1 - 1e-5)
        // - 1e-6 far). Only pixels whose ray meets the sphere and the box can show it: those must be covered.
        double quad_min = std::numeric_limits<double>::infinity();
        for (const glm::dvec3& q : corners) quad_min = std::min(quad_min, glm::dot(q, p.forward));
        const glm::dvec2 at = p.project(c);
        const glm::ivec2 centre(int(std::floor(at.x)), int(std::floor(at.y)));
        glm::ivec4 shown, reachable;
        if (screen.hidden(x0, x1, y0, y1, quad_min * (1.0 - 1e-4) - 1e-5 * far, Reach(in, cam.eye, c, d, cam.ortho), centre,
                          clip ? &shown : nullptr, clip ? &reachable : nullptr)) {
            keep[i] = 0;
            ++n.hidden;
            continue;
        }
        // Clipped only where nearer instances hide a quarter or more of the rectangle where its rays meet its
        // sphere and box (a second scan): a clipped quad is a polygon of up to eight corners, and llvmpipe pays
        // for it more than the few fragments a smaller cut saves (3 000 scattered ducks, hiding little: 416-433
        // ms with every quad clipped against 294-309 unclipped; with this rule 306-309, and the ring 1.09-1.10
        // s against 1.18-1.20 with every quad clipped; docs/benchmarks.md). The box's projected rectangle in
        // place of the scan was tried: it is larger than where the rays meet both, so every quad was clipped.
        const auto area = [](const glm::ivec4& r) { return double(r.z - r.x) * double(r.w - r.y); };
        if (clip && area(shown) <= 0.75 * area(reachable)) {
            // The sides of the rectangle that cut the square's (pixel edges, normalised device coordinates: y up).
            glm::vec4& r = (*clip)[i];
            if (shown.x > x0) r.x = float(2.0 * shown.x / p.width - 1.0);
            if (shown.z < x1) r.z = float(2.0 * shown.z / p.width - 1.0);
            if (shown.w < y1) r.y = float(1.0 - 2.0 * shown.w / p.height);
            if (shown.y > y0) r.w = float(1.0 - 2.0 * shown.y / p.height);
        }
        screen.markBall(in.ball - cam.eye, in.ball_radius, near4, cam.near_plane);
    }
    if (counts) *counts = n;
    return keep;
}

}  // namespace libpreview
