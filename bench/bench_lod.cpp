// Impostors against decimated meshes at equal error, per screen size: where in a LOD chain the impostor
// starts to pay. For each model `impostor lod` measures (libpreview::buildLod: decimated levels at 50, 25,
// 10, 3 and 1 % of the triangles, the default 256^2 impostor, verify's 28 views at each size, the default
// target), this prints per screen size the cheapest decimated mesh that meets the target and the impostor,
// each with its triangles, GPU bytes and llvmpipe frame times (one instance filling that size; the crowd:
// a 512^2 picture of instances that size). The crossover (one rule, in bench/lod_table.py, which reads
// the CSV this writes) is not decided here. Then the asteroid ring (the paper's showcase,
// N instances at 1024 x 768, a few pixels each): impostors against the decimated level chosen at 16 px,
// and against the mesh.
//
//   build/bench/bench_lod [--ring N (50000)] [--pictures DIR] [--csv FILE] [MODEL ...]
//
// --pictures DIR: each model's lod.svg copied there as MODEL.lod.svg. Default models: the shipped duck
// and asteroid, bunny_closed, bun_zipper, spot and FlightHelmet from ../shared/models, and a generated
// 100k-triangle asteroid.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <unistd.h>

#include "asteroid.h"
#include "libbake/budget_request.h"
#include "libbake/gltf_writer.h"
#include "libbake/load_mesh.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/lod.h"
#include "libpreview/mesh_renderer.h"
#include "libpreview/scene.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::vector<int> kSizes{512, 256, 128, 64, 32, 16};

// The lumpy asteroid of 4 rings^2 triangles (asteroid.h, as bench_triangles draws it), written as a .glb.
std::string asteroidFile(int rings, const fs::path& dir) {
    const std::string path = (dir / ("asteroid-" + std::to_string(4 * rings * rings) + ".glb")).string();
    libbake::writeGlb(lumpyAsteroid(rings, 7).mesh, path, "bench_lod");
    return path;
}

struct Pick {
    const json* c = nullptr;
    double crowd = 0.0;
};

// The cheapest (fewest triangles) decimated candidate meeting the target at `key`.
Pick cheapestDecimated(const json& lod, const std::string& key) {
    Pick p;
    for (const json& c : lod["candidates"])
        if (c["kind"] == "decimated" && c["figures"][key]["meets_target"].get<bool>() &&
            (!p.c || c["triangles"].get<uint64_t>() < (*p.c)["triangles"].get<uint64_t>()))
            p.c = &c;
    if (p.c) p.crowd = (*p.c)["crowd_ms"][key];
    return p;
}

const json& candidate(const json& lod, const std::string& kind) {
    for (const json& c : lod["candidates"])
        if (c["kind"] == kind) return c;
    throw std::runtime_error("no " + kind + " candidate");
}

std::string name(const std::string& path) { return fs::path(path).stem().string(); }

