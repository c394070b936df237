// A generated mesh baked into a temporary atlas folder for a test (removed with it).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "libbake/atlas.h"
#include "libbake/bake.h"

struct Baked {
    std::filesystem::path dir;
    libtrace::Mesh mesh;
    ~Baked() { std::filesystem::remove_all(dir); }
};

// Bakes `mesh` with `s` into a folder named after `name` and this process.
inline std::unique_ptr<Baked> bakeWith(const libtrace::Mesh& mesh, const libbake::BakeSettings& s, const std::string& name) {
    auto b = std::make_unique<Baked>();
    b->mesh = mesh;
    b->dir =
        std::filesystem::temp_directory_path() / ("impostor-test-" + std::to_string(getpid()) + "-" + name);
    std::filesystem::remove_all(b->dir);
    libbake::BakeResult r = libbake::bake(mesh, s);
    libbake::SourceInfo src;
    src.path = name;
    src.format = "generated";
    libbake::writeAtlas(b->dir.string(), r, s, src);
    return b;
}

// Bakes `mesh` at `res` (other settings default) into a folder named after `name` and this process.
inline std::unique_ptr<Baked> bakeTo(const libtrace::Mesh& mesh, int res, const std::string& name) {
    libbake::BakeSettings s;
    s.resolution = res;
    return bakeWith(mesh, s, name);
}
