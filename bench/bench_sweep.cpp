// The trade in one table: resolution x axes x encodings x march (the default filter for the axes; series
// "main"), the same resolutions and axes with block maps (--textures bc and astc, the default march; series
// "bc" and "astc"), and
// at 256^2 layer cap x filter (series "layers x filter"), on a few models: each bake's texture, GPU
// and file bytes and bake time, one 1024 x 768 frame's time, and verify's worst figures from the 28
// default views at 256^2. CSV on standard output (one row per setting), with
// three columns marking the Pareto frontier per model: no other setting of that model has both fewer (or
// equal) bytes and a smaller (or equal) error, and likewise for frame time and for GPU bytes (bytes.gpu);
// "error" is 1 - the worst IoU (block maps leave it as it is: they change normals and albedo, whose worst
// figures are columns of their own). bench/plot_sweep.sh turns the CSV into the README's plots.
// Usage: bench_sweep [mesh...] (default: the shipped duck, the generated thin parts and the shared
// grass-trees-tall, where ../shared/models has it)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "analytic.h"
#include "bench_model.h"
#include "libbake/verify.h"
#include "libpreview/gl_context.h"
#include "libpreview/verify_atlas.h"

namespace {

struct Row {
    std::string model, axes_list, depth, normal, march, filter, series = "main", textures = "png";
    int layer_cap = 8;
    int resolution = 0, axes = 0, layers = 0;
    uint64_t texture = 0, files = 0, gpu = 0;
    double bake_s = 0, frame_ms = 0, iou = 0, p95 = 0, normal_deg = 0, albedo = 0;
    bool pareto_bytes = false, pareto_time = false, pareto_gpu = false;
};

void markPareto(std::vector<Row>& rows, size_t first) {
    for (size_t i = first; i < rows.size(); ++i) {
        bool bytes = true, time = true, gpu = true;
        for (size_t j = first; j < rows.size(); ++j) {
            if (i == j) continue;
            const double ei = 1.0 - rows[i].iou, ej = 1.0 - rows[j].iou;
            const bool better_err = ej < ei || (ej == ei && j < i);
            if (rows[j].gpu <= rows[i].gpu && ej <= ei && (rows[j].gpu < rows[i].gpu || better_err)) gpu = false;
            if (rows[j].texture <= rows[i].texture && ej <= ei && (rows[j].texture < rows[i].texture || better_err))
                bytes = false;
            if (rows[j].frame_ms <= rows[i].frame_ms && ej <= ei && (rows[j].frame_ms < rows[i].frame_ms || better_err))
                time = false;
        }
        rows[i].pareto_bytes = bytes;
        rows[i].pareto_time = time;
        rows[i].pareto_gpu = gpu;
    }
}

// One setting baked, verified (28 default views, 256^2) and timed (one 1024 x 768 frame): its row, once per
// march in `marches`.
void measure(const libbake::LoadedMesh& mesh, const std::string& name, const libbake::Sphere* sphere,
             libbake::BakeSettings s, const std::vector<libpreview::March>& marches, const libpreview::TextureFilter* filter,
             const std::string& series, libpreview::ReferenceCache& refs, std::vector<Row>& rows) {
    if (sphere) {
        s.sphere = *sphere;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const libbake::BakeResult r = libbake::bake(mesh.mesh, s);
    const double bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string dir = (std::filesystem::temp_directory_path() / ("impostor-sweep-" + std::to_string(getpid()))).string();
    libbake::SourceInfo src;
    src.path = name;
    src.format = "bench";
    const nlohmann::json m = libbake::writeAtlas(dir, r, s, src);
    libpreview::ImpostorRenderer renderer(dir);
    const int axes = int(r.axes.size());
    for (libpreview::March march : marches) {
        libpreview::VerifyOptions vo;
        vo.rig.width = vo.rig.height = 256;
        vo.render.march = march;
        vo.render.filter = filter ? *filter : libpreview::defaultFilter(libtrace::ShadingMode::Opaque, axes);
        vo.references = &refs;
        bool pass = true;
        const nlohmann::json sum = libbake::verificationReport(
            libpreview::verifyAtlas(renderer, libbake::staticFrames(mesh), vo).views, {}, pass)["summary"];
        libtrace::Camera cam = libtrace::Camera::orbit(renderer.center(), 30.0, 20.0, 2.6 * renderer.radius());
        cam.width = 1024;
        cam.height = 768;
        double ms = 0.0;
        timedRender(renderer, cam, vo.render, ms);
        Row row;
        row.model = name;
        row.resolution = s.resolution;
        row.axes = axes;
        row.layers = r.stack().layers;
        row.layer_cap = s.max_layers;
        row.depth = libbake::depthFormatName(s.depth_format);
        row.normal = libbake::normalFormatName(s.normal_format);
        row.march = libpreview::marchName(march);
        row.filter = libpreview::filterName(vo.render.filter);
        row.series = series;
        row.texture = m["bytes"]["texture"].get<uint64_t>();
        row.files = m["bytes"]["files"].get<uint64_t>();
        row.gpu = m["bytes"]["gpu"].get<uint64_t>();
        row.textures = libbake::textureEncodingNames()[size_t(s.textures)];
        row.bake_s = bake_s;
        row.frame_ms = ms;
        row.iou = sum["iou_min"].get<double>();
        row.p95 = sum["depth_error_p95_max"].get<double>();
        row.normal_deg = sum["normal_error_median_deg_max"].get<double>();
        row.albedo = sum["albedo_psnr_min"].get<double>();
        rows.push_back(row);
        std::fprintf(stderr, "%s %d^2 %d axes %d layers %s/%s %s %s: %.1f ms, IoU %.4f\n", name.c_str(), row.resolution,
                     row.axes, row.layers, row.depth.c_str(), row.normal.c_str(), row.march.c_str(), row.filter.c_str(),
                     ms, row.iou);
    }
    std::filesystem::remove_all(dir);
}

void sweep(const libbake::LoadedMesh& mesh, const std::string& name, const libbake::Sphere* sphere,
           std::vector<Row>& rows) {
    const size_t first = rows.size();
    libpreview::ReferenceCache refs;
    // Resolution x axes x encodings x march, the default filter and layers.
    for (int res : {64, 128, 256, 512})
        for (int axes : {1, 3})
            for (bool small : {true, false}) {
                libbake::BakeSettings s;
                s.resolution = res;
                s.axes_count = axes;
                s.depth_format = small ? libbake::DepthFormat::U8 : libbake::DepthFormat::U16;
                s.normal_format = small ? libbake::NormalFormat::Xyz8 : libbake::NormalFormat::Oct16;
                measure(mesh, name, sphere, s, {libpreview::March::Hierarchical, libpreview::March::Linear}, nullptr,
                        "main", refs, rows);
            }
    // Block maps (--textures bc) at every resolution and axis count, default encodings, the default march:
    // the same depth, so the same silhouettes, for a quarter of the normals' bytes and an eighth of the
    // albedo's on the GPU.
    // The same with ASTC 4x4 (--textures astc: normals and albedo a byte a texel each, what mobile GPUs
    // sample).
    for (libbake::TextureEncoding enc : {libbake::TextureEncoding::Bc, libbake::TextureEncoding::Astc})
        for (int res : {64, 128, 256, 512})
            for (int axes : {1, 3}) {
                libbake::BakeSettings s;
                s.resolution = res;
                s.axes_count = axes;
                s.textures = enc;
                measure(mesh, name, sphere, s, {libpreview::March::Hierarchical}, nullptr,
                        libbake::textureEncodingNames()[size_t(enc)], refs, rows);
            }
    // Layers x filter at 256^2 (one and three axes, default encodings, the default march): the layer cap
    // 2, 4 and 8 (the default; a cap above the asset's depth complexity bakes the same atlas, skipped), and
    // every filter.
    for (int axes : {1, 3}) {
        int previous = -1;
        for (int cap : {2, 4, 8}) {
            libbake::BakeSettings s;
            s.resolution = 256;
            s.axes_count = axes;
            s.max_layers = cap;
            if (previous >= 0 && libbake::bake(mesh.mesh, s).stack().layers == previous) continue;
            for (libpreview::TextureFilter f : {libpreview::TextureFilter::Nearest, libpreview::TextureFilter::Smooth,
                                                libpreview::TextureFilter::Bilinear})
                measure(mesh, name, sphere, s, {libpreview::March::Hierarchical}, &f, "layers x filter", refs, rows);
            previous = rows.back().layers;
        }
    }
    markPareto(rows, first);
}

}  // namespace

int main(int argc, char** argv) {
    libpreview::GlContext gl(16, 16);
    std::vector<Row> rows;
    if (argc > 1) {
        for (int i = 1; i < argc; ++i)
            sweep(libbake::loadMesh(argv[i]), std::filesystem::path(argv[i]).filename().string(), nullptr, rows);
    } else {
        sweep(libbake::loadMesh(std::string(IMPOSTOR_SOURCE_DIR) + "/examples/duck/Duck.glb"), "Duck.glb", nullptr,
              rows);
        // The thin parts at 256^2's texel: rods one texel in radius, boards half a texel thick.
        libbake::Sphere unit;
        unit.radius = 1.0;
        libbake::LoadedMesh thin;
        thin.mesh = analytic::thinParts(2.0 / (1.0 - 4.0 / 256.0) / 256.0);
        sweep(thin, "thin parts", &unit, rows);
        const std::string trees = std::string(IMPOSTOR_MODELS_DIR) + "/kenney/grass-trees-tall.glb";
        if (std::filesystem::exists(trees)) sweep(libbake::loadMesh(trees), "grass-trees-tall.glb", nullptr, rows);
    }
    std::printf("model,resolution,axes,layers,depth_format,normal_format,march,texture_bytes,file_bytes,bake_s,"
                "frame_ms,iou_min,depth_p95_max,normal_median_max_deg,albedo_psnr_min,pareto_bytes,pareto_time,filter,layer_cap,"
                "series,gpu_bytes,textures,pareto_gpu\n");
    for (const Row& r : rows)
        std::printf("%s,%d,%d,%d,%s,%s,%s,%llu,%llu,%.3f,%.1f,%.4f,%.5f,%.2f,%.1f,%d,%d,%s,%d,%s,%llu,%s,%d\n", r.model.c_str(),
                    r.resolution, r.axes, r.layers, r.depth.c_str(), r.normal.c_str(), r.march.c_str(),
                    (unsigned long long)r.texture, (unsigned long long)r.files, r.bake_s, r.frame_ms, r.iou, r.p95,
                    r.normal_deg, r.albedo, r.pareto_bytes ? 1 : 0, r.pareto_time ? 1 : 0, r.filter.c_str(), r.layer_cap,
                    r.series.c_str(), (unsigned long long)r.gpu, r.textures.c_str(), r.pareto_gpu ? 1 : 0);
    return 0;
}