// One model's rows, and its candidates into the CSV.
void report(const std::string& model, const json& lod, std::FILE* csv) {
    const json& imp = candidate(lod, "impostor");
    const json& mesh = candidate(lod, "mesh");
    std::vector<std::string> rows;
    for (int size : kSizes) {
        const std::string key = std::to_string(size);
        const Pick d = cheapestDecimated(lod, key);
        const json& f = imp["figures"][key];
        const bool imp_ok = f["meets_target"];
        const double imp_crowd = imp["crowd_ms"][key], mesh_crowd = mesh["crowd_ms"][key];
        const double rival = d.c ? d.crowd : mesh_crowd;  // the cheapest mesh that meets the target
        char row[512];
        std::snprintf(row, sizeof row, "| %s | %d | %d | %s | %s | %.1f | %s | %.1f | %s%.3f | %s |", model.c_str(), size,
                      lod["crowd"]["instances"][key].get<int>(),
                      d.c ? ((*d.c)["file"].get<std::string>() + " (" + std::to_string((*d.c)["triangles"].get<uint64_t>()) +
                             ")").c_str()
                          : "none: the mesh",
                      d.c ? std::to_string((*d.c)["gpu_bytes"].get<uint64_t>() / 1024).c_str() : "",
                      rival, imp_ok ? "meets" : "fails", imp_crowd, imp_ok ? "" : "(", rival / imp_crowd,
                      lod["choice"][key].get<std::string>().c_str());
        rows.push_back(row);
        for (const json& c : lod["candidates"]) {
            if (!csv) break;
            const json& g = c["figures"][key];
            std::fprintf(csv, "%s,%d,%s,%s,%llu,%llu,%.5f,%.5f,%.3f,%d,%.2f,%.2f\n", model.c_str(), size,
                         c["kind"].get<std::string>().c_str(), name(c["file"]).c_str(),
                         (unsigned long long)c["triangles"].get<uint64_t>(), (unsigned long long)c["gpu_bytes"].get<uint64_t>(),
                         g["iou_min"].get<double>(), g["depth_error_p95_max"].get<double>(),
                         g["normal_error_median_deg_max"].get<double>(), int(g["meets_target"].get<bool>()),
                         c["frame_ms"][key].get<double>(), c["crowd_ms"][key].get<double>());
        }
    }
    for (const std::string& r : rows) std::printf("%s\n", r.c_str());
    std::printf("| %s: %llu triangles, impostor %llu KiB | | | | | | | | | |\n", model.c_str(),
                (unsigned long long)lod["source"]["triangles"].get<uint64_t>(),
                (unsigned long long)imp["gpu_bytes"].get<uint64_t>() / 1024);
    std::fflush(stdout);
}

double ringMs(const std::function<libpreview::PreviewFrame()>& draw) {
    draw();  // warm-up
    std::vector<double> t;
    for (int k = 0; k < 3; ++k) t.push_back(draw().seconds * 1e3);
    std::sort(t.begin(), t.end());
    return t[1];
}

// The ring of `n` asteroids: impostors (the lod's atlas, default render options), the decimated level it
// chose at 16 px, and the mesh.
void ring(const std::string& input, const fs::path& lod_dir, const json& lod, int n) {
    libpreview::ImpostorRenderer impostors((lod_dir / "impostor").string());
    const libbake::Atlas& a = impostors.atlas();
    double extent = 0.0;
    const std::vector<libpreview::Instance> in = libpreview::ringInstances(n, 1, a.center, a.radius, extent);
    libpreview::CameraRig rig;
    rig.width = 1024;
    rig.height = 768;
    const libtrace::Camera cam = rig.camera({"ring", 20.0, 15.0}, glm::dvec3(0.0), extent);
    libpreview::RenderOptions o;
    o.filter = libpreview::defaultFilter(libtrace::ShadingMode::Opaque, int(a.bakes.size()));
    // The meshes leave out the instances the impostors' culling leaves out (RenderOptions::instance_culling,
    // their balls inside the mesh's solid too), its time counted, as an engine culling both alike; and then
    // every instance, as before that culling.
    libpreview::PreviewFrame culling;
    impostors.drawnInstances(cam, in, o, &culling);
    std::printf("\n| the ring (%d asteroids, 1024 x 768) | triangles each | frame ms, culled alike (%zu of %zu left "
                "out) | every instance |\n|---|---|---|---|\n",
                n, culling.culled_hidden + culling.culled_off_screen, in.size());
    libpreview::RenderOptions every = o;
    every.instance_culling = false;
    std::printf("| impostors (%s) | 2 | %.0f | %.0f |\n", "the default render",
                ringMs([&] { return impostors.render(cam, in, o); }), ringMs([&] { return impostors.render(cam, in, every); }));
    // Every decimated level, with the smallest size at which it meets the target (the ring's asteroids are
    // smaller than the 16 px lod measures down to: a level failing there may still pass at 5 px).
    std::vector<std::pair<std::string, std::string>> meshes;
    for (const json& c : lod["candidates"]) {
        if (c["kind"] != "decimated") continue;
        int smallest = 0;
        for (int size : kSizes)
            if (c["figures"][std::to_string(size)]["meets_target"].get<bool>()) smallest = size;
        meshes.push_back({"decimated " + c["file"].get<std::string>() +
                              (smallest ? " (the smallest size where it meets the target: " + std::to_string(smallest) + " px)"
                                        : " (fails the target at every size)"),
                          (lod_dir / c["file"].get<std::string>()).string()});
    }
    meshes.push_back({"the mesh", input});
    for (const auto& [label, file] : meshes) {
        const libbake::LoadedMesh m = libbake::loadMesh(file);
        libpreview::MeshRenderer r(m.mesh, a.center);
        const double alike = ringMs([&] { return r.render(cam, in, o, impostors); });
        std::printf("| %s | %zu | %.0f | %.0f |\n", label.c_str(), r.triangles(), alike,
                    ringMs([&] { return r.render(cam, in, o); }));
        std::fflush(stdout);
    }
}

}  // namespace

