// Sparse layers (issue 23), measured before built: what the layer textures of each model's default bake
// would take on the GPU if only the parts of a layer that hold boundaries took memory, for the two layouts
// the issue names, against today's dense stacks (every axis, every layer, every texel):
//   tiles T   layer l keeps the T x T tiles in which some texel has more than l boundaries, plus an
//             indirection table per layer (4 B per tile: where the tile lies in a pool); T = 8, 16, 32
//   lists     every texel keeps its n boundaries back to back, plus an offset map (4 B per texel)
// Per layer and texel the bytes are today's on the GPU (libbake::gpuBytes: depth, normal with its mips,
// albedo) averaged over the layers; the pyramid, union grid and masks are left as they are (they are dense
// either way). Fetch cost: tiles add one indirection read per column and layer slice beyond the first
// (slice 0 is never sparse: every covered texel has a boundary there); lists one offset read per column.
// Usage: bench_sparse [mesh ...] (default: every shared model and the generated shapes); Markdown on
// standard output.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "analytic.h"
#include "shared_models.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/gpu_bytes.h"
#include "libbake/load_mesh.h"

namespace fs = std::filesystem;

namespace {

constexpr int kTiles[] = {8, 16, 32};

struct Sizes {
    double dense = 0, lists = 0, tiles[3] = {0, 0, 0};
    uint64_t texels = 0, boundaries = 0;
    int layers = 0;  // most on any axis
};

// One axis's stack (all frames tiled in its planes): the layouts' bytes at b bytes per layer and texel.
void measureStack(const libbake::LayerStack& st, int padded_layers, double b, Sizes& s) {
    const size_t n = size_t(st.width) * size_t(st.height);
    std::vector<uint8_t> count(n, 0);
    for (int l = 0; l < st.layers; ++l)
        for (size_t i = 0; i < n; ++i)
            if (st.depth[size_t(l) * n + i] < 1.0f) count[i] = uint8_t(l + 1);  // layers fill from the front
    s.dense += double(padded_layers) * double(n) * b;
    uint64_t total = 0;
    for (uint8_t c : count) total += c;
    s.boundaries += total;
    s.texels += n;
    s.lists += double(total) * b + 4.0 * double(n);
    for (int k = 0; k < 3; ++k) {
        const int t = kTiles[k];
        const int tx = (st.width + t - 1) / t, ty = (st.height + t - 1) / t;
        for (int l = 0; l < padded_layers; ++l) {
            uint64_t kept = 0;
            for (int by = 0; by < ty; ++by)
                for (int bx = 0; bx < tx; ++bx) {
                    bool any = false;
                    for (int y = by * t; y < std::min(st.height, (by + 1) * t) && !any; ++y)
                        for (int x = bx * t; x < std::min(st.width, (bx + 1) * t) && !any; ++x)
                            any = count[size_t(y) * size_t(st.width) + size_t(x)] > l;
                    kept += any;
                }
            s.tiles[k] += double(kept) * double(t) * double(t) * b + (l == 0 ? 0.0 : 4.0 * double(tx) * double(ty));
        }
    }
}

void run(const std::string& name, const libtrace::Mesh& mesh, const libbake::Sphere* sphere) {
    libbake::BakeSettings s;
    if (sphere) s.sphere = *sphere;
    const libbake::BakeResult r = libbake::bake(mesh, s);
    std::vector<int> axis_layers;
    for (const libbake::AxisBake& a : r.axes) axis_layers.push_back(a.stack().layers);
    const libbake::LayerStack& first = r.stack();
    const libbake::GpuBytes g = libbake::gpuBytes(first.width, first.height, first.resolution, int(r.frameCount()),
                                                  axis_layers, s.depth_format, r.has_normals, r.has_albedo);
    int padded = 0;
    for (int l : axis_layers) padded += (l + 3) / 4 * 4;
    const double b = double(g.depth + g.normal + g.albedo) / (double(padded) * double(first.width) * double(first.height));
    Sizes z;
    for (const libbake::AxisBake& a : r.axes) {
        z.layers = std::max(z.layers, a.stack().layers);
        for (const libbake::LayerStack& st : a.frames) measureStack(st, (st.layers + 3) / 4 * 4, b, z);
    }
    const double mib = 1.0 / 1048576.0, rest = double(g.total() - g.depth - g.normal - g.albedo) * mib;
    std::printf("| %s | %zu | %d | %.2f | %.1f | %.1f | %.1f (%.0f %%) | %.1f (%.0f %%) | %.1f (%.0f %%) | %.1f (%.0f %%) | %.1f |\n",
                name.c_str(), r.axes.size(), z.layers, double(z.boundaries) / double(z.texels), b, z.dense * mib,
                z.tiles[0] * mib, 100.0 * z.tiles[0] / z.dense, z.tiles[1] * mib, 100.0 * z.tiles[1] / z.dense,
                z.tiles[2] * mib, 100.0 * z.tiles[2] / z.dense, z.lists * mib, 100.0 * z.lists / z.dense, rest);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> meshes(argv + 1, argv + argc);
    const bool defaults = meshes.empty();
    if (defaults) meshes = sharedModelPaths();
    std::printf("| model | axes | layers (most) | boundaries per texel | B per layer and texel | dense layers MiB | "
                "tiles 8 MiB | tiles 16 MiB | tiles 32 MiB | lists MiB | the rest of bytes.gpu MiB |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const std::string& p : meshes) {
        if (!fs::exists(p)) {
            std::fprintf(stderr, "skipped (not found): %s\n", p.c_str());
            continue;
        }
        run(fs::path(p).filename().string(), libbake::loadMesh(p).mesh, nullptr);
    }
    if (defaults) {
        libbake::Sphere unit;
        unit.radius = 1.0;
        run("coloured cube (generated)", analytic::colouredCube(glm::dvec3(0.0), 0.55, 8), &unit);
        run("thin parts (generated)", analytic::thinParts(2.0 / (1.0 - 4.0 / 256.0) / 256.0), &unit);
        run("torus (generated)", analytic::torus(glm::dvec3(0.0), 0.65, 0.25, 96, 48), &unit);
    }
    return 0;
}
