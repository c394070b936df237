// Numerical extremes, measured: a unit sphere (icosphere, 1280 triangles) written as OBJ, PLY (ASCII,
// double properties), glTF with the offset in its float32 positions and glTF with the offset in its node
// transform, at offsets 0 to 1e9; the OBJ at scales 1e-6 to 1e12; and degenerate, sliver, duplicated and
// flipped faces added to it. Each is loaded as a user's file would be, baked at 128^2 with defaults and
// verified against the mesh as loaded from 6 views at 96^2: what the file can hold, the bake keeps.
// Usage: bench_extremes (prints a Markdown table).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "analytic.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/error.h"
#include "libbake/frames.h"
#include "libbake/load_mesh.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/verify_atlas.h"

namespace fs = std::filesystem;

namespace {

const fs::path& dir() {
    static const fs::path d = fs::temp_directory_path() / ("impostor-bench-extremes-" + std::to_string(getpid()));
    return d;
}

std::string writeObj(const libtrace::Mesh& m, const std::string& name) {
    const fs::path p = dir() / name;
    std::ofstream o(p);
    o.precision(17);
    for (const auto& v : m.positions) o << "v " << v.x << " " << v.y << " " << v.z << "\n";
    for (const auto& t : m.triangles) o << "f " << t.x + 1 << " " << t.y + 1 << " " << t.z + 1 << "\n";
    return p.string();
}

std::string writePly(const libtrace::Mesh& m, const std::string& name) {
    const fs::path p = dir() / name;
    std::ofstream o(p);
    o.precision(17);
    o << "ply\nformat ascii 1.0\nelement vertex " << m.positions.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << m.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& v : m.positions) o << v.x << " " << v.y << " " << v.z << "\n";
    for (const auto& t : m.triangles) o << "3 " << t.x << " " << t.y << " " << t.z << "\n";
    return p.string();
}

// glTF: `positions_offset` added to the float32 positions, `node_offset` as the node's translation.
std::string writeGltf(const libtrace::Mesh& m, double positions_offset, double node_offset, const std::string& name) {
    std::string bin;
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& v : m.positions) {
        const glm::vec3 f(v + glm::dvec3(positions_offset));
        lo = glm::min(lo, f);
        hi = glm::max(hi, f);
        bin.append(reinterpret_cast<const char*>(&f), sizeof f);
    }
    const size_t index_at = bin.size();
    for (const auto& t : m.triangles) bin.append(reinterpret_cast<const char*>(&t), sizeof t);
    std::ofstream(dir() / (name + ".bin"), std::ios::binary) << bin;
    nlohmann::json node = {{"mesh", 0}};
    if (node_offset != 0.0) node["translation"] = {node_offset, node_offset, node_offset};
    const nlohmann::json j = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {node}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
        {"buffers", {{{"byteLength", bin.size()}, {"uri", name + ".bin"}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", index_at}},
          {{"buffer", 0}, {"byteOffset", index_at}, {"byteLength", bin.size() - index_at}}}},
        {"accessors",
         {{{"bufferView", 0}, {"componentType", 5126}, {"count", m.positions.size()}, {"type", "VEC3"},
           {"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}},
          {{"bufferView", 1}, {"componentType", 5125}, {"count", m.triangles.size() * 3}, {"type", "SCALAR"}}}}};
    const fs::path p = dir() / (name + ".gltf");
    std::ofstream(p) << j.dump();
    return p.string();
}

// Loads, bakes at 128^2, verifies from 6 views; one table row.
void row(const std::string& what, const std::string& file) {
    std::string result;
    try {
        libbake::LoadedMesh lm = libbake::loadMesh(file);
        libbake::BakeSettings s;
        s.resolution = 128;
        const libbake::BakeResult r = libbake::bake(lm.mesh, s);
        libbake::SourceInfo src;
        src.path = file;
        src.format = lm.format;
        const fs::path atlas = dir() / "atlas";
        libbake::writeAtlas(atlas.string(), r, s, src);
        libpreview::GlContext gl(64, 64);
        libpreview::ImpostorRenderer renderer(atlas.string());
        libpreview::VerifyOptions vo;
        vo.views = libbake::evenViews(6);
        vo.rig.width = vo.rig.height = 96;
        const size_t warnings = lm.warnings.size();
        const std::string first_warning = warnings ? lm.warnings.front().substr(0, 110) + "…" : std::string();
        double iou = 1.0, p95 = 0.0;
        for (const auto& m : libpreview::verifyAtlas(renderer, libbake::staticFrames(std::move(lm)), vo).views) {
            iou = std::min(iou, m.iou);
            p95 = std::max(p95, m.depth_error_p95);
        }
        char buf[512];
        std::snprintf(buf, sizeof buf, "%.4f | %.4f | %zu%s%s", iou, p95, warnings, warnings ? ": " : "",
                      first_warning.c_str());
        result = buf;
    } catch (const libbake::Error& e) {
        result = std::string("— | — | error, exit ") + std::to_string(int(e.code())) + ": " + e.what();
    }
    std::printf("| %s | %s |\n", what.c_str(), result.c_str());
    std::fflush(stdout);
}

libtrace::Mesh scaled(double scale, double offset) {
    return analytic::transformed(analytic::sphere(glm::dvec3(0.0), 1.0, 3), scale, glm::dvec3(offset));
}

}  // namespace

