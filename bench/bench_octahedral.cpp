// True Impostors against the octahedral impostors users bake today (octahedral.h), through the same verify
// harness (libpreview::verifySubject): per model, the atlases below, their texture bytes and one frame's
// time (one instance filling a 1024 x 768 view, median of three draws), and verify's figures per view
// group, as the mean over the group's views and the mean over its worst 5 % (at least one view):
//   default   the 28 default views, camera at 3 R
//   dense     200 directions spread evenly over the sphere, 3 R
//   poles     the dense directions 60 degrees or more above or below the horizon
//   horizon   the dense directions within 10 degrees of the horizon (a ground-level camera's views)
//   close     the 28 default views with the camera at 1.5 R
//   far       the 28 default views with the camera about 10 R away (each view at its own distance from 9.5 to
//             10.5 R, farDistance; where orthographic frames fit a perspective view)
//   ground    the default views from above the horizon, the picture cut by a ground plane through the
//             bounding sphere's centre: IoU of "the object in front of the plane" against the real mesh's,
//             what the written depth decides where an impostor meets the ground
// Atlases: ours at the default bake (512^2, axes auto) and at the largest resolution whose texture bytes
// are at most the octahedral atlas's ("ours = bytes"), the latter also drawn with the march whose frame
// time is nearest the octahedral one's ("ours = time"); octahedral 16 x 16 frames in 2048^2, full sphere and
// upper hemisphere; block-compressed (issue 23), the octahedral full atlas in BC3 ("octahedral full BC3") and
// ours with --textures bc and --textures astc at the largest resolution whose bytes.gpu fits that ("ours bc =
// GPU bytes", "ours astc = GPU bytes"); the GPU MiB column is what each takes as uploaded. Pictures at 160^2, default render settings otherwise (the default filter per
// axes).
// --sheet DIR writes per model a contact sheet (octahedral_MODEL.png) and the ground plane's picture
// (ground_MODEL.png).
// --at-octahedral-time: per model, octahedral full against our 24 cheapest settings (atOctahedralTime), one table.
// Usage: bench_octahedral [--csv FILE] [--sheet DIR] [--frame-times | --at-octahedral-time] [mesh ...] (default: every shared model,
// rest pose, and the generated shapes); a Markdown table on standard output, progress on standard error.
// --frame-times: the frame times only (no verification; a minute or two on a GPU, bench/gpu.sh), one table
// with the mean ratio to the octahedral impostor's, and ours at the default with every layer whole
// (--layer-storage dense) beside it: what the sparse layers cost or save in frame time, in the same run; and
// ours and octahedral full drawn with every verification target, as the frame times before 2026-12-24 were.
// Every other frame time is a game's draw (RenderOptions::colour_only: the colour and depth, ours with the
// port's shader).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "analytic.h"
#include "shared_models.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/frames.h"
#include "libbake/load_mesh.h"
#include "libbake/pictures.h"
#include "libbake/verify.h"
#include "libpreview/gl_context.h"
#include "libpreview/verify_atlas.h"
#include "octahedral.h"

namespace fs = std::filesystem;

