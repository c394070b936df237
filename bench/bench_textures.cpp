// Block-compressed maps against PNG (issue 23), in one run: every model's default bake written three ways
// (--textures png, bc and astc from the same bake), and per model
//   GPU MiB        bytes.gpu of each (the preview's sparse layers), the png and bc atlases' with every layer
//                  whole (--layer-storage dense), and the bc atlas's parts (gpu_maps: depth, normals with mips, albedo,
//                  pyramids, union grid) with its albedo's block format (astc's differ in albedo only: a byte
//                  a texel where BC1 takes half)
//   bake s         the bake (rays, layers, shader data), once; write s: each encoding's writeAtlas
//   load s         reading the atlas and uploading it (libpreview::ImpostorRenderer) plus one 16 x 16 picture,
//                  the median of three (the KTX2 files need no PNG decode)
//   verify         the worst view of the 28 default views at 256^2, the default render settings: IoU, depth p95
//                  (R), normal median (degrees), albedo PSNR (dB), png / bc / astc
// Usage: bench_textures [mesh ...] (default: every shared model and the generated coloured cube); Markdown on
// standard output, progress on standard error. About 15-30 s a model on 2 cores.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "analytic.h"
#include "shared_models.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/frames.h"
#include "libbake/gpu_bytes.h"
#include "libbake/load_mesh.h"
#include "libbake/system.h"
#include "libbake/verify.h"
#include "libpreview/gl_context.h"
#include "libpreview/verify_atlas.h"

namespace fs = std::filesystem;

