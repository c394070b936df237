// impostor preview ATLAS_DIR -o out.png [camera options] [--instances N] [--contact-sheet K] [--depth FILE]
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <memory>
#include <random>

#include "commands.h"
#include "gl_context.h"
#include "impostor_renderer.h"
#include "libbake/error.h"
#include "libbake/verify.h"
#include "view_options.h"

namespace impostor {

namespace {

struct PreviewOptions {
    std::string atlas, output, depth;
    ViewOptions view;
    int instances = 1;
    unsigned seed = 1;
    int contact_sheet = 0;
    int frame = -1;
    double time = -1.0;
    std::string animate;
};

// N impostors on a jittered grid, random orientation and scale (seeded), centred on the world origin.
std::vector<preview::Instance> scatter(int n, unsigned seed, const glm::dvec3& centre, double radius,
                                       double& extent) {
    std::vector<preview::Instance> out;
    if (n <= 1) {
        out.push_back({glm::dmat4(1.0)});
        extent = radius;
        return out;
    }
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int side = int(std::ceil(std::sqrt(double(n))));
    const double spacing = 2.4 * radius;
    for (int i = 0; i < n; ++i) {
        glm::dvec3 p((i % side - (side - 1) * 0.5) * spacing, 0.0, (i / side - (side - 1) * 0.5) * spacing);
        p += glm::dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * (0.4 * radius);
        // Uniform random rotation (Shoemake).
        double a = u(rng), b = u(rng) * 2.0 * M_PI, c = u(rng) * 2.0 * M_PI;
        glm::dquat q(std::sqrt(a) * std::cos(c), std::sqrt(1 - a) * std::sin(b),
                     std::sqrt(1 - a) * std::cos(b), std::sqrt(a) * std::sin(c));
        double s = 0.7 + 0.6 * u(rng);
        glm::dmat4 m = glm::translate(glm::dmat4(1.0), p) * glm::mat4_cast(q) *
                       glm::scale(glm::dmat4(1.0), glm::dvec3(s)) * glm::translate(glm::dmat4(1.0), -centre);
        out.push_back({m, 0});
    }
    extent = std::sqrt(2.0) * side * spacing * 0.5 + 1.3 * radius;
    return out;
}

void checkPicturePath(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path dir = fs::absolute(fs::path(path), ec).parent_path();
    if (!fs::is_directory(dir, ec))
        throw libbake::Error(libbake::ErrorCode::OutputFailed, path, "its folder does not exist");
    if (!OIIO::ImageOutput::create(path))
        throw libbake::Error(libbake::ErrorCode::OutputFailed, path, "no image writer for this file type");
}

}  // namespace

std::function<int()> addPreviewCommand(CLI::App& app, GlobalOptions& global) {
    auto o = std::make_shared<PreviewOptions>();
    CLI::App* cmd =
        app.add_subcommand("preview", "Render an atlas the way a game draws it (OpenGL, headless)");
    cmd->add_option("atlas", o->atlas, "Atlas folder")->required();
    cmd->add_option("-o,--output", o->output, "Picture to write (PNG, or any format OpenImageIO writes)");
    o->view.add(*cmd, "512x512");
    cmd->add_option("--instances", o->instances,
                    "Impostors to scatter with random orientation and scale (1 to 100000)")
        ->capture_default_str();
    cmd->add_option("--seed", o->seed, "Random seed for --instances")->capture_default_str();
    cmd->add_option(
        "--contact-sheet", o->contact_sheet,
        "Render K views (straight down, straight up, grazing, then around) into one labelled grid (1 to 64)");
    cmd->add_option("--depth", o->depth, "Also write the window depth as a float OpenEXR");
    cmd->add_option("--frame", o->frame, "Animated atlas: the frame to show (0 to frames - 1)");
    cmd->add_option(
        "--time", o->time,
        "Animated atlas: the time in seconds (wraps around the clip); with --instances each instance "
        "adds its own random offset so a herd does not move in lockstep");
    cmd->add_option(
        "--animate", o->animate,
        "Animated atlas: write every frame as DIR/frame_NNNN.png, a contact sheet DIR/frames.png and, "
        "where OpenImageIO writes GIF, DIR/animation.gif");
    cmd->add_flag("-q,--quiet", global.quiet, "Print nothing but errors");
    return [o, &global]() {
        ViewOptions& v = o->view;
        v.resolve();
        if (o->instances < 1 || o->instances > 100000)
            throw libbake::Error(libbake::ErrorCode::Usage, "", "--instances must be 1 to 100000");
        if (o->contact_sheet < 0 || o->contact_sheet > 64)
            throw libbake::Error(libbake::ErrorCode::Usage, "", "--contact-sheet must be 1 to 64");
        if (o->output.empty() && o->animate.empty())
            throw libbake::Error(libbake::ErrorCode::Usage, "", "give -o FILE (or --animate DIR)");
        if (!o->output.empty()) checkPicturePath(o->output);
        if (!o->depth.empty()) checkPicturePath(o->depth);
        preview::GlContext gl(v.width, v.height);
        const int limit = gl.maxSize();
        if (v.width > limit || v.height > limit)
            throw libbake::Error(
                libbake::ErrorCode::TooLarge, "",
                "--size " + v.size + " exceeds this OpenGL's limit of " + std::to_string(limit));
        preview::ImpostorRenderer renderer(o->atlas);
        double extent = 0.0;
        const auto instances = scatter(o->instances, o->seed, renderer.center(), renderer.radius(), extent);
        // One impostor: orbit its bounding sphere. Many: orbit the sphere around the whole scatter.
        const glm::dvec3 centre = o->instances > 1 ? glm::dvec3(0.0) : renderer.center();
        const double frame_radius = o->instances > 1 ? extent : renderer.radius();
        const preview::RenderOptions ro = v.render(libbake::readOptics(o->atlas, renderer.manifest()));
        if (o->frame >= renderer.frameCount())
            throw libbake::Error(libbake::ErrorCode::Usage, "",
                                 "--frame " + std::to_string(o->frame) + ": the atlas has " +
                                     std::to_string(renderer.frameCount()) + " frame(s)");
        // Frames per instance: a fixed --frame, or --time plus each instance's own offset in the clip.
        std::vector<preview::Instance> shown = instances;
        {
            std::mt19937 rng(o->seed + 7);
            std::uniform_real_distribution<double> u(0.0, 1.0);
            const double period =
                renderer.frameCount() > 1
                    ? (renderer.frameTime(renderer.frameCount() - 1) - renderer.frameTime(0)) *
                          renderer.frameCount() / (renderer.frameCount() - 1)
                    : 0.0;
            for (auto& in : shown) {
                const double offset = shown.size() > 1 ? u(rng) * period : 0.0;
                if (o->frame >= 0)
                    in.frame = o->frame;
                else if (o->time >= 0.0)
                    in.frame = renderer.frameAt(o->time + offset);
                else
                    in.frame = shown.size() > 1 ? renderer.frameAt(offset) : 0;
            }
        }
        if (!o->animate.empty()) {
            namespace fs = std::filesystem;
            std::error_code ec;
            // Everything is written into a temporary folder beside DIR and moved in once complete.
            const fs::path target = fs::absolute(fs::path(o->animate), ec).lexically_normal();
            const fs::path work =
                target.parent_path() / (target.filename().string() + ".tmp-" + std::to_string(getpid()));
            fs::remove_all(work, ec);
            fs::create_directories(work, ec);
            if (ec)
                throw libbake::Error(libbake::ErrorCode::OutputFailed, o->animate,
                                     "cannot create folder: " + ec.message());
            try {
                auto views = v.explicitViews();
                libbake::ViewDirection view =
                    views.empty() ? libbake::ViewDirection{"default", 30.0, 20.0} : views.front();
                const int n = renderer.frameCount();
                const int cols = int(std::ceil(std::sqrt(double(n)))), rows = (n + cols - 1) / cols;
                std::vector<uint8_t> sheet(size_t(cols * v.width) * size_t(rows * v.height) * 3, 10);
                std::vector<std::vector<uint8_t>> pictures;
                for (int k = 0; k < n; ++k) {
                    std::vector<preview::Instance> at = instances;
                    for (auto& in : at) in.frame = k;
                    preview::PreviewFrame f = renderer.render(v.camera(view, centre, frame_radius), at, ro);
                    char name[64];
                    std::snprintf(name, sizeof name, "frame_%04d.png", k);
                    libbake::writePicture((work / name).string(), v.width, v.height, 4, f.rgba);
                    std::vector<uint8_t> cell(size_t(v.width) * size_t(v.height) * 3);
                    for (size_t i = 0; i < cell.size() / 3; ++i)
                        for (int c = 0; c < 3; ++c) cell[i * 3 + size_t(c)] = f.rgba[i * 4 + size_t(c)];
                    pictures.push_back(cell);
                    char label[64];
                    std::snprintf(label, sizeof label, "frame %d, t %.3f s", k, renderer.frameTime(k));
                    libbake::drawLabel(cell, v.width, v.height, 6, std::max(14, v.height / 18) + 4, label,
                                       std::max(10, v.height / 18));
                    for (int y = 0; y < v.height; ++y)
                        std::copy_n(&cell[size_t(y) * size_t(v.width) * 3], size_t(v.width) * 3,
                                    &sheet[(size_t((k / cols) * v.height + y) * size_t(cols * v.width) +
                                            size_t((k % cols) * v.width)) *
                                           3]);
                }
                libbake::writePicture((work / "frames.png").string(), cols * v.width, rows * v.height, 3,
                                      sheet);
                const double fps =
                    n > 1 ? (n - 1) / std::max(1e-6, renderer.frameTime(n - 1) - renderer.frameTime(0)) : 1.0;
                const bool gif = libbake::writeAnimation((work / "animation.gif").string(), v.width, v.height,
                                                         pictures, fps);
                fs::create_directories(target, ec);
                for (const auto& e : fs::directory_iterator(work)) {
                    if (ec) break;
                    fs::rename(e.path(), target / e.path().filename(), ec);
                }
                if (ec)
                    throw libbake::Error(libbake::ErrorCode::OutputFailed, o->animate,
                                         "cannot move the frames into place: " + ec.message());
                fs::remove_all(work, ec);
                if (!global.quiet)
                    std::printf("%s: %d frames as PNG, frames.png%s\n", o->animate.c_str(), n,
                                gif ? ", animation.gif" : " (no GIF writer)");
                if (o->output.empty()) return 0;
            } catch (...) {
                fs::remove_all(work, ec);
                throw;
            }
        }

        if (o->contact_sheet > 0) {
            const auto views = libbake::contactSheetViews(o->contact_sheet);
            const int cols = int(std::ceil(std::sqrt(double(views.size())))),
                      rows = (int(views.size()) + cols - 1) / cols;
            const int W = cols * v.width, H = rows * v.height;
            std::vector<uint8_t> sheet(size_t(W) * size_t(H) * 3, 10);
            for (size_t k = 0; k < views.size(); ++k) {
                preview::PreviewFrame f =
                    renderer.render(v.camera(views[k], centre, frame_radius), instances, ro);
                std::vector<uint8_t> cell(size_t(v.width) * size_t(v.height) * 3);
                for (size_t i = 0; i < size_t(v.width) * size_t(v.height); ++i)
                    for (int c = 0; c < 3; ++c) cell[i * 3 + size_t(c)] = f.rgba[i * 4 + size_t(c)];
                char label[128];
                std::snprintf(label, sizeof label, "%s%saz %.0f, el %.0f", views[k].name.c_str(),
                              views[k].name.empty() ? "" : ": ", views[k].azimuth_deg,
                              views[k].elevation_deg);
                libbake::drawLabel(cell, v.width, v.height, 6, std::max(14, v.height / 18) + 4, label,
                                   std::max(10, v.height / 18));
                const int cx = int(k) % cols, cy = int(k) / cols;
                for (int y = 0; y < v.height; ++y)
                    std::copy_n(&cell[size_t(y) * size_t(v.width) * 3], size_t(v.width) * 3,
                                &sheet[(size_t(cy * v.height + y) * size_t(W) + size_t(cx * v.width)) * 3]);
            }
            libbake::writePicture(o->output, W, H, 3, sheet);
            if (!global.quiet)
                std::printf("%s: contact sheet of %zu views, %d x %d\n", o->output.c_str(), views.size(), W,
                            H);
            return 0;
        }
        auto views = v.explicitViews();
        libbake::ViewDirection view =
            views.empty() ? libbake::ViewDirection{"default", 30.0, 20.0} : views.front();
        preview::PreviewFrame f = renderer.render(v.camera(view, centre, frame_radius), shown, ro);
        if (!o->depth.empty()) {
            namespace fs = std::filesystem;
            std::string tmp = o->depth + ".tmp-exr";
            auto out = OIIO::ImageOutput::create(o->depth);
            OIIO::ImageSpec spec(v.width, v.height, 1, OIIO::TypeDesc::FLOAT);
            spec.channelnames = {"Z"};
            if (!out || !out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, f.depth.data()) ||
                !out->close()) {
                std::error_code ec;
                fs::remove(tmp, ec);
                throw libbake::Error(libbake::ErrorCode::OutputFailed, o->depth,
                                     "cannot write the depth image");
            }
            std::error_code ec;
            fs::rename(tmp, o->depth, ec);
            if (ec) {
                fs::remove(tmp, ec);
                throw libbake::Error(libbake::ErrorCode::OutputFailed, o->depth,
                                     "cannot rename the depth image into place");
            }
        }
        // The picture last: a failed depth image leaves neither behind.
        libbake::writePicture(o->output, v.width, v.height, 4, f.rgba);
        if (!global.quiet) {
            uint64_t covered = 0;
            for (uint8_t c : f.frame.covered) covered += c;
            std::printf("%s: %d x %d, %d instance%s, %llu pixels covered, %.1f ms (%s)\n", o->output.c_str(),
                        v.width, v.height, o->instances, o->instances == 1 ? "" : "s",
                        (unsigned long long)covered, f.seconds * 1e3, gl.renderer().c_str());
        }
        return 0;
    };
}

}  // namespace impostor