namespace {

constexpr int kPicture = 160;
constexpr int kDense = 200;

// The far group's camera distance for default view k, in bounding radii: 9.5 to 10.5 R, spread by the golden
// ratio. One distance for every view would measure how the pixel grid happens to fall on axis-aligned edges:
// at exactly 10 R the Box's edges lie 0.03 px from the pixel centres of its six face-on views, and a half-texel
// shift of the silhouette (a 256^2 bake's sampling) takes a ring of pixels in or out of all six at once (its IoU
// 0.867 there, 0.996-1.0 at 9.9 and 10.1 R).
double farDistance(size_t k) {
    const double golden = 0.6180339887498949;
    const double f = double(k) * golden - std::floor(double(k) * golden);
    return 9.5 + f;
}

// A technique's draw of one instance; colour_only: what a game draws (RenderOptions::colour_only), for its
// frame time.
using Draw = std::function<libpreview::PreviewFrame(const libtrace::Camera&, bool colour_only)>;

struct Technique {
    std::string name;
    uint64_t bytes = 0;
    std::string settings;
    Draw draw;
    double frame_ms = 0.0;
    uint64_t gpu = 0;  // what it takes in GPU memory as uploaded (ours: the manifest's bytes.gpu)
};

struct Stats {
    double mean = 0.0, worst = 0.0;
};

// The mean and the mean of the worst 5 % (at least one) of `values`; `higher_is_better` orders them.
Stats stats(std::vector<double> values, bool higher_is_better) {
    Stats s;
    if (values.empty()) return s;
    for (double v : values) s.mean += v;
    s.mean /= double(values.size());
    std::sort(values.begin(), values.end());
    if (!higher_is_better) std::reverse(values.begin(), values.end());
    const size_t n = std::max<size_t>(1, (values.size() + 19) / 20);
    for (size_t i = 0; i < n; ++i) s.worst += values[i];
    s.worst /= double(n);
    return s;
}

struct GroupFigures {
    std::string group;
    size_t views = 0;
    Stats iou, p95, normal, albedo;
};

GroupFigures summarise(const std::string& group, const std::vector<libbake::ViewMetrics>& views) {
    GroupFigures g;
    g.group = group;
    g.views = views.size();
    std::vector<double> iou, p95, normal, albedo;
    for (const libbake::ViewMetrics& m : views) {
        iou.push_back(m.iou);
        p95.push_back(m.depth_error_p95);
        normal.push_back(m.normal_error_median_deg);
        albedo.push_back(std::min(m.albedo_psnr_db, 60.0));  // 100 means identical: capped so means read
    }
    g.iou = stats(iou, true);
    g.p95 = stats(p95, false);
    g.normal = stats(normal, false);
    g.albedo = stats(albedo, true);
    return g;
}

// The share of pixels where the picture and the reference agree that the object is in front of a ground
// plane y = centre.y (IoU of the two "object in front" masks; 1 when neither shows any).
double groundIou(const libtrace::GBuffer& ref, const libtrace::GBuffer& imp, const libtrace::Camera& cam, double y0) {
    uint64_t both = 0, either = 0;
    for (int y = 0; y < ref.height; ++y)
        for (int x = 0; x < ref.width; ++x) {
            glm::dvec3 o, d;
            cam.pixelRay(x, y, o, d);
            const double t = std::abs(d.y) > 1e-12 ? (y0 - o.y) / d.y : -1.0;
            const double plane = t > 0.0 ? t : 1e300;
            const size_t i = size_t(y) * size_t(ref.width) + size_t(x);
            const bool a = ref.covered[i] && ref.distance[i] < plane, b = imp.covered[i] && imp.distance[i] < plane;
            both += a && b;
            either += a || b;
        }
    return either ? double(both) / double(either) : 1.0;
}

// The median of three frames after a warm-up, each drawn as a game draws it: the colour and the depth only
// (ours with the port's shader), so that no technique pays for the verification targets it writes.
double medianMs(const Draw& draw, const libtrace::Camera& cam, bool colour_only = true) {
    draw(cam, colour_only);
    std::vector<double> t;
    for (int k = 0; k < 3; ++k) t.push_back(draw(cam, colour_only).seconds);
    std::sort(t.begin(), t.end());
    return t[1] * 1e3;
}

struct ModelRun {
    std::string name;
    std::vector<Technique> techniques;
    std::map<std::string, std::vector<GroupFigures>> figures;  // per technique
    std::map<std::string, Stats> ground;
    double dense_layers_ms = 0.0;  // ours, default, with --layer-storage dense
    // Ours at the default and octahedral full drawn with every verification target (what the frame times
    // before 2026-12-24 measured: four RGBA32F targets beside the colour for ours, two for octahedral).
    double ours_all_targets_ms = 0.0, octa_all_targets_ms = 0.0;
};

libbake::BakeResult bakeOurs(const libbake::LoadedMesh& mesh, int res, const libbake::Sphere* sphere,
                             libbake::BakeSettings& s) {
    s = {};
    s.resolution = res;
    if (sphere) {
        s.sphere = *sphere;
    }
    return libbake::bake(mesh.mesh, s);
}

// Copies an n x n RGB8 cell into row r, column c of a picture `cols` cells wide.
void pasteCell(std::vector<uint8_t>& rgb, int cols, int n, int r, int c, const std::vector<uint8_t>& cell) {
    for (int y = 0; y < n; ++y)
        std::copy(cell.begin() + size_t(y) * size_t(n) * 3, cell.begin() + size_t(y + 1) * size_t(n) * 3,
                  rgb.begin() + ((size_t(r) * size_t(n) + size_t(y)) * size_t(cols) * size_t(n) + size_t(c) * size_t(n)) * 3);
}

// A contact sheet: rows of views (above, horizon, below, between frames, close-up), columns the reference
// and each technique, each cell labelled.
void writeSheet(const std::string& path, const libbake::FrameSet& frames, const std::vector<Technique>& ts,
                const glm::dvec3& centre, double radius) {
    struct Row {
        libbake::ViewDirection view;
        double distance;
        const char* label;
    };
    const Row rows[] = {{{"above", 20.0, 70.0}, 3.0, "above"},
                        {{"horizon", 33.0, 2.0}, 3.0, "horizon"},
                        {{"below", 200.0, -60.0}, 3.0, "below"},
                        {{"between frames", 101.0, 27.0}, 3.0, "between"},
                        {{"close", 60.0, 15.0}, 1.5, "close 1.5R"}};
    const int cols = 1 + int(ts.size()), n = 200;
    std::vector<uint8_t> rgb(size_t(cols) * size_t(n) * 5 * size_t(n) * 3, 0);
    const libtrace::Scene scene(frames.first.mesh, libtrace::Placement{centre, 1.0 / radius, glm::dvec3(0.0)});
    for (int r = 0; r < 5; ++r) {
        libpreview::CameraRig rig;
        rig.width = rig.height = n;
        rig.distance = rows[r].distance;
        const libtrace::Camera cam = rig.camera(rows[r].view, centre, radius);
        for (int c = 0; c < cols; ++c) {
            std::vector<uint8_t> cell;
            if (c == 0) {
                cell = libbake::toSrgb8(libtrace::renderReference(scene, cam, {}), glm::vec3(0.0f));
            } else {
                cell = libbake::dropAlpha(ts[size_t(c - 1)].draw(cam, false).rgba);
            }
            const std::string label = (c == 0 ? std::string("real mesh") : ts[size_t(c - 1)].name) +
                                      (c == 0 ? std::string(", ") + rows[r].label : std::string());
            libbake::drawLabel(cell, n, n, 4, 4, label, 13);
            pasteCell(rgb, cols, n, r, c, cell);
        }
    }
    libbake::writePicture(path, cols * n, 5 * n, 3, rgb);
}

// Where the picture meets a ground plane through the bounding sphere's centre: each technique's colour
// where its written depth is nearer than the plane, else the plane (a checker of R / 4 cells) — the
// intersection line a scene shows. Columns: the real mesh, then each technique; two views.
void writeGround(const std::string& path, const libbake::FrameSet& frames, const std::vector<Technique>& ts,
                 const glm::dvec3& centre, double radius) {
    const libbake::ViewDirection views[] = {{"ground, 25 deg", 35.0, 25.0}, {"ground, 8 deg", 160.0, 8.0}};
    const int cols = 1 + int(ts.size()), n = 240;
    std::vector<uint8_t> rgb(size_t(cols) * size_t(n) * 2 * size_t(n) * 3, 0);
    const libtrace::Scene scene(frames.first.mesh, libtrace::Placement{centre, 1.0 / radius, glm::dvec3(0.0)});
    for (int r = 0; r < 2; ++r) {
        libpreview::CameraRig rig;
        rig.width = rig.height = n;
        rig.distance = 3.0;
        const libtrace::Camera cam = rig.camera(views[r], centre, radius);
        for (int c = 0; c < cols; ++c) {
            const libtrace::GBuffer f = c == 0 ? libtrace::renderReference(scene, cam, {}) : ts[size_t(c - 1)].draw(cam, false).frame;
            std::vector<uint8_t> cell = libbake::toSrgb8(f, glm::vec3(0.0f));
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    glm::dvec3 o, d;
                    cam.pixelRay(x, y, o, d);
                    const double t = std::abs(d.y) > 1e-12 ? (centre.y - o.y) / d.y : -1.0;
                    const size_t i = size_t(y) * size_t(n) + size_t(x);
                    if (t <= 0.0 || (f.covered[i] && f.distance[i] < t)) continue;
                    const glm::dvec3 p = (o + d * t - centre) / (radius / 4.0);
                    const bool dark = (int(std::floor(p.x)) + int(std::floor(p.z))) & 1;
                    for (int k = 0; k < 3; ++k) cell[i * 3 + size_t(k)] = dark ? 70 : uint8_t(k == 2 ? 150 : 120);
                }
            libbake::drawLabel(cell, n, n, 4, 4, c == 0 ? std::string("real mesh") : ts[size_t(c - 1)].name, 13);
            pasteCell(rgb, cols, n, r, c, cell);
        }
    }
    libbake::writePicture(path, cols * n, 2 * n, 3, rgb);
}

