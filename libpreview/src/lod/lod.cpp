#include "libpreview/lod.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "libbake/atlas.h"
#include "libbake/atomic_write.h"
#include "libbake/bake_job.h"
#include "libbake/error.h"
#include "libbake/frames.h"
#include "libbake/gltf_writer.h"
#include "libbake/load_mesh.h"
#include "libbake/system.h"
#include "libbake/volume.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/mesh_renderer.h"
#include "libpreview/verify_atlas.h"
#include "lod_plot.h"

namespace libpreview {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One candidate level: the mesh, a decimated mesh, or the impostor.
struct Candidate {
    std::string kind;  // "mesh", "decimated", "impostor"
    std::string file;  // relative to the output folder (the mesh: the input path as given)
    double ratio = 1.0;
    libtrace::Mesh mesh;  // meshes: as read back from their file
    uint64_t triangles = 0, gpu_bytes = 0;
    std::string note;  // the decimater's, when it skipped something
    json figures = json::object(), frame_ms = json::object(), crowd_ms = json::object();
    std::vector<char> meets;  // per screen size
};

// What a mesh takes on the GPU as a renderer uploads it: its vertex attributes as floats, 32-bit indices,
// and RGBA8 textures with a full mip chain (4/3).
uint64_t meshGpuBytes(const libtrace::Mesh& m) {
    const uint64_t per_vertex = 12 + (m.normals.empty() ? 0 : 12) + (m.uv0.empty() ? 0 : 8) + (m.uv1.empty() ? 0 : 8) +
                                (m.colors.empty() ? 0 : 16);
    uint64_t bytes = per_vertex * m.positions.size() + 12 * m.triangles.size();
    for (const libtrace::Texture& t : m.textures) bytes += uint64_t(t.width) * uint64_t(t.height) * 4 * 4 / 3;
    return bytes;
}

bool meetsTarget(const libbake::WorstCase& w, const libbake::BudgetTarget& t, int size) {
    const double iou = t.iou ? *t.iou : libbake::defaultBudgetIou(size);
    return w.iou_min >= iou && w.depth_error_p95_max <= t.depth_p95 && w.normal_error_median_deg_max <= t.normal_deg &&
           (!t.albedo_psnr || w.albedo_psnr_min >= *t.albedo_psnr);
}

// The median of `draws` draws, in milliseconds.
template <typename Draw>
double medianMs(const Draw& draw, int draws) {
    std::vector<double> ms;
    for (int k = 0; k < draws; ++k) ms.push_back(1000.0 * draw().seconds);
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

// The crowd at a screen size: as many instances as fit a kCrowdFrame^2 picture on scatterInstances' grid
// (spacing 1.2 diameters, each turned at random, scale 0.7 to 1.3, seed 7), seen from above orthographically
// so a unit-scale instance's bounding sphere spans `size` pixels; one instance, unturned, when only one fits.
constexpr int kCrowdFrame = 512;
struct Crowd {
    libtrace::Camera camera;
    std::vector<Instance> instances;
};

Crowd crowdAt(int size, const libbake::Sphere& s) {
    const int side = std::max(1, int(double(kCrowdFrame) / (0.5 * kScatterSpacing * size)));
    Crowd c;
    double extent = 0.0;
    c.instances = scatterInstances(side * side, 7, s.center, s.radius, extent);
    const glm::dvec3 at = side == 1 ? s.center : glm::dvec3(0.0);  // a lone instance stays where the mesh is
    const double d = 4.0 * (extent + s.radius);
    c.camera.eye = at + glm::dvec3(0.0, d, 0.0);
    c.camera.target = at;
    c.camera.up = glm::dvec3(0.0, 0.0, -1.0);
    c.camera.ortho = true;
    c.camera.ortho_height = 2.0 * s.radius * double(kCrowdFrame) / double(size);
    c.camera.width = c.camera.height = kCrowdFrame;
    c.camera.near_plane = d - 2.0 * (extent + s.radius);
    c.camera.far_plane = d + 2.0 * (extent + s.radius);
    return c;
}

// Three draws of a crowd, one where it holds more than 20 M triangles (a big mesh drawn hundreds of times).
int crowdDraws(const Crowd& c, uint64_t triangles) { return triangles * c.instances.size() > 20000000 ? 1 : 3; }

// A request's own values are wrong, not its mesh: the errors name the value (and no file).
void checkRequest(const LodRequest& q) {
    if (q.screen_sizes.empty()) throw libbake::Error(libbake::ErrorCode::Usage, "", "no screen sizes given");
    for (int s : q.screen_sizes)
        if (s < libbake::kMinScreenSize || s > libbake::kMaxScreenSize)
            throw libbake::Error(libbake::ErrorCode::Usage, "",
                                 "screen size " + std::to_string(s) + " is not " + std::to_string(libbake::kMinScreenSize) +
                                     " to " + std::to_string(libbake::kMaxScreenSize) + " pixels");
    for (double r : q.ratios)
        if (!(r > 0.0 && r < 1.0)) {
            char text[32];
            std::snprintf(text, sizeof text, "%g", r);
            throw libbake::Error(libbake::ErrorCode::Usage, "", std::string("ratio ") + text + " is not above 0 and below 1");
        }
    if (q.impostor_resolution < 16 || q.impostor_resolution > 4096)
        throw libbake::Error(libbake::ErrorCode::Usage, "",
                             "impostor resolution " + std::to_string(q.impostor_resolution) + " is not 16 to 4096");
}

// The decimated candidates, each written as a .glb into `dir` and read back; levels that do not remove
// triangles beyond the previous one are left out.
void addDecimated(const LodRequest& q, const libtrace::Mesh& source, const fs::path& dir, std::vector<Candidate>& out) {
    std::vector<double> ratios = q.ratios;
    std::sort(ratios.rbegin(), ratios.rend());
    uint64_t previous = source.triangles.size();
    for (double ratio : ratios) {
        libbake::DecimateOptions o = q.decimate;
        o.target_ratio = ratio;
        libbake::DecimateResult d = libbake::decimate(source, o);
        if (d.triangles >= previous) continue;
        previous = d.triangles;
        Candidate c;
        c.kind = "decimated";
        c.ratio = ratio;
        c.file = "lod_" + std::to_string(out.size()) + ".glb";
        libbake::writeGlb(d.mesh, (dir / c.file).string(), std::string("impostor lod ") + libbake::version());
        c.mesh = libbake::loadMesh((dir / c.file).string()).mesh;  // what a reader gets
        c.triangles = c.mesh.triangles.size();
        c.gpu_bytes = meshGpuBytes(c.mesh);
        c.note = d.note;
        out.push_back(std::move(c));
    }
}

Candidate bakeImpostor(const LodRequest& q, const fs::path& dir) {
    libbake::BakeJob job;
    job.input = q.input;
    job.output = (dir / "impostor").string();
    job.settings.resolution = q.impostor_resolution;
    const libbake::BakeOutcome out = libbake::bakeToAtlas(job);
    Candidate c;
    c.kind = "impostor";
    c.file = "impostor";
    c.triangles = 2;
    c.gpu_bytes = out.manifest["bytes"]["gpu"].get<uint64_t>();
    return c;
}

// Every candidate verified and timed at every size; the reference pictures shared between candidates.
void measure(const LodRequest& q, const libtrace::Mesh& source, const fs::path& dir, std::vector<Candidate>& cands) {
    libbake::LoadedMesh lm;
    lm.mesh = source;
    const libbake::FrameSet frames = libbake::staticFrames(std::move(lm));
    ImpostorRenderer impostor((dir / "impostor").string());
    const libbake::Sphere sphere{impostor.atlas().center, impostor.atlas().radius};
    const size_t steps = q.screen_sizes.size() * cands.size();
    size_t step = 0;
    for (int size : q.screen_sizes) {
        const Crowd crowd = crowdAt(size, sphere);
        VerifyOptions vo;
        if (q.views > 0) vo.views = libbake::evenViews(q.views);
        vo.rig.width = vo.rig.height = size;
        // The impostor as verify and preview draw it by default (--filter auto).
        vo.render.filter = defaultFilter(libtrace::ShadingMode::Opaque, int(impostor.atlas().bakes.size()));
        const RenderOptions& ro = vo.render;
        ReferenceCache cache;
        vo.references = &cache;
        const std::string key = std::to_string(size);
        for (Candidate& c : cands) {
            if (q.progress && !q.progress(c.kind + " " + c.file + " at " + key + " px", double(step++) / double(steps)))
                throw libbake::Error(libbake::ErrorCode::Cancelled, q.input, "cancelled");
            const libbake::WorstCase w = c.kind == "impostor" ? libbake::worstCase(verifyAtlas(impostor, frames, vo).views)
                                         : c.kind == "mesh"   ? libbake::WorstCase{}
                                                              : libbake::worstCase(verifyMeshes(source, c.mesh, c.file, vo).views);
            const bool ok = meetsTarget(w, q.target, size);
            c.meets.push_back(ok);
            c.figures[key] = {{"iou_min", w.iou_min}, {"depth_error_p95_max", w.depth_error_p95_max},
                              {"normal_error_median_deg_max", w.normal_error_median_deg_max},
                              {"albedo_psnr_min", w.albedo_psnr_min}, {"meets_target", ok}};
            // One instance filling `size` pixels, seen from the first default corner view; then the crowd.
            const libtrace::Camera one = vo.rig.camera({"corner", 45.0, 35.26}, sphere.center, sphere.radius);
            if (c.kind == "impostor") {
                c.frame_ms[key] = medianMs([&] { return impostor.render(one, {Instance{}}, ro); }, 3);
                c.crowd_ms[key] = medianMs([&] { return impostor.render(crowd.camera, crowd.instances, ro); }, 3);
            } else {
                MeshRenderer mr(c.mesh, sphere.center);
                c.frame_ms[key] = medianMs([&] { return mr.render(one, {Instance{}}, ro); }, 3);
                c.crowd_ms[key] = medianMs([&] { return mr.render(crowd.camera, crowd.instances, ro); },
                                           crowdDraws(crowd, c.triangles));
            }
        }
    }
}

json candidateJson(const Candidate& c) {
    json j = {{"kind", c.kind}, {"file", c.file}, {"triangles", c.triangles}, {"gpu_bytes", c.gpu_bytes},
              {"figures", c.figures}, {"frame_ms", c.frame_ms}, {"crowd_ms", c.crowd_ms}};
    if (c.kind == "decimated") j["ratio"] = c.ratio;
    if (!c.note.empty()) j["note"] = c.note;
    return j;
}

// The levels: at each size (largest first) the cheapest candidate that meets the target -- by triangles
// (candidates are ordered so: the impostor's quad, the decimated meshes, the mesh) or by the frame time
// measured there; the mesh always meets it. A level is drawn at and below its `screen_size` (the largest
// size it was chosen at) down to the next level's; the mesh, level 0, above the first threshold.
json levelsJson(const std::vector<int>& sizes, const std::vector<Candidate>& cands, LodCost cost, json& choice) {
    json levels = json::array();
    json mesh = candidateJson(cands.back());
    mesh["screen_size"] = libbake::kMaxScreenSize;
    mesh["fade_band"] = 0;
    levels.push_back(mesh);
    int last = int(cands.size()) - 1;
    for (size_t s = 0; s < sizes.size(); ++s) {
        const std::string key = std::to_string(sizes[s]);
        std::vector<int> order(cands.size());
        for (size_t k = 0; k < cands.size(); ++k) order[k] = int(k);
        if (cost != LodCost::Triangles) {
            auto ms = [&](int k) {
                return (cost == LodCost::Crowd ? cands[size_t(k)].crowd_ms : cands[size_t(k)].frame_ms)[key].get<double>();
            };
            std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return ms(a) < ms(b); });
        }
        int pick = int(cands.size()) - 1;
        for (int k : order)
            if (cands[size_t(k)].meets[s]) {
                pick = k;
                break;
            }
        choice[key] = cands[size_t(pick)].file;
        if (pick == last) continue;
        last = pick;
        json l = candidateJson(cands[size_t(pick)]);
        l["screen_size"] = sizes[s];
        l["fade_band"] = std::max(1, int(std::lround(0.1 * sizes[s])));
        levels.push_back(l);
    }
    return levels;
}