int main() {
    fs::create_directories(dir());
    std::printf("| case | IoU min | depth p95 max (R) | warnings |\n|---|---|---|---|\n");
    for (double off : {0.0, 1e6, 1e7, 1e9}) {
        char o[32];
        std::snprintf(o, sizeof o, "%g", off);
        row(std::string("OBJ, offset ") + o, writeObj(scaled(1.0, off), "s.obj"));
        row(std::string("PLY (double), offset ") + o, writePly(scaled(1.0, off), "s.ply"));
        row(std::string("glTF positions (float32), offset ") + o, writeGltf(scaled(1.0, 0.0), off, 0.0, "p"));
        row(std::string("glTF node translation (double), offset ") + o, writeGltf(scaled(1.0, 0.0), 0.0, off, "n"));
    }
    for (double sc : {1e-6, 1e-3, 1e3, 1e6, 1e9, 1e12}) {
        char o[32];
        std::snprintf(o, sizeof o, "%g", sc);
        row(std::string("OBJ, scale ") + o, writeObj(scaled(sc, 0.0), "s.obj"));
    }
    libtrace::Mesh degenerate = scaled(1.0, 0.0);
    for (uint32_t k = 0; k < 100; ++k) degenerate.triangles.push_back({k, k, k + 1});  // zero area
    row("+100 degenerate triangles", writeObj(degenerate, "d.obj"));
    libtrace::Mesh sliver = scaled(1.0, 0.0);
    const uint32_t base = uint32_t(sliver.positions.size());
    for (int k = 0; k < 100; ++k) {  // needles 1e-9 wide across the sphere
        sliver.positions.push_back(glm::dvec3(-0.5, 0.01 * k - 0.5, 0.0));
        sliver.positions.push_back(glm::dvec3(0.5, 0.01 * k - 0.5, 0.0));
        sliver.positions.push_back(glm::dvec3(0.5, 0.01 * k - 0.5 + 1e-9, 0.0));
        sliver.triangles.push_back({base + uint32_t(3 * k), base + uint32_t(3 * k + 1), base + uint32_t(3 * k + 2)});
    }
    row("+100 sliver triangles inside", writeObj(sliver, "l.obj"));
    libtrace::Mesh duplicated = scaled(1.0, 0.0);
    const size_t n = duplicated.triangles.size();
    for (size_t k = 0; k < n; ++k) duplicated.triangles.push_back(duplicated.triangles[k]);
    row("every face duplicated", writeObj(duplicated, "u.obj"));
    libtrace::Mesh flipped = scaled(1.0, 0.0);
    for (size_t k = 0; k < flipped.triangles.size(); k += 10) std::swap(flipped.triangles[k].y, flipped.triangles[k].z);
    row("every 10th face flipped", writeObj(flipped, "f.obj"));
    fs::remove_all(dir());
    return 0;
}