// An atlas's manifest figure bytes.KEY ("texture", "gpu").
uint64_t manifestBytes(const libpreview::ImpostorRenderer& r, const char* key) {
    return r.atlas().document["bytes"][key].get<uint64_t>();
}

// Ours block-compressed at equal GPU memory (issue 23): the largest resolution (a multiple of 16 from 16 to
// 1024) at which the default bake with `textures` (bc or astc) has bytes.gpu at most `budget`, that atlas left
// written in `dir`. Found by bisection on written atlases: bytes.gpu counts what the resolution alone does not
// give (the pyramids' and union grid's shapes, the axes and layers the bake chooses, the pages).
int blockResolutionWithin(const libbake::LoadedMesh& mesh, const libbake::Sphere* sphere, const libbake::SourceInfo& src,
                          const std::string& dir, uint64_t budget, libbake::TextureEncoding textures) {
    auto gpuAt = [&](int res) {
        libbake::BakeSettings s;
        const libbake::BakeResult r = bakeOurs(mesh, res, sphere, s);
        s.textures = textures;
        fs::remove_all(dir);
        libbake::writeAtlas(dir, r, s, src);
        return libbake::readAtlas(dir).document["bytes"]["gpu"].get<uint64_t>();
    };
    int lo = 16, hi = 1024;
    while (hi - lo > 16) {
        const int mid = (lo + hi) / 2 / 16 * 16;
        (gpuAt(mid) <= budget ? lo : hi) = mid;
    }
    gpuAt(lo);
    return lo;
}

// Ours at equal bytes: the largest resolution (a multiple of 16) whose texture fits `budget`: a first guess
// from 256^2 by the bytes' square law, then bisection between a fitting and a too large one.
libbake::BakeResult bakeAtBytes(const libbake::LoadedMesh& mesh, const libbake::Sphere* sphere, uint64_t budget,
                                libbake::BakeSettings& s_eq) {
    int lo = 256, hi = 0;
    libbake::BakeResult eq = bakeOurs(mesh, lo, sphere, s_eq);
    auto fits = [&](int r, libbake::BakeResult& result, libbake::BakeSettings& settings) {
        result = bakeOurs(mesh, r, sphere, settings);
        return libbake::textureBytes(result, settings) <= budget;
    };
    while (libbake::textureBytes(eq, s_eq) > budget && lo > 16) {
        hi = lo;
        lo = std::max(16, lo / 2 / 16 * 16);
        eq = bakeOurs(mesh, lo, sphere, s_eq);
    }
    if (!hi) {
        const double grow = std::sqrt(double(budget) / double(libbake::textureBytes(eq, s_eq)));
        hi = std::clamp(int(std::ceil(lo * grow * 1.1 / 16.0)) * 16, lo + 16, 2048);
        libbake::BakeResult r;
        libbake::BakeSettings st;
        while (hi < 2048 && fits(hi, r, st)) {
            lo = hi;
            eq = std::move(r);
            s_eq = st;
            hi = std::min(2048, hi * 2);
        }
    }
    while (hi - lo > 16) {
        const int mid = (lo + hi) / 2 / 16 * 16;
        libbake::BakeResult r;
        libbake::BakeSettings st;
        if (fits(mid, r, st)) {
            lo = mid;
            eq = std::move(r);
            s_eq = st;
        } else {
            hi = mid;
        }
    }
    return eq;
}