int main(int argc, char** argv) {
    int ring_n = 50000;
    std::string pictures, csv_path;
    std::vector<std::string> models;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--ring" && i + 1 < argc) ring_n = std::atoi(argv[++i]);
        else if (a == "--pictures" && i + 1 < argc) pictures = argv[++i];
        else if (a == "--csv" && i + 1 < argc) csv_path = argv[++i];
        else models.push_back(a);
    }
    const fs::path work = fs::temp_directory_path() / ("impostor-bench-lod-" + std::to_string(getpid()));
    fs::create_directories(work);
    const std::string asteroid = std::string(IMPOSTOR_SOURCE_DIR) + "/examples/asteroids/asteroid.obj";
    if (models.empty()) {
        const std::string shared = IMPOSTOR_MODELS_DIR;
        models = {std::string(IMPOSTOR_SOURCE_DIR) + "/examples/duck/Duck.glb", asteroid, asteroidFile(158, work)};
        for (const char* m : {"bunny_closed.off", "bun_zipper.ply", "spot/spot_triangulated.obj", "FlightHelmet/FlightHelmet.gltf"})
            if (fs::exists(shared + "/" + m)) models.push_back(shared + "/" + m);
            else std::fprintf(stderr, "bench_lod: %s/%s not found: left out\n", shared.c_str(), m);
    }
    libpreview::GlContext gl(16, 16);
    std::FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "w");
    if (!csv_path.empty() && !csv) return 1;
    std::printf("renderer: %s; sizes 512 to 16 px; verify's 28 views; the default target; crowd: a 512^2 picture\n\n",
                gl.renderer().c_str());
    if (csv) std::fprintf(csv, "model,size,kind,file,triangles,gpu_bytes,iou_min,depth_p95,normal_deg,meets,frame_ms,crowd_ms\n");
    std::printf("| model | px | crowd | cheapest decimated meeting the target (triangles) | its GPU KiB | its crowd ms "
                "| impostor | impostor crowd ms | decimated / impostor | lod's choice (by crowd) |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n");
    json ring_lod;
    std::string ring_dir;
    for (size_t k = 0; k < models.size(); ++k) {
        libpreview::LodRequest q;
        q.input = models[k];
        q.output = (work / ("lod-" + std::to_string(k))).string();
        q.screen_sizes = kSizes;
        q.ratios = {0.5, 0.25, 0.1, 0.03, 0.01};
        q.cost = libpreview::LodCost::Crowd;
        try {
            const json lod = libpreview::buildLod(q);
            report(name(models[k]), lod, csv);
            if (!pictures.empty()) {
                fs::create_directories(pictures);
                fs::copy_file(fs::path(q.output) / "lod.svg", fs::path(pictures) / (name(models[k]) + ".lod.svg"),
                              fs::copy_options::overwrite_existing);
            }
            if (fs::equivalent(models[k], asteroid)) ring_lod = lod, ring_dir = q.output;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "bench_lod: %s: %s\n", models[k].c_str(), e.what());
        }
    }
    if (!ring_dir.empty() && ring_n > 0) ring(asteroid, ring_dir, ring_lod, ring_n);
    if (csv) std::fclose(csv);
    fs::remove_all(work);
    return 0;
}