// What crowd_ms measured at each size.
json crowdJson(const std::vector<int>& sizes) {
    json instances = json::object();
    for (int size : sizes) instances[std::to_string(size)] = crowdAt(size, {glm::dvec3(0.0), 1.0}).instances.size();
    return {{"picture", {kCrowdFrame, kCrowdFrame}},
            {"instances", instances},
            {"layout", "a grid seen from above orthographically, spacing 1.2 bounding diameters, each instance turned "
                       "at random and scaled 0.7 to 1.3 (seeded); a unit-scale instance spans screen_size pixels"}};
}

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw libbake::Error(libbake::ErrorCode::OutputFailed, path.string(), "cannot write " + path.filename().string());
}

}  // namespace

nlohmann::json buildLod(const LodRequest& q) {
    checkRequest(q);
    libbake::checkOutputFolder(q.output, "lod.json", q.input);  // never a user's file or folder replaced
    const libbake::LoadedMesh loaded = libbake::loadMesh(q.input);
    std::vector<int> sizes = q.screen_sizes;
    std::sort(sizes.rbegin(), sizes.rend());
    sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
    json report;
    libbake::writeFolderAtomically(q.output, [&](const fs::path& dir) {
        std::vector<Candidate> cands;
        cands.push_back(bakeImpostor(q, dir));
        addDecimated(q, loaded.mesh, dir, cands);
        std::sort(cands.begin() + 1, cands.end(), [](const Candidate& a, const Candidate& b) { return a.triangles < b.triangles; });
        Candidate source;
        source.kind = "mesh";
        source.file = q.input;
        source.mesh = loaded.mesh;
        source.triangles = loaded.mesh.triangles.size();
        source.gpu_bytes = meshGpuBytes(loaded.mesh);
        cands.push_back(std::move(source));
        LodRequest sorted = q;
        sorted.screen_sizes = sizes;
        measure(sorted, loaded.mesh, dir, cands);
        json choice = json::object();
        report = {{"version", 1},
                  {"generator", std::string("impostor ") + libbake::version()},
                  {"source", {{"file", q.input}, {"triangles", loaded.mesh.triangles.size()},
                              {"gpu_bytes", meshGpuBytes(loaded.mesh)}}},
                  {"target", libbake::targetJson(q.target)},
                  {"screen_sizes", sizes},
                  {"views", q.views > 0 ? q.views : int(libbake::defaultViews().size())},
                  {"rule", "at each screen size (pixels of the bounding sphere's height, as bake --screen-size and "
                           "verify --size count them) the cheapest candidate meeting the target on every view, by "
                           "`cost`: triangles (the impostor's quad, then the decimated meshes, then the mesh), "
                           "the llvmpipe frame time of one instance measured there (frame-time) or of the crowd "
                           "(crowd); level 0 is the mesh; a level "
                           "is drawn at and below its screen_size down to the next level's, cross-faded over "
                           "fade_band pixels below its threshold"},
                  {"cost", q.cost == LodCost::FrameTime ? "frame-time" : q.cost == LodCost::Crowd ? "crowd" : "triangles"},
                  {"crowd", crowdJson(sizes)},
                  {"levels", levelsJson(sizes, cands, q.cost, choice)},
                  {"choice", choice},
                  {"candidates", json::array()}};
        for (const Candidate& c : cands) report["candidates"].push_back(candidateJson(c));
        writeText(dir / "lod.json", report.dump(2) + "\n");
        writeText(dir / "lod.svg", lodPlotSvg(report));
    });
    return report;
}

}  // namespace libpreview