// Every technique of `run` verified in the view groups (default, dense, poles, horizon, close, far) and
// against the ground plane, into run.figures and run.ground.
void verifyGroups(ModelRun& run, const libbake::FrameSet& frames, const glm::dvec3& centre, double radius) {
    const std::string& name = run.name;
    // The view groups.
    const std::vector<libbake::ViewDirection> defaults = libbake::defaultViews(), dense = libbake::evenViews(kDense);
    std::vector<libbake::ViewDirection> poles, horizon, above;
    for (const libbake::ViewDirection& v : dense) {
        if (std::abs(v.elevation_deg) >= 60.0) poles.push_back(v);
        if (std::abs(v.elevation_deg) <= 10.0) horizon.push_back(v);
    }
    for (const libbake::ViewDirection& v : defaults)
        if (v.elevation_deg >= 0.0) above.push_back(v);
    libpreview::ReferenceCache far_refs, close_refs, far10_refs;
    for (const Technique& t : run.techniques) {
        libpreview::VerifySubject subject;
        subject.name = name;
        subject.center = centre;
        subject.radius = radius;
        subject.draw = [&t](const libtrace::Camera& cam, int, const libpreview::RenderOptions&) { return t.draw(cam, false); };
        libpreview::VerifyOptions vo;
        vo.rig.width = vo.rig.height = kPicture;
        vo.references = &far_refs;
        auto verify = [&](const std::vector<libbake::ViewDirection>& views) {
            vo.views = views;
            return libpreview::verifySubject(subject, frames, vo).views;
        };
        std::vector<GroupFigures>& out = run.figures[t.name];
        out.push_back(summarise("default", verify(defaults)));
        const std::vector<libbake::ViewMetrics> d = verify(dense);
        out.push_back(summarise("dense", d));
        std::vector<libbake::ViewMetrics> p, h;
        for (const libbake::ViewMetrics& m : d) {
            if (std::abs(m.view.elevation_deg) >= 60.0) p.push_back(m);
            if (std::abs(m.view.elevation_deg) <= 10.0) h.push_back(m);
        }
        out.push_back(summarise("poles", p));
        out.push_back(summarise("horizon", h));
        vo.rig.distance = 1.5;
        vo.references = &close_refs;
        out.push_back(summarise("close", verify(defaults)));
        // Far: each view at its own distance about 10 R (farDistance), so that no one distance lines every
        // view's edges up with the pixel grid.
        vo.references = &far10_refs;
        std::vector<libbake::ViewMetrics> f;
        for (size_t k = 0; k < defaults.size(); ++k) {
            vo.rig.distance = farDistance(k);
            const std::vector<libbake::ViewMetrics> one = verify({defaults[k]});
            f.insert(f.end(), one.begin(), one.end());
        }
        out.push_back(summarise("far", f));
        // The ground plane, from the cached references of the default views.
        std::vector<double> g;
        libpreview::CameraRig rig;
        rig.width = rig.height = kPicture;
        for (const libbake::ViewDirection& v : above) {
            const libtrace::Camera cam = rig.camera(v, centre, radius);
            const libtrace::GBuffer& ref = far_refs.frames.at({0, v.name});
            g.push_back(groundIou(ref, t.draw(cam, false).frame, cam, centre.y));
        }
        run.ground[t.name] = stats(g, true);
        std::fprintf(stderr, "  %s / %s: %.1f ms, %llu bytes, dense IoU %.4f (worst 5%% %.4f)\n", name.c_str(),
                     t.name.c_str(), t.frame_ms, (unsigned long long)t.bytes, out[1].iou.mean, out[1].iou.worst);
    }
}

// Ours drawn with `o` and octahedral drawn with the default options: one instance, as Draw (colour_only per call).
Draw oursDraw(libpreview::ImpostorRenderer& r, libpreview::RenderOptions o) {
    return [&r, o](const libtrace::Camera& cam, bool colour_only) {
        libpreview::RenderOptions oc = o;
        oc.colour_only = colour_only;
        return r.render(cam, {libpreview::Instance{}}, oc);
    };
}
Draw octaDraw(octahedral::Renderer& r) {
    return [&r](const libtrace::Camera& cam, bool colour_only) {
        libpreview::RenderOptions oc;
        oc.colour_only = colour_only;
        return r.render(cam, {libpreview::Instance{}}, oc);
    };
}

// The frame-time camera: one instance filling 1024 x 768 at 2.6 R, view 30, 20.
libtrace::Camera timingCamera(const glm::dvec3& centre, double radius) {
    libtrace::Camera timing = libtrace::Camera::orbit(centre, 30.0, 20.0, 2.6 * radius);
    timing.width = 1024;
    timing.height = 768;
    return timing;
}

// The marches "ours = time" and --at-octahedral-time choose from, the exact one first.
struct MarchChoice {
    const char* label;
    libpreview::March march;
    int linear, binary;
};
constexpr MarchChoice kMarches[] = {{"hierarchical", libpreview::March::Hierarchical, 16, 8},
                                    {"linear 10+8", libpreview::March::Linear, 10, 8},
                                    {"linear 6+4", libpreview::March::Linear, 6, 4},
                                    {"linear 4+2", libpreview::March::Linear, 4, 2}};
libpreview::RenderOptions withMarch(libpreview::RenderOptions o, const MarchChoice& m) {
    o.march = m.march;
    o.linear_steps = m.linear;
    o.binary_steps = m.binary;
    return o;
}

// A setting as the tables name it: "RES^2, N axes, MARCH".
std::string settingsLabel(int resolution, int axes, const std::string& march) {
    return std::to_string(resolution) + "^2, " + std::to_string(axes) + (axes == 1 ? " axis, " : " axes, ") + march;
}

// The march of kMarches whose frame time on `r` is nearest `target_ms` ("ours = time"): its options; `label`
// names it.
libpreview::RenderOptions nearestMarch(libpreview::ImpostorRenderer& r, const libpreview::RenderOptions& o,
                                       double target_ms, const libtrace::Camera& timing, std::string& label) {
    libpreview::RenderOptions nearest = o;
    double best = 1e300;
    for (const MarchChoice& m : kMarches) {
        const libpreview::RenderOptions om = withMarch(o, m);
        const double ms = medianMs(oursDraw(r, om), timing);
        if (std::abs(ms - target_ms) < best) best = std::abs(ms - target_ms), nearest = om, label = m.label;
    }
    return nearest;
}

// Ours block-compressed (`encoding`) at the largest resolution within `gpu_bytes`, written to `dir`, with its
// default filter.
struct BlockBake {
    libbake::BakeSettings settings;
    std::unique_ptr<libpreview::ImpostorRenderer> renderer;
    libpreview::RenderOptions options;
    int axes = 0;
};
BlockBake blockBakeWithin(const libbake::LoadedMesh& mesh, const libbake::Sphere* sphere, const libbake::SourceInfo& src,
                          const std::string& dir, uint64_t gpu_bytes, libbake::TextureEncoding encoding) {
    BlockBake b;
    b.settings.resolution = blockResolutionWithin(mesh, sphere, src, dir, gpu_bytes, encoding);
    b.renderer = std::make_unique<libpreview::ImpostorRenderer>(dir);
    b.axes = int(b.renderer->atlas().bakes.size());
    b.options.filter = libpreview::defaultFilter(libtrace::ShadingMode::Opaque, b.axes);
    return b;
}