namespace {

struct Encoded {
    nlohmann::json manifest;
    double write_s = 0.0, load_s = 0.0;
    nlohmann::json worst;  // verificationReport's summary
};

double mib(const nlohmann::json& bytes) { return double(bytes.get<uint64_t>()) / 1048576.0; }

Encoded measure(const libbake::LoadedMesh& mesh, const libbake::BakeResult& r, libbake::BakeSettings s,
                libbake::TextureEncoding encoding, const std::string& dir, const std::string& name,
                libpreview::ReferenceCache& refs) {
    Encoded e;
    s.textures = encoding;
    libbake::SourceInfo src;
    src.path = name;
    src.format = "bench";
    fs::remove_all(dir);
    auto t0 = std::chrono::steady_clock::now();
    e.manifest = libbake::writeAtlas(dir, r, s, src);
    e.write_s = libbake::secondsSince(t0);
    std::vector<double> loads;
    libtrace::Camera tiny = libtrace::Camera::orbit(glm::dvec3(0.0), 30.0, 20.0, 3.0);
    tiny.width = tiny.height = 16;
    for (int k = 0; k < 3; ++k) {
        t0 = std::chrono::steady_clock::now();
        libpreview::ImpostorRenderer renderer(dir);
        tiny = libtrace::Camera::orbit(renderer.center(), 30.0, 20.0, 3.0 * renderer.radius());
        tiny.width = tiny.height = 16;
        renderer.render(tiny, {libpreview::Instance{}}, libpreview::RenderOptions{});
        loads.push_back(libbake::secondsSince(t0));
    }
    std::sort(loads.begin(), loads.end());
    e.load_s = loads[1];
    libpreview::ImpostorRenderer renderer(dir);
    libpreview::VerifyOptions vo;
    vo.rig.width = vo.rig.height = 256;
    vo.render.filter = libpreview::defaultFilter(libtrace::ShadingMode::Opaque, int(r.axes.size()));
    vo.references = &refs;
    bool pass = true;
    e.worst = libbake::verificationReport(libpreview::verifyAtlas(renderer, libbake::staticFrames(mesh), vo).views, {},
                                          pass)["summary"];
    return e;
}

// "a / b / c", or "a, same" where all print alike.
std::string triple(const char* format, double a, double b, double c) {
    char x[64], y[64], z[64];
    std::snprintf(x, sizeof x, format, a);
    std::snprintf(y, sizeof y, format, b);
    std::snprintf(z, sizeof z, format, c);
    return std::string(x) == y && std::string(x) == z ? std::string(x) + ", same" : std::string(x) + " / " + y + " / " + z;
}

std::string albedoFormat(const nlohmann::json& m) {
    if (!m.contains("albedo") || !m["albedo"].contains("files") || m["albedo"]["files"].empty()) return "—";
    const nlohmann::json& f = m["albedo"]["files"][0];
    std::string format = f.value("format", "—");
    const std::string tail = "_BLOCK";
    if (format.size() > tail.size() && format.compare(format.size() - tail.size(), tail.size(), tail) == 0)
        format.resize(format.size() - tail.size());
    return format;
}

double summaryValue(const nlohmann::json& sum, const char* key) {
    return sum.contains(key) && sum[key].is_number() ? sum[key].get<double>() : 0.0;
}

void run(const std::string& name, const libbake::LoadedMesh& mesh, const libbake::Sphere* sphere) {
    libbake::BakeSettings s;
    if (sphere) s.sphere = *sphere;
    const auto t0 = std::chrono::steady_clock::now();
    const libbake::BakeResult r = libbake::bake(mesh.mesh, s);
    const double bake_s = libbake::secondsSince(t0);
    const std::string dir = (fs::temp_directory_path() / ("impostor-textures-" + std::to_string(getpid()))).string();
    libpreview::ReferenceCache refs;
    const Encoded png = measure(mesh, r, s, libbake::TextureEncoding::Png, dir + "-png", name, refs);
    const Encoded bc = measure(mesh, r, s, libbake::TextureEncoding::Bc, dir + "-bc", name, refs);
    const Encoded astc = measure(mesh, r, s, libbake::TextureEncoding::Astc, dir + "-astc", name, refs);
    // What the png and bc atlases took with every layer stored whole (--layer-storage dense).
    auto whole = [&](const char* t) {
        const libbake::Atlas a = libbake::readAtlas(dir + t);
        std::vector<int> layers;
        for (const libbake::AtlasAxis& ax : a.bakes) layers.push_back(ax.layers);
        return double(libbake::gpuBytes(a.width, a.height, a.resolution, a.frameCount(), layers, a.depth_format, a.has_normal,
                                        a.has_albedo, a.normal_blocks, a.albedo_blocks).total()) / 1048576.0;
    };
    const double whole_png = whole("-png"), whole_bc = whole("-bc");
    for (const char* t : {"-png", "-bc", "-astc"}) fs::remove_all(dir + t);
    const nlohmann::json& g = bc.manifest["bytes"]["gpu_maps"];
    auto part = [&g](const char* k) { return g.contains(k) ? mib(g[k]) : 0.0; };
    const bool albedo = r.has_albedo;
    auto fig = [&](const char* format, const char* key) {
        return triple(format, summaryValue(png.worst, key), summaryValue(bc.worst, key), summaryValue(astc.worst, key));
    };
    std::printf("| %s | %zu | %.1f / %.1f / %.1f | %.1f / %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %s | %.2f | %.2f / %.2f / %.2f | "
                "%.2f / %.2f / %.2f | %s | %s | %s | %s |\n",
                name.c_str(), r.axes.size(), mib(png.manifest["bytes"]["gpu"]), mib(bc.manifest["bytes"]["gpu"]),
                mib(astc.manifest["bytes"]["gpu"]), whole_png, whole_bc, part("depth"), part("normal"), part("albedo"), part("pyramid"),
                part("union_grid"), albedoFormat(bc.manifest).c_str(), bake_s, png.write_s, bc.write_s, astc.write_s,
                png.load_s, bc.load_s, astc.load_s, fig("%.4f", "iou_min").c_str(), fig("%.5f", "depth_error_p95_max").c_str(),
                fig("%.2f°", "normal_error_median_deg_max").c_str(),
                albedo ? fig("%.2f dB", "albedo_psnr_min").c_str() : "—");
    std::fflush(stdout);
    std::fprintf(stderr, "%s: %.1f / %.1f / %.1f MiB\n", name.c_str(), mib(png.manifest["bytes"]["gpu"]),
                 mib(bc.manifest["bytes"]["gpu"]), mib(astc.manifest["bytes"]["gpu"]));
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> meshes(argv + 1, argv + argc);
    const bool defaults = meshes.empty();
    if (defaults) meshes = sharedModelPaths();
    libpreview::GlContext gl(64, 64);
    std::fprintf(stderr, "bench_textures: %s\n", gl.renderer().c_str());
    std::printf("| model | axes | GPU MiB, png / bc / astc | whole layers, png / bc | bc: depth | normal (with mips) | albedo | pyramids | "
                "union grid | bc albedo format | bake s | write s, png / bc / astc | load s, png / bc / astc | "
                "IoU worst, png / bc / astc | depth p95 (R) | normal median | albedo PSNR |\n");
    std::printf("|---|---:|---|---|---:|---:|---:|---:|---:|---|---:|---|---|---|---|---|---|\n");
    for (const std::string& p : meshes) {
        if (!fs::exists(p)) {
            std::fprintf(stderr, "skipped (not found): %s\n", p.c_str());
            continue;
        }
        run(fs::path(p).filename().string(), libbake::loadMesh(p), nullptr);
    }
    if (defaults) {
        libbake::Sphere unit;
        unit.radius = 1.0;
        libbake::LoadedMesh cube;
        cube.mesh = analytic::colouredCube(glm::dvec3(0.0), 0.55, 8);
        run("coloured cube (generated)", cube, &unit);
    }
    return 0;
}
