// impostor verify MESH ATLAS_DIR [views] [--json FILE] [--diff FILE] [thresholds]
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "gl_context.h"
#include "impostor_renderer.h"
#include "libbake/atlas.h"
#include "libbake/error.h"
#include "libbake/frames.h"
#include "libbake/load_mesh.h"
#include "libbake/verify.h"
#include "libtrace/reference_render.h"
#include "view_options.h"

namespace impostor {

namespace {

struct VerifyOptions {
    std::string mesh, atlas, json, diff;
    ViewOptions view;
    int views = 0;
    std::string frames;  // "0,3,7": the frames of an animated atlas to check (default all)
    libbake::Thresholds thresholds;
};

}  // namespace

std::function<int()> addVerifyCommand(CLI::App& app, GlobalOptions& global) {
    auto o = std::make_shared<VerifyOptions>();
    CLI::App* cmd = app.add_subcommand(
        "verify",
        "Compare an atlas's impostor with the real mesh from many views; exit 1 when a threshold fails");
    cmd->add_option("mesh", o->mesh, "The mesh the atlas was baked from")->required();
    cmd->add_option("atlas", o->atlas, "Atlas folder")->required();
    o->view.add(*cmd, "256x256");
    cmd->add_option("--views", o->views,
                    "K views spread evenly (6: the cube's faces) instead of the default 26 cube directions + "
                    "2 near-vertical");
    cmd->add_option("--frames", o->frames,
                    "Animated atlas: frames to check, e.g. 0,4,7 (default: every frame)");
    cmd->add_option("--json", o->json, "Write the report as JSON to FILE ('-': standard output)");
    cmd->add_option("--diff", o->diff, "Write reference | impostor | error heat map per view to a PNG");
    cmd->add_option("--min-iou", o->thresholds.min_iou,
                    "Fail when a view's silhouette IoU is below I (0 to 1)");
    cmd->add_option(
        "--max-depth-error", o->thresholds.max_depth_error,
        "Fail when a view's 95th-percentile depth error exceeds E (units of the bounding radius)");
    cmd->add_option("--max-normal-error", o->thresholds.max_normal_error_deg,
                    "Fail when a view's median normal error exceeds DEG degrees");
    cmd->add_option("--min-albedo-psnr", o->thresholds.min_albedo_psnr,
                    "Fail when a view's albedo PSNR is below DB");
    cmd->add_option("--min-color-psnr", o->thresholds.min_color_psnr,
                    "Fail when a view's shaded colour PSNR (pixels both cover) is below DB: the error of the "
                    "reflective and translucent modes");
    cmd->add_flag("-q,--quiet", global.quiet, "Print nothing but errors (the exit status still tells)");
    return [o, &global]() {
        ViewOptions& v = o->view;
        v.resolve();
        if (o->views < 0 || o->views > 1000)
            throw libbake::Error(libbake::ErrorCode::Usage, "", "--views must be 1 to 1000");
        std::vector<libbake::ViewDirection> views = v.explicitViews();
        if (views.empty()) views = o->views > 0 ? libbake::evenViews(o->views) : libbake::defaultViews();
        preview::GlContext gl(v.width, v.height);
        if (v.width > gl.maxSize() || v.height > gl.maxSize())
            throw libbake::Error(libbake::ErrorCode::TooLarge, "",
                                 "--size exceeds this OpenGL's limit of " + std::to_string(gl.maxSize()));
        preview::ImpostorRenderer renderer(o->atlas);
        // The mesh, posed as each checked frame was: a glTF clip, a mesh sequence, or a static mesh.
        const int frame_count = renderer.frameCount();
        const nlohmann::json clip = renderer.manifest()["frames"].value("clip", nlohmann::json());
        libbake::FrameSet posed;
        if (frame_count > 1 && clip.value("source", "") == "sequence") {
            posed = libbake::openMeshSequence(o->mesh, {});
        } else if (frame_count > 1) {
            libbake::FrameRequest rq;
            rq.animation = std::to_string(clip.value("index", 0));
            rq.has_range = true;
            rq.start = clip.value("start", 0.0);
            rq.end = clip.value("end", 0.0);
            rq.loop = clip.value("loop", true);
            rq.frames = frame_count;
            posed = libbake::openGltfAnimation(o->mesh, rq);
        } else {
            posed.first = libbake::loadMesh(o->mesh);
        }
        std::vector<int> frame_list;
        if (!o->frames.empty()) {
            std::stringstream ss(o->frames);
            for (std::string item; std::getline(ss, item, ',');) {
                int k = -1;
                try {
                    k = std::stoi(item);
                } catch (const std::exception&) {
                }
                if (k < 0 || k >= frame_count)
                    throw libbake::Error(libbake::ErrorCode::Usage, "",
                                         "--frames: '" + item + "' is not a frame of this atlas (0 to " +
                                             std::to_string(frame_count - 1) + ")");
                frame_list.push_back(k);
            }
        } else {
            for (int k = 0; k < frame_count; ++k) frame_list.push_back(k);
        }
        libbake::LoadedMesh& loaded = posed.first;
        const std::string sha =
            libbake::describeSource(posed.files.empty() ? o->mesh : posed.files.front()).sha1;
        const std::string baked_sha = renderer.manifest().at("source").value("sha1", "");
        if (!global.quiet && sha != baked_sha)
            std::fprintf(stderr,
                         "impostor: warning: %s is not the file the atlas was baked from (SHA-1 differs)\n",
                         o->mesh.c_str());
        // The reference traces in the unit frame of the atlas's bounding sphere (double precision first).
        const glm::dvec3 centre = renderer.center();
        const double radius = renderer.radius();
        const preview::RenderOptions ro = v.render(libbake::readOptics(o->atlas, renderer.manifest()));
        std::vector<libbake::ViewMetrics> metrics;
        std::vector<uint8_t> diff;
        libtrace::Mesh mesh = loaded.mesh;
        for (int k : frame_list) {
            if (k > 0) posed.pose(k, mesh);
            libtrace::Scene scene(mesh, libtrace::Placement{centre, 1.0 / radius, glm::dvec3(0.0)});
            for (const auto& view : views) {
                libtrace::Camera cam = v.camera(view, centre, radius);
                libtrace::Frame ref = libtrace::renderReference(scene, cam, ro.lighting);
                preview::PreviewFrame imp = renderer.render(cam, {preview::Instance{glm::dmat4(1.0), k}}, ro);
                libbake::ViewMetrics m = libbake::compareFrames(ref, imp.frame, radius);
                m.view = view;
                if (frame_count > 1) m.view.name = "frame " + std::to_string(k) + ": " + view.name;
                metrics.push_back(m);
                if (!o->diff.empty()) libbake::diffRow(ref, imp.frame, radius, diff, v.mode != "opaque");
            }
        }
        bool pass = true;
        nlohmann::json report = libbake::verificationReport(metrics, o->thresholds, pass);
        report["mesh"] = o->mesh;
        report["atlas"] = o->atlas;
        report["size"] = {v.width, v.height};
        report["render"] = {{"linear_steps", ro.linear_steps},
                            {"binary_steps", ro.binary_steps},
                            {"filter", ro.smooth     ? "smooth"
                                       : ro.bilinear ? "bilinear"
                                                     : "nearest"},
                            {"mode", v.mode},
                            {"normal_lod", v.normal_lod},
                            {"shadows", ro.shadows},
                            {"fresnel", ro.fresnel},
                            {"environment", v.env.empty() ? "procedural" : v.env},
                            {"distance_radii", v.distance},
                            {"fov", v.fov},
                            {"ortho", v.ortho}};
        if (ro.lighting.translucent) {
            const glm::vec3 a = ro.lighting.absorption;
            report["render"]["ior"] = ro.lighting.ior;
            report["render"]["max_bounces"] = ro.lighting.max_bounces;
            report["render"]["absorption"] = {a.x, a.y, a.z};
        }
        if (!o->diff.empty())
            libbake::writePicture(o->diff, (v.mode != "opaque" ? 4 : 3) * v.width,
                                  v.height * int(metrics.size()), 3, diff);
        if (!o->json.empty()) {
            if (o->json == "-") {
                std::printf("%s\n", report.dump(2).c_str());
            } else {
                std::ofstream f(o->json + ".tmp");
                f << report.dump(2) << "\n";
                f.close();
                if (!f || std::rename((o->json + ".tmp").c_str(), o->json.c_str()) != 0) {
                    std::remove((o->json + ".tmp").c_str());
                    throw libbake::Error(libbake::ErrorCode::OutputFailed, o->json,
                                         "cannot write the report");
                }
            }
        }
        if (!global.quiet && o->json != "-") {
            std::printf("%-26s %7s %9s %9s %9s %9s %9s\n", "view", "IoU", "depth med", "depth p95", "normal",
                        "albedo", "colour");
            for (const auto& m : metrics)
                std::printf("%-26s %7.4f %9.5f %9.5f %8.2f° %6.1f dB %6.1f dB\n", m.view.name.c_str(), m.iou,
                            m.depth_error_median, m.depth_error_p95, m.normal_error_median_deg,
                            m.albedo_psnr_db, m.color_psnr_db);
            const auto& s = report["summary"];
            std::printf(
                "worst: IoU %.4f, depth median %.5f R, p95 %.5f R, normal median %.2f°, albedo PSNR %.1f dB, "
                "colour PSNR %.1f dB (whole picture %.1f dB) -> %s\n",
                s["iou_min"].get<double>(), s["depth_error_median_max"].get<double>(),
                s["depth_error_p95_max"].get<double>(), s["normal_error_median_deg_max"].get<double>(),
                s["albedo_psnr_min"].get<double>(), s["color_psnr_min"].get<double>(),
                s["image_psnr_min"].get<double>(), pass ? "pass" : "FAIL");
        }
        return pass ? 0 : 1;
    };
}

}  // namespace impostor