// Folders removed when the scope ends, however it ends.
struct TempDirs {
    std::vector<std::string> dirs;
    ~TempDirs() {
        std::error_code ec;
        for (const std::string& d : dirs) fs::remove_all(d, ec);
    }
};

ModelRun runModel(const std::string& name, const libbake::LoadedMesh& mesh, const libbake::Sphere* sphere,
                  const std::string& sheet_dir, bool frame_times_only) {
    ModelRun run;
    run.name = name;
    const auto clock0 = std::chrono::steady_clock::now();
    // Ours at the default bake; the sphere every technique shares is its bounding sphere.
    const std::string tmp = (fs::temp_directory_path() / ("impostor-octa-" + std::to_string(getpid()))).string();
    const TempDirs temps{{tmp + "-default", tmp + "-bytes", tmp + "-gpu", tmp + "-astc"}};
    libbake::SourceInfo src;
    src.path = name;
    src.format = "bench";
    libbake::BakeSettings s_def;
    const libbake::BakeResult def = bakeOurs(mesh, libbake::BakeSettings{}.resolution, sphere, s_def);
    const uint64_t def_bytes = libbake::textureBytes(def, s_def);
    libbake::writeAtlas(tmp + "-default", def, s_def, src);
    libpreview::ImpostorRenderer r_def(tmp + "-default");
    const glm::dvec3 centre = r_def.center();
    const double radius = r_def.radius();
    octahedral::Settings os;
    const octahedral::Atlas full = octahedral::bake(mesh.mesh, centre, radius, os);
    os.layout = octahedral::Layout::Hemi;
    const octahedral::Atlas hemi = octahedral::bake(mesh.mesh, centre, radius, os);
    const uint64_t octa_bytes = full.bytes();
    libbake::BakeSettings s_eq;
    const libbake::BakeResult eq = bakeAtBytes(mesh, sphere, octa_bytes, s_eq);
    const uint64_t eq_bytes = libbake::textureBytes(eq, s_eq);
    libbake::writeAtlas(tmp + "-bytes", eq, s_eq, src);
    libpreview::ImpostorRenderer r_eq(tmp + "-bytes");
    // Block-compressed, at equal GPU memory (issue 23): the octahedral atlas in BC3, and ours with --textures bc.
    const octahedral::Atlas full_bc = octahedral::blockCompressed(full);
    const BlockBake bc = blockBakeWithin(mesh, sphere, src, tmp + "-gpu", full_bc.gpuBytes(), libbake::TextureEncoding::Bc);
    // The same with --textures astc (what a mobile GPU samples: albedo a byte a texel, where BC1 takes half).
    const BlockBake astc =
        blockBakeWithin(mesh, sphere, src, tmp + "-astc", full_bc.gpuBytes(), libbake::TextureEncoding::Astc);
    const int def_axes = int(r_def.atlas().bakes.size()), eq_axes = int(r_eq.atlas().bakes.size());
    octahedral::Renderer r_full(full), r_hemi(hemi), r_full_bc(full_bc);
    libpreview::RenderOptions o_def, o_eq;
    o_def.filter = libpreview::defaultFilter(libtrace::ShadingMode::Opaque, def_axes);
    o_eq.filter = libpreview::defaultFilter(libtrace::ShadingMode::Opaque, eq_axes);
    const auto ours = oursDraw;
    const auto octa = octaDraw;
    const libtrace::Camera timing = timingCamera(centre, radius);
    const double octa_ms = medianMs(octa(r_full), timing);
    std::string time_label;
    const libpreview::RenderOptions o_time = nearestMarch(r_eq, o_eq, octa_ms, timing, time_label);
    auto res_label = [](const libbake::BakeSettings& s, int axes, const std::string& march) {
        return settingsLabel(s.resolution, axes, march);
    };
    run.techniques = {
        {"ours, default", def_bytes, res_label(s_def, def_axes, "hierarchical"), ours(r_def, o_def)},
        {"ours = bytes", eq_bytes, res_label(s_eq, eq_axes, "hierarchical"), ours(r_eq, o_eq)},
        {"ours = time", eq_bytes, res_label(s_eq, eq_axes, time_label), ours(r_eq, o_time)},
        {"octahedral full", octa_bytes, "16 x 16 frames, 2048^2", octa(r_full)},
        {"octahedral hemi", hemi.bytes(), "16 x 16 frames, 2048^2", octa(r_hemi)},
        {"ours bc = GPU bytes", manifestBytes(*bc.renderer, "texture"),
         res_label(bc.settings, bc.axes, "hierarchical, --textures bc"), ours(*bc.renderer, bc.options)},
        {"octahedral full BC3", full_bc.gpuBytes(), "16 x 16 frames, 2048^2, BC3", octa(r_full_bc)},
        {"ours astc = GPU bytes", manifestBytes(*astc.renderer, "texture"),
         res_label(astc.settings, astc.axes, "hierarchical, --textures astc"), ours(*astc.renderer, astc.options)}};
    // GPU memory as uploaded, in the techniques' order above.
    const uint64_t gpu[] = {manifestBytes(r_def, "gpu"), manifestBytes(r_eq, "gpu"), manifestBytes(r_eq, "gpu"),
                            full.gpuBytes(), hemi.gpuBytes(), manifestBytes(*bc.renderer, "gpu"), full_bc.gpuBytes(),
                            manifestBytes(*astc.renderer, "gpu")};
    static_assert(std::size(gpu) == 8);
    for (size_t k = 0; k < run.techniques.size(); ++k) run.techniques[k].gpu = gpu[k];
    for (Technique& t : run.techniques) t.frame_ms = medianMs(t.draw, timing);
    if (frame_times_only) {
        libpreview::ImpostorRenderer r_dense(tmp + "-default", libpreview::LayerStorage::Dense);
        run.dense_layers_ms = medianMs(ours(r_dense, o_def), timing);
        run.ours_all_targets_ms = medianMs(run.techniques[0].draw, timing, false);
        run.octa_all_targets_ms = medianMs(run.techniques[3].draw, timing, false);
        return run;
    }

    const libbake::FrameSet frames = libbake::staticFrames(mesh);
    verifyGroups(run, frames, centre, radius);
    if (!sheet_dir.empty()) {
        fs::create_directories(sheet_dir);
        std::string file = name;
        for (char& c : file)
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        writeSheet(sheet_dir + "/octahedral_" + file + ".png", frames, run.techniques, centre, radius);
        writeGround(sheet_dir + "/ground_" + file + ".png", frames, run.techniques, centre, radius);
    }
    std::fprintf(stderr, "%s done in %.0f s\n", name.c_str(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count());
    return run;
}

// --at-octahedral-time (issue 22: "some setting of ours at or below octahedral's frame time beats it on dense
// IoU, depth p95 and normal error for every model"): small bakes and cheap marches, each timed as the other
// frame times are, against octahedral full's time measured in the same run; those at or below it verified
// on the dense group, most promising first, until one beats octahedral full on all three figures.
struct TimeMatch {
    std::string name, octa_settings = "16 x 16 frames, 2048^2", settings;  // settings: the one reported
    double octa_ms = 0.0, ms = 0.0;
    GroupFigures octa, ours;
    int timed = 0, within = 0, verified = 0;  // settings timed, at or below octahedral's time, verified
    bool beats = false;
};

// Whether `a` is better than `b` on mean dense IoU (higher), depth p95 and normal median (lower).
bool beatsOn3(const GroupFigures& a, const GroupFigures& b) {
    return a.iou.mean > b.iou.mean && a.p95.mean < b.p95.mean && a.normal.mean < b.normal.mean;
}

// --at-octahedral-time's atlases: 256^2, 128^2 and 64^2, each with the default's axes (auto) and with one,
// written under `tmp` (removed by the caller) and loaded.
struct SmallBake {
    int res;
    bool one_axis;
    std::string dir;
    std::unique_ptr<libpreview::ImpostorRenderer> renderer;
};
std::vector<SmallBake> bakeSmall(const libbake::LoadedMesh& mesh, const libbake::Sphere* sphere, const std::string& tmp,
                                 const libbake::SourceInfo& src) {
    std::vector<SmallBake> baked;
    for (int res : {256, 128, 64})
        for (bool one : {false, true}) {
            libbake::BakeSettings s;
            s.resolution = res;
            if (sphere) s.sphere = *sphere;
            if (one) s.axes_count = 1;
            const std::string dir = tmp + "-" + std::to_string(res) + (one ? "-1" : "-auto");
            libbake::writeAtlas(dir, libbake::bake(mesh.mesh, s), s, src);
            baked.push_back({res, one, dir, std::make_unique<libpreview::ImpostorRenderer>(dir)});
        }
    return baked;
}

// Ours drawn from a small bake with march `m` and the default filter for its axes.
Draw smallDraw(const SmallBake& b, const MarchChoice& m) {
    libpreview::RenderOptions o;
    o.filter = libpreview::defaultFilter(libtrace::ShadingMode::Opaque, int(b.renderer->atlas().bakes.size()));
    return oursDraw(*b.renderer, withMarch(o, m));
}

struct Candidate {
    const SmallBake* atlas;
    const MarchChoice* march;
    double ms;
};

// Every small bake with every march timed (kMarches' order, then the bakes': most promising first), and
// octahedral's time, the median of its three medians taken before and after them, so that a slow spell of
// the machine moves both. Into tm.octa_ms and tm.timed.
std::vector<Candidate> timeCandidates(const std::vector<SmallBake>& baked, const Draw& octa, const libtrace::Camera& timing,
                                      TimeMatch& tm) {
    std::vector<Candidate> all;
    std::vector<double> octa_times{medianMs(octa, timing)};
    for (const MarchChoice& m : kMarches)
        for (const SmallBake& b : baked) {
            all.push_back({&b, &m, medianMs(smallDraw(b, m), timing)});
            ++tm.timed;
            std::fprintf(stderr, "  %s: %d^2, %s, %s: %.1f ms\n", tm.name.c_str(), b.res,
                         b.one_axis ? "1 axis" : "axes auto", m.label, all.back().ms);
        }
    octa_times.push_back(medianMs(octa, timing));
    octa_times.push_back(medianMs(octa, timing));
    std::sort(octa_times.begin(), octa_times.end());
    tm.octa_ms = octa_times[1];
    return all;
}

TimeMatch atOctahedralTime(const std::string& name, const libbake::LoadedMesh& mesh, const libbake::Sphere* sphere) {
    TimeMatch tm;
    tm.name = name;
    const auto clock0 = std::chrono::steady_clock::now();
    const std::string tmp = (fs::temp_directory_path() / ("impostor-octa-time-" + std::to_string(getpid()))).string();
    libbake::SourceInfo src;
    src.path = name;
    src.format = "bench";
    // The shared sphere: the default bake's, as runModel takes it.
    libbake::BakeSettings s_def;
    libbake::writeAtlas(tmp + "-default", bakeOurs(mesh, libbake::BakeSettings{}.resolution, sphere, s_def), s_def, src);
    glm::dvec3 centre;
    double radius;
    {
        libpreview::ImpostorRenderer r(tmp + "-default");
        centre = r.center();
        radius = r.radius();
    }
    fs::remove_all(tmp + "-default");
    const octahedral::Atlas full = octahedral::bake(mesh.mesh, centre, radius, octahedral::Settings{});
    octahedral::Renderer r_full(full);
    const Draw octa = octaDraw(r_full);
    const libbake::FrameSet frames = libbake::staticFrames(mesh);
    libpreview::ReferenceCache refs;
    auto dense = [&](const Draw& draw) {
        libpreview::VerifySubject subject;
        subject.name = name;
        subject.center = centre;
        subject.radius = radius;
        subject.draw = [&draw](const libtrace::Camera& cam, int, const libpreview::RenderOptions&) { return draw(cam, false); };
        libpreview::VerifyOptions vo;
        vo.rig.width = vo.rig.height = kPicture;
        vo.references = &refs;
        vo.views = libbake::evenViews(kDense);
        return summarise("dense", libpreview::verifySubject(subject, frames, vo).views);
    };
    tm.octa = dense(octa);
    std::vector<SmallBake> baked = bakeSmall(mesh, sphere, tmp, src);
    std::vector<Candidate> fit = timeCandidates(baked, octa, timingCamera(centre, radius), tm);
    fit.erase(std::remove_if(fit.begin(), fit.end(), [&](const Candidate& c) { return c.ms > tm.octa_ms; }), fit.end());
    tm.within = int(fit.size());
    // Verified in order until one beats octahedral full; reported: that one, else the best IoU verified.
    constexpr int kMaxVerified = 5;
    for (const Candidate& c : fit) {
        if (tm.verified == kMaxVerified) break;
        const GroupFigures g = dense(smallDraw(*c.atlas, *c.march));
        ++tm.verified;
        const bool beats = beatsOn3(g, tm.octa);
        if (tm.verified == 1 || beats || g.iou.mean > tm.ours.iou.mean) {
            tm.ours = g;
            tm.ms = c.ms;
            tm.settings = settingsLabel(c.atlas->res, int(c.atlas->renderer->atlas().bakes.size()), c.march->label);
        }
        if (beats) {
            tm.beats = true;
            break;
        }
    }
    for (SmallBake& b : baked) {
        b.renderer.reset();
        fs::remove_all(b.dir);
    }
    std::fprintf(stderr, "%s: octahedral %.1f ms; %d of %d settings within it, %d verified: %s (%s) in %.0f s\n", name.c_str(),
                 tm.octa_ms, tm.within, tm.timed, tm.verified, tm.settings.empty() ? "none" : tm.settings.c_str(),
                 tm.beats ? "beats it" : "does not beat it",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count());
    return tm;
}

void printTimeMatch(const TimeMatch& t, bool first) {
    if (first)
        std::printf("\n| model | octahedral full ms | ours: setting | ours ms | settings within / timed | IoU dense ours / octahedral | "
                    "depth p95 (R) ours / octahedral | normal° ours / octahedral | beats on all three |\n"
                    "|---|---:|---|---:|---:|---|---|---|---|\n");
    if (t.settings.empty()) {
        std::printf("| %s | %.1f | none within its time | | 0 / %d | | | | no |\n", t.name.c_str(), t.octa_ms, t.timed);
    } else {
        std::printf("| %s | %.1f | %s | %.1f | %d / %d | %.3f / %.3f | %.4f / %.4f | %.2f / %.2f | %s |\n", t.name.c_str(),
                    t.octa_ms, t.settings.c_str(), t.ms, t.within, t.timed, t.ours.iou.mean, t.octa.iou.mean, t.ours.p95.mean,
                    t.octa.p95.mean, t.ours.normal.mean, t.octa.normal.mean, t.beats ? "yes" : "no");
    }
    std::fflush(stdout);
}

void printCsvHeader(std::FILE* f) {
    std::fprintf(f, "model,technique,settings,texture_bytes,frame_ms,group,views,iou_mean,iou_worst5,depth_p95_mean,"
                    "depth_p95_worst5,normal_deg_mean,normal_deg_worst5,albedo_db_mean,albedo_db_worst5,gpu_bytes\n");
}

void printCsv(std::FILE* f, const ModelRun& run) {
    for (const Technique& t : run.techniques) {
        for (const GroupFigures& g : run.figures.at(t.name))
            std::fprintf(f, "\"%s\",\"%s\",\"%s\",%llu,%.2f,%s,%zu,%.4f,%.4f,%.5f,%.5f,%.2f,%.2f,%.1f,%.1f,%llu\n", run.name.c_str(),
                         t.name.c_str(), t.settings.c_str(), (unsigned long long)t.bytes, t.frame_ms, g.group.c_str(),
                         g.views, g.iou.mean, g.iou.worst, g.p95.mean, g.p95.worst, g.normal.mean, g.normal.worst,
                         g.albedo.mean, g.albedo.worst, (unsigned long long)t.gpu);
        const Stats& gr = run.ground.at(t.name);
        std::fprintf(f, "\"%s\",\"%s\",\"%s\",%llu,%.2f,ground,0,%.4f,%.4f,,,,,,,%llu\n", run.name.c_str(), t.name.c_str(),
                     t.settings.c_str(), (unsigned long long)t.bytes, t.frame_ms, gr.mean, gr.worst, (unsigned long long)t.gpu);
    }
}

// One Markdown row per technique: bytes, frame time, then per group "mean / worst 5 %" of IoU and normal
// error (dense), depth p95 and albedo (dense), IoU (poles, horizon, close), ground IoU.
void printMarkdown(const ModelRun& run) {
    std::printf("\n**%s**\n\n", run.name.c_str());
    std::printf("| atlas | settings | MiB | GPU MiB | ms | IoU dense | depth p95 dense | normal° dense | albedo dB dense | "
                "IoU poles | normal° poles | IoU horizon | IoU close 1.5 R | normal° close | IoU far 9.5–10.5 R | ground IoU |\n");
    std::printf("|---|---|---:|---:|---:|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Technique& t : run.techniques) {
        const std::vector<GroupFigures>& g = run.figures.at(t.name);
        const Stats& gr = run.ground.at(t.name);
        std::printf("| %s | %s | %.1f | %.1f | %.0f | %.3f / %.3f | %.4f / %.4f | %.1f / %.1f | %.1f / %.1f | %.3f / %.3f | "
                    "%.1f / %.1f | %.3f / %.3f | %.3f / %.3f | %.1f / %.1f | %.3f / %.3f | %.3f / %.3f |\n",
                    t.name.c_str(), t.settings.c_str(), double(t.bytes) / 1048576.0, double(t.gpu) / 1048576.0, t.frame_ms, g[1].iou.mean,
                    g[1].iou.worst, g[1].p95.mean, g[1].p95.worst, g[1].normal.mean, g[1].normal.worst,
                    g[1].albedo.mean, g[1].albedo.worst, g[2].iou.mean, g[2].iou.worst, g[2].normal.mean,
                    g[2].normal.worst, g[3].iou.mean, g[3].iou.worst, g[4].iou.mean, g[4].iou.worst,
                    g[4].normal.mean, g[4].normal.worst, g[5].iou.mean, g[5].iou.worst, gr.mean, gr.worst);
    }
    std::fflush(stdout);
}

}  // namespace

