// The model a rendering benchmark draws: argv[1] (default the shipped duck) baked at argv[2]^2 (default
// 512) along argv[3] axes (default auto) into a temporary atlas folder, removed at the end.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "libpreview/impostor_renderer.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/bake_options.h"
#include "libbake/load_mesh.h"

struct BenchModel {
    std::string path;
    int resolution = 512, layers = 0, axes = 1;
    libbake::LoadedMesh loaded;
    std::filesystem::path dir;

    BenchModel(int argc, char** argv, const std::string& bench) {
        path = argc > 1 ? argv[1] : std::string(IMPOSTOR_SOURCE_DIR) + "/examples/duck/Duck.glb";
        resolution = argc > 2 ? std::atoi(argv[2]) : 512;
        loaded = libbake::loadMesh(path);
        bakeInto(bench, argc > 3 ? argv[3] : "auto");
    }
    // A generated mesh, named `label`, baked at `res` along `axes` (inside `sphere` when one is given).
    BenchModel(libbake::LoadedMesh mesh, const std::string& label, int res, const std::string& axes_spec,
               const std::string& bench, const libbake::Sphere* sphere = nullptr) {
        path = label;
        resolution = res;
        loaded = std::move(mesh);
        bakeInto(bench, axes_spec, sphere);
    }
    void bakeInto(const std::string& bench, const std::string& axes_arg, const libbake::Sphere* sphere = nullptr) {
        static int count = 0;
        dir = std::filesystem::temp_directory_path() /
              ("impostor-" + bench + "-" + std::to_string(getpid()) + "-" + std::to_string(count++));
        libbake::BakeSettings s;
        s.resolution = resolution;
        libbake::parseAxes(axes_arg, s);
        if (sphere) {
            s.sphere = *sphere;
        }
        libbake::BakeResult r = libbake::bake(loaded.mesh, s);
        layers = r.stack().layers;
        axes = int(r.axes.size());
        libbake::SourceInfo src;
        src.path = path;
        src.format = "bench";
        libbake::writeAtlas(dir.string(), r, s, std::filesystem::exists(path) ? libbake::describeSource(path) : src);
    }
    ~BenchModel() {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    std::string name() const { return std::filesystem::path(path).filename().string(); }
};

// One impostor drawn after a warm-up (shader variant, caches): the median of three draws' time in ms, each
// drawn as a game draws it (RenderOptions::colour_only; since 2026-12-24), and the frame drawn once more
// with `o` as given (every target, unless `o` asks for the colour only).
inline libpreview::PreviewFrame timedRender(libpreview::ImpostorRenderer& renderer, const libtrace::Camera& cam,
                                         const libpreview::RenderOptions& o, double& ms) {
    libpreview::RenderOptions game = o;
    game.colour_only = true;
    game.count_fetches = false;
    renderer.render(cam, {libpreview::Instance{}}, game);
    std::vector<double> t;
    for (int k = 0; k < 3; ++k) t.push_back(renderer.render(cam, {libpreview::Instance{}}, game).seconds);
    std::sort(t.begin(), t.end());
    ms = t[1] * 1e3;
    return renderer.render(cam, {libpreview::Instance{}}, o);
}
