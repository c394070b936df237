// impostor verify MESH ATLAS_DIR|OTHER_MESH [views] [--json FILE] [--diff FILE] [thresholds]
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "libbake/atlas.h"
#include "libbake/atomic_write.h"
#include "libbake/error.h"
#include "libbake/frames.h"
#include "libbake/load_mesh.h"
#include "libbake/system.h"
#include "libbake/pictures.h"
#include "libbake/verify.h"
#include "libpreview/gl_context.h"
#include "libpreview/verify_atlas.h"
#include "view_options.h"

namespace impostor {

namespace {

struct VerifyOptions {
    std::string mesh, atlas, json, diff;
    std::string draw_command;  // another renderer draws the atlas (runVerifyCommand)
    ViewOptions view;
    int views = 0;
    std::string frames;  // "0,3,7": the frames of an animated atlas to check (default all)
    double min_iou = 0, max_depth = 0, max_normal = 0, min_albedo = 0, min_color = 0;
    CLI::Option *o_min_iou = nullptr, *o_max_depth = nullptr, *o_max_normal = nullptr, *o_min_albedo = nullptr,
                *o_min_color = nullptr;
    libbake::Thresholds thresholds;  // from the options given
};


std::vector<int> parseFrames(const std::string& list, int frame_count) {
    std::vector<int> out;
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');) {
        int k = -1;
        try {
            size_t used = 0;
            k = std::stoi(item, &used);
            if (used != item.size()) k = -1;
        } catch (const std::exception&) {
        }
        if (k < 0 || k >= frame_count)
            throw libbake::Error(libbake::ErrorCode::Usage, "",
                                 "--frames: '" + item + "' is not a frame of this atlas (0 to " +
                                     std::to_string(frame_count - 1) + ")");
        out.push_back(k);
    }
    return out;
}

std::string number(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

// The thresholds given on the command line, each a number in its range (Error Usage otherwise).
libbake::Thresholds thresholds(const VerifyOptions& o) {
    libbake::Thresholds t;
    auto take = [](CLI::Option* opt, double v, double lo, double hi, const char* name, std::optional<double>& out) {
        if (!opt || opt->count() == 0) return;
        if (!(v >= lo && v <= hi))
            throw libbake::Error(libbake::ErrorCode::Usage, "",
                                 std::string(name) + " must be a number from " + number(lo) + " to " + number(hi));
        out = v;
    };
    take(o.o_min_iou, o.min_iou, 0.0, 1.0, "--min-iou", t.min_iou);
    take(o.o_max_depth, o.max_depth, 0.0, 1e6, "--max-depth-error", t.max_depth_error);
    take(o.o_max_normal, o.max_normal, 0.0, 180.0, "--max-normal-error", t.max_normal_error_deg);
    take(o.o_min_albedo, o.min_albedo, 0.0, 100.0, "--min-albedo-psnr", t.min_albedo_psnr);
    take(o.o_min_color, o.min_color, 0.0, 100.0, "--min-color-psnr", t.min_color_psnr);
    return t;
}

void printTable(const std::vector<libbake::ViewMetrics>& metrics, const nlohmann::json& s, bool pass) {
    std::printf("%-26s %7s %9s %9s %9s %9s %9s %9s\n", "view", "IoU", "depth med", "depth p95", "normal", "albedo",
                "colour", "fetches");
    for (const auto& m : metrics)
        std::printf("%-26s %7.4f %9.5f %9.5f %8.2f° %6.1f dB %6.1f dB %9.1f\n", m.view.name.c_str(), m.iou,
                    m.depth_error_median, m.depth_error_p95, m.normal_error_median_deg, m.albedo_psnr_db,
                    m.color_psnr_db, m.fetches_mean);
    std::printf(
        "worst: IoU %.4f, depth median %.5f R, p95 %.5f R, normal median %.2f°, albedo PSNR %.1f dB, "
        "colour PSNR %.1f dB (whole picture %.1f dB) -> %s\n",
        s["iou_min"].get<double>(), s["depth_error_median_max"].get<double>(), s["depth_error_p95_max"].get<double>(),
        s["normal_error_median_deg_max"].get<double>(), s["albedo_psnr_min"].get<double>(),
        s["color_psnr_min"].get<double>(), s["image_psnr_min"].get<double>(), pass ? "pass" : "FAIL");
    // Views with no pixel of the real mesh where the impostor draws some: say why their IoU is 0 (it still
    // counts in the worst case).
    std::string names;
    int count = 0;
    for (const auto& m : metrics)
        if (m.reference_pixels == 0 && m.impostor_pixels > 0) names += (count++ ? ", " : "") + m.view.name;
    if (count)
        std::printf("note: the mesh covers no pixel in %d view%s (%s): a surface without thickness seen edge-on, "
                    "where the impostor draws its open-surface shell (a texel thick), so IoU is 0 there by definition\n",
                    count, count > 1 ? "s" : "", names.c_str());
}

void writeReport(const std::string& path, const nlohmann::json& report) {
    if (path == "-") {
        std::printf("%s\n", report.dump(2).c_str());
        return;
    }
    libbake::writeFileAtomically(path, [&](const std::string& tmp) {
        std::ofstream f(tmp);
        f << report.dump(2) << "\n";
        f.close();
        if (!f) throw libbake::Error(libbake::ErrorCode::OutputFailed, path, "cannot write the report");
    });
}

// The report's end, as both forms write it: the diff picture, the JSON, the table; the exit status.
int finish(const VerifyOptions& o, const GlobalOptions& global, const libpreview::VerifyResult& result,
           nlohmann::json& report, bool pass) {
    if (!o.diff.empty()) libbake::writePicture(o.diff, result.diff_width, result.diff_height, 3, result.diff);
    if (!o.json.empty()) writeReport(o.json, report);
    if (!global.quiet && o.json != "-") printTable(result.views, report["summary"], pass);
    return pass ? 0 : 1;
}

// verify MESH OTHER_MESH: the two meshes' reference renders compared (a decimated level against its
// source); no atlas and no GL. Static meshes (an animated one is compared in its rest pose).
int runVerifyMeshes(const VerifyOptions& o, const GlobalOptions& global, libpreview::VerifyOptions vo) {
    if (!o.frames.empty())
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--frames is for an atlas; two meshes are compared at rest");
    const libbake::LoadedMesh a = libbake::loadMesh(o.mesh), b = libbake::loadMesh(o.atlas);
    const uint64_t need = libpreview::frameBytes(o.view.width, o.view.height), have = libbake::availableMemoryBytes();
    if (need > have / 10 * 8)
        throw libbake::Error(libbake::ErrorCode::TooLarge, "", "--size " + o.view.size + " needs about " +
                                                                   std::to_string(need >> 20) + " MiB to render");
    libbake::Atlas none;  // what the render options read of an atlas: one axis, the first mesh's optics
    none.bakes.resize(1);
    const libbake::MeshOptics optics = libbake::opticsOf(a.mesh);
    none.optics.ior = optics.ior;
    none.optics.absorption = optics.absorption;
    vo.rig = o.view.rig();
    vo.render = o.view.render(none);
    vo.diff = !o.diff.empty();
    const libpreview::VerifyResult result = libpreview::verifyMeshes(a.mesh, b.mesh, o.atlas, vo);
    bool pass = true;
    nlohmann::json report = libpreview::verifyReport(result, vo, o.thresholds, pass);
    report["mesh"] = o.mesh;
    report["other_mesh"] = o.atlas;
    report["triangles"] = {{"mesh", a.mesh.triangleCount()}, {"other_mesh", b.mesh.triangleCount()}};
    report["render"]["environment"] = o.view.env.empty() ? "procedural" : o.view.env;
    return finish(o, global, result, report, pass);
}

// verify MESH ATLAS --draw-command CMD: another renderer draws the atlas (libpreview::verifyWithCommand). No GL.
int runVerifyCommand(const VerifyOptions& o, const GlobalOptions& global, libpreview::VerifyOptions vo) {
    const libbake::Atlas atlas = libbake::readAtlas(o.atlas);
    checkOutsideAtlas({{"--json", &o.json}, {"--diff", &o.diff}}, atlas);
    if (!o.frames.empty()) vo.frames = parseFrames(o.frames, atlas.frameCount());
    const libbake::FrameSet posed = libbake::framesOf(o.mesh, atlas);
    const uint64_t need = libpreview::frameBytes(o.view.width, o.view.height), have = libbake::availableMemoryBytes();
    if (need > have / 10 * 8)
        throw libbake::Error(libbake::ErrorCode::TooLarge, "", "--size " + o.view.size + " needs about " +
                                                                   std::to_string(need >> 20) + " MiB to render");
    vo.rig = o.view.rig();
    vo.render = o.view.render(atlas);
    vo.diff = !o.diff.empty();
    const std::string environment = o.view.env.empty() ? "procedural" : o.view.env;
    const libpreview::CommandVerifyResult run =
        libpreview::verifyWithCommand(atlas, posed, vo, o.draw_command, environment, global.quiet);
    bool pass = true;
    nlohmann::json report = libpreview::verifyReport(run.result, vo, o.thresholds, pass);
    report["mesh"] = o.mesh;
    report["atlas"] = o.atlas;
    report["render"]["environment"] = environment;
    report["render"]["draw_command"] = o.draw_command;
    if (!run.renderer.empty()) report["render"]["renderer"] = run.renderer;
    return finish(o, global, run.result, report, pass);
}

int runVerify(VerifyOptions& o, const GlobalOptions& global) {
    ViewOptions& v = o.view;
    v.resolve();
    if (o.views < 0 || o.views > 1000) throw libbake::Error(libbake::ErrorCode::Usage, "", "--views must be 1 to 1000");
    checkDistinctOutputs({{"--json", &o.json}, {"--diff", &o.diff}},
                         {{"mesh", &o.mesh}, {"other mesh", &o.atlas}, {"environment image", &v.env}});
    o.thresholds = thresholds(o);
    libpreview::VerifyOptions vo;
    vo.views = v.explicitViews();
    if (vo.views.empty()) vo.views = o.views > 0 ? libbake::evenViews(o.views) : libbake::defaultViews();
    if (std::filesystem::is_regular_file(o.atlas)) {
        if (!o.draw_command.empty())
            throw libbake::Error(libbake::ErrorCode::Usage, "", "--draw-command draws an atlas; two meshes are both traced");
        return runVerifyMeshes(o, global, vo);
    }
    if (!o.draw_command.empty()) return runVerifyCommand(o, global, vo);
    // The pictures are drawn into framebuffer objects: the context's own buffer can stay small.
    libpreview::GlContext gl(16, 16, global.gl);
    checkPictureSize(v, gl);
    libpreview::ImpostorRenderer renderer(o.atlas, v.layerStorage());
    const libbake::Atlas& atlas = renderer.atlas();
    checkOutsideAtlas({{"--json", &o.json}, {"--diff", &o.diff}}, atlas);
    if (!o.frames.empty()) vo.frames = parseFrames(o.frames, atlas.frameCount());
    // The mesh, posed as each checked frame was: a glTF clip, a mesh sequence, or a static mesh.
    const libbake::FrameSet posed = libbake::framesOf(o.mesh, atlas);
    const std::string sha = libbake::describeSource(posed.files.empty() ? o.mesh : posed.files.front()).sha1;
    if (!global.quiet && sha != atlas.source_sha1)
        std::fprintf(stderr, "impostor: warning: %s is not the file the atlas was baked from (SHA-1 differs)\n",
                     o.mesh.c_str());
    vo.rig = v.rig();
    vo.render = v.render(atlas);
    vo.diff = !o.diff.empty();
    const libpreview::VerifyResult result = libpreview::verifyAtlas(renderer, posed, vo);
    bool pass = true;
    nlohmann::json report = libpreview::verifyReport(result, vo, o.thresholds, pass);
    report["mesh"] = o.mesh;
    report["atlas"] = o.atlas;
    report["render"]["environment"] = v.env.empty() ? "procedural" : v.env;
    report["render"]["gl"] = libpreview::glApiName(gl.api());  // how the pictures were drawn, and on what
    report["render"]["renderer"] = gl.renderer();
    return finish(o, global, result, report, pass);
}

}  // namespace

std::function<int()> addVerifyCommand(CLI::App& app, GlobalOptions& global) {
    auto o = std::make_shared<VerifyOptions>();
    CLI::App* cmd = app.add_subcommand(
        "verify",
        "Compare an atlas's impostor with the real mesh from many views; exit 1 when a threshold fails");
    cmd->add_option("mesh", o->mesh, "The mesh the atlas was baked from")->required();
    cmd->add_option("atlas", o->atlas,
                    "Atlas folder; or a second mesh file, compared with the first by the same metrics (a "
                    "decimated level against its source: both traced, no atlas, no GL)")
        ->required();
    o->view.add(*cmd, "256x256");
    cmd->add_option("--views", o->views,
                    "K views spread evenly (6: the cube's faces) instead of the default 26 cube directions + "
                    "2 near-vertical");
    cmd->add_option("--frames", o->frames,
                    "Animated atlas: frames to check, e.g. 0,4,7 (default: every frame)");
    cmd->add_option("--json", o->json, "Write the report as JSON to FILE ('-': standard output)")->check(notAnOption());
    cmd->add_option("--diff", o->diff, "Write reference | impostor | error heat map per view to a PNG")->check(notAnOption());
    o->o_min_iou = cmd->add_option("--min-iou", o->min_iou,
                    "Fail when a view's silhouette IoU is below I (0 to 1)");
    o->o_max_depth = cmd->add_option(
        "--max-depth-error", o->max_depth,
        "Fail when a view's 95th-percentile depth error exceeds E (units of the bounding radius)");
    o->o_max_normal = cmd->add_option("--max-normal-error", o->max_normal,
                    "Fail when a view's median normal error exceeds DEG degrees");
    o->o_min_albedo = cmd->add_option("--min-albedo-psnr", o->min_albedo,
                    "Fail when a view's albedo PSNR is below DB");
    o->o_min_color = cmd->add_option("--min-color-psnr", o->min_color,
                    "Fail when a view's shaded colour PSNR (pixels both cover) is below DB: the error of the "
                    "reflective and translucent modes");
    cmd->add_option("--draw-command", o->draw_command,
                    "Have another renderer draw the atlas (an engine's port; web/: 'node web/render.mjs --verify'): "
                    "run as CMD CAMERAS_JSON DIR, it draws each camera listed to DIR/view_K.f32, compared with "
                    "the real mesh as the preview's pictures are (docs/cli.md)");
    cmd->add_flag("-q,--quiet", global.quiet, "Print nothing but errors (the exit status still tells)");
    addGlOption(*cmd, global);
    return [o, &global]() { return runVerify(*o, global); };
}

}  // namespace impostor