// --frame-times: one row per model as it is measured (a run cut short keeps its rows), the techniques'
// frame times and ours against octahedral full; the means over the models after the last.
// ours at the default against octahedral full: the ratio the target is stated in (run.techniques'
// order, set in runModel).
double oursOverOctahedral(const ModelRun& run) { return run.techniques[0].frame_ms / run.techniques[3].frame_ms; }

void printFrameTimeRow(const ModelRun& run, bool first) {
    if (first) {
        std::printf("\n| model |");
        for (const Technique& t : run.techniques) std::printf(" %s ms |", t.name.c_str());
        std::printf(" ours, default / octahedral full | ours, default, dense layers ms | sparse / dense layers | "
                    "ours, all targets ms | octahedral full, all targets ms | ours / octahedral, all targets |\n|---|");
        for (size_t k = 0; k <= run.techniques.size() + 5; ++k) std::printf("---:|");
        std::printf("\n");
    }
    std::printf("| %s |", run.name.c_str());
    for (const Technique& t : run.techniques) std::printf(" %.2f |", t.frame_ms);
    std::printf(" %.1f | %.2f | %.2f | %.2f | %.2f | %.1f |\n", oursOverOctahedral(run), run.dense_layers_ms,
                run.techniques[0].frame_ms / run.dense_layers_ms, run.ours_all_targets_ms, run.octa_all_targets_ms,
                run.ours_all_targets_ms / run.octa_all_targets_ms);
    std::fflush(stdout);
}

void printFrameTimeMeans(const std::vector<ModelRun>& runs) {
    if (runs.empty()) return;
    std::vector<double> mean(runs[0].techniques.size(), 0.0);
    double ratio = 0.0, dense = 0.0, sparse_over_dense = 0.0, ours_all = 0.0, octa_all = 0.0, ratio_all = 0.0;
    for (const ModelRun& run : runs) {
        for (size_t k = 0; k < run.techniques.size(); ++k) mean[k] += run.techniques[k].frame_ms / double(runs.size());
        ratio += oursOverOctahedral(run) / double(runs.size());
        dense += run.dense_layers_ms / double(runs.size());
        sparse_over_dense += run.techniques[0].frame_ms / run.dense_layers_ms / double(runs.size());
        ours_all += run.ours_all_targets_ms / double(runs.size());
        octa_all += run.octa_all_targets_ms / double(runs.size());
        ratio_all += run.ours_all_targets_ms / run.octa_all_targets_ms / double(runs.size());
    }
    std::printf("| **mean over %zu** |", runs.size());
    for (double m : mean) std::printf(" %.2f |", m);
    std::printf(" %.1f | %.2f | %.2f | %.2f | %.2f | %.1f |\n", ratio, dense, sparse_over_dense, ours_all, octa_all,
                ratio_all);
    std::fflush(stdout);
}

int main(int argc, char** argv) {
    std::string csv_path, sheet_dir;
    std::vector<std::string> meshes;
    bool frame_times = false, at_time = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--frame-times") frame_times = true;
        else if (a == "--at-octahedral-time") at_time = true;
        else if (a == "--csv" && i + 1 < argc) csv_path = argv[++i];
        else if (a == "--sheet" && i + 1 < argc) sheet_dir = argv[++i];
        else meshes.push_back(a);
    }
    const bool defaults = meshes.empty();
    if (defaults) meshes = sharedModelPaths();
    libpreview::GlContext gl(16, 16);
    std::fprintf(stderr, "bench_octahedral: %s\n", gl.renderer().c_str());
    std::vector<ModelRun> timed;
    std::FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "w");
    if (csv) printCsvHeader(csv);
    int matched = 0, beaten = 0;
    auto one = [&](const std::string& name, const libbake::LoadedMesh& mesh, const libbake::Sphere* sphere) {
        if (at_time) {
            const TimeMatch t = atOctahedralTime(name, mesh, sphere);
            printTimeMatch(t, matched == 0);
            ++matched;
            beaten += t.beats ? 1 : 0;
            return;
        }
        ModelRun run = runModel(name, mesh, sphere, sheet_dir, frame_times);
        if (frame_times) {
            printFrameTimeRow(run, timed.empty());
            timed.push_back(std::move(run));
            return;
        }
        printMarkdown(run);
        if (csv) {
            printCsv(csv, run);
            std::fflush(csv);
        }
    };
    for (const std::string& path : meshes) {
        if (!fs::exists(path)) {
            std::fprintf(stderr, "skipped (not found): %s\n", path.c_str());
            continue;
        }
        one(fs::path(path).filename().string(), libbake::loadMesh(path), nullptr);
    }
    if (defaults) {
        libbake::Sphere unit;
        unit.radius = 1.0;
        libbake::LoadedMesh shape;
        shape.mesh = analytic::colouredCube(glm::dvec3(0.0), 0.55, 8);
        one("coloured cube (generated)", shape, &unit);
        shape.mesh = analytic::thinParts(2.0 / (1.0 - 4.0 / 256.0) / 256.0);
        one("thin parts (generated)", shape, &unit);
        shape.mesh = analytic::torus(glm::dvec3(0.0), 0.65, 0.25, 96, 48);
        one("torus (generated)", shape, &unit);
    }
    printFrameTimeMeans(timed);
    if (at_time) std::printf("\nAt or below octahedral full's frame time, some setting of ours beats it on all three on %d of %d models.\n", beaten, matched);
    if (csv) std::fclose(csv);
    return 0;
}
