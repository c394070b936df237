// impostor preview ATLAS_DIR -o out.png [camera options] [--instances N] [--contact-sheet K] [--depth FILE]
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "libbake/atomic_write.h"
#include "libbake/error.h"
#include "libbake/load_mesh.h"
#include "libbake/pictures.h"
#include "libbake/verify.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/mesh_renderer.h"
#include "libpreview/scene.h"
#include "view_options.h"

namespace impostor {

namespace {

struct PreviewOptions {
    std::string atlas, output, depth, steps;
    std::string levels;     // --levels FILE: the march's level of detail per pixel
    std::string triangles;  // --triangles MESH: draw the mesh's triangles instead of the impostors
    int ring = 0;           // --ring N: the paper's showcase, N instances in a ring around a planet
    bool planet = false;    // --planet: the planet the ring circles, as triangles
    bool all_targets = false;  // --all-targets: the verification targets too (--steps and --levels need them)
    int steps_scale = 0;  // --steps-scale: the heat map's top; 0 = the picture's most
    ViewOptions view;
    int instances = 1;
    unsigned seed = 1;
    int contact_sheet = 0;
    static constexpr int kUnset = std::numeric_limits<int>::min();
    int frame = kUnset;  // kUnset: not given
    double time = -std::numeric_limits<double>::infinity();  // -inf: not given
    bool hasTime() const { return time != -std::numeric_limits<double>::infinity(); }
    std::string animate;
};

void checkPicturePath(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path dir = fs::absolute(fs::path(path), ec).parent_path();
    if (!fs::is_directory(dir, ec))
        throw libbake::Error(libbake::ErrorCode::OutputFailed, path, "its folder does not exist");
    if (fs::is_directory(path, ec))
        throw libbake::Error(libbake::ErrorCode::OutputFailed, path, "is a folder: give a picture's file name");
    if (!OIIO::ImageOutput::create(path))
        throw libbake::Error(libbake::ErrorCode::OutputFailed, path, "no image writer for this file type");
}


// --steps: the march's texture fetches per pixel as a heat map (logarithmic, 1 to the most), labelled, and
// the mean and most over the pixels impostor fragments ran on.
void writeStepsMap(const std::string& path, const libpreview::PreviewFrame& f, const ViewOptions& v,
                   const libpreview::RenderOptions& ro, uint32_t scale, const GlobalOptions& global) {
    uint64_t sum = 0, pixels = 0;
    uint32_t most = 0;
    for (uint32_t n : f.fetches)
        if (n > 0) sum += n, ++pixels, most = std::max(most, n);
    const uint32_t top = scale > 0 ? scale : std::max(most, 1u);
    std::vector<uint8_t> rgb = libbake::heatMap(f.fetches, v.width, v.height, top);
    const double mean = pixels ? double(sum) / double(pixels) : 0.0;
    char label[160];
    // The march as drawn: the level of detail's settings where they apply (0 and 0: the exact walk).
    char march[80];
    if (ro.march == libpreview::March::Linear)
        std::snprintf(march, sizeof march, "linear %d + %d", ro.linear_steps, ro.binary_steps);
    else if (ro.lod_pixels <= 0.0f && ro.lod_linear_pixels <= 0.0f)
        std::snprintf(march, sizeof march, "exact walk");
    else
        std::snprintf(march, sizeof march, "walk, lod %.2g px, linear < %.0f px", ro.lod_pixels, ro.lod_linear_pixels);
    const bool culled = libpreview::occlusionApplies(ro);
    std::snprintf(label, sizeof label, "%s%s: fetches/pixel mean %.1f, max %u (1 to %u, log)", march,
                  culled ? ", occlusion" : "", mean, most, top);
    const int size = std::clamp(v.height / 32, 10, 18);
    libbake::drawLabel(rgb, v.width, v.height, 6, size + 4, label, size);
    libbake::writePicture(path, v.width, v.height, 3, rgb);
    uint64_t fragments = 0, drawn = 0;  // fragments that ran (hit or miss), and pixels an impostor covers
    for (uint32_t n : f.fragments) fragments += n;
    for (uint8_t c : f.frame.covered) drawn += c;
    if (!global.quiet)
        std::printf("%s: texture fetches per pixel: mean %.1f, max %u over %llu pixels; %llu fragments ran, %.2f per "
                    "pixel covered\n",
                    path.c_str(), mean, most, (unsigned long long)pixels, (unsigned long long)fragments,
                    drawn ? double(fragments) / double(drawn) : 0.0);
}

// --levels: each pixel an impostor covers coloured by the pyramid level its view ray's march stopped at
// (RenderOptions::lod_pixels: 0 voxels, the exact march; L: blocks of 2^L voxels), over the picture darkened,
// labelled with the share of covered pixels at each level.
void writeLevelsMap(const std::string& path, const libpreview::PreviewFrame& f, const ViewOptions& v,
                    double lod_pixels, double lod_linear_pixels, const GlobalOptions& global) {
    // Levels 0 to 6, 7 and above, and the linear march (lod_linear_pixels).
    static const uint8_t palette[9][3] = {{70, 110, 230}, {40, 190, 90},   {230, 220, 40},
                                          {240, 140, 30}, {220, 40, 40},   {200, 40, 200},
                                          {255, 255, 255}, {128, 128, 128}, {40, 210, 220}};
    const size_t n = size_t(v.width) * size_t(v.height);
    std::vector<uint8_t> rgb(n * 3);
    uint64_t count[9] = {}, covered = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!f.frame.covered[i] || i >= f.levels.size() || f.levels[i] == libpreview::kNoLevel) {
            for (int c = 0; c < 3; ++c) rgb[i * 3 + size_t(c)] = uint8_t(f.rgba[i * 4 + size_t(c)] / 4);
            continue;
        }
        const int level = f.levels[i] == libpreview::kLinearLevel ? 8 : std::min<int>(f.levels[i], 7);
        ++count[level], ++covered;
        // The level's colour, shaded by the picture's brightness so shapes stay readable.
        const double shade = 0.45 + 0.55 * (f.rgba[i * 4] + f.rgba[i * 4 + 1] + f.rgba[i * 4 + 2]) / (3.0 * 255.0);
        for (int c = 0; c < 3; ++c) rgb[i * 3 + size_t(c)] = uint8_t(std::lround(palette[level][c] * shade));
    }
    char head[96];
    std::snprintf(head, sizeof head, "march level (lod-pixels %.2f, lod-linear-pixels %.0f):", lod_pixels, lod_linear_pixels);
    std::string label = head;
    for (int l = 0; l < 9; ++l)
        if (count[l] > 0) {
            char part[48];
            const double share = 100.0 * double(count[l]) / double(std::max<uint64_t>(covered, 1));
            if (l == 8) std::snprintf(part, sizeof part, " linear %.1f%%", share);
            else std::snprintf(part, sizeof part, " L%d%s %.1f%%", l, l == 7 ? "+" : "", share);
            label += part;
        }
    const int size = std::clamp(v.height / 32, 10, 18);
    libbake::drawLabel(rgb, v.width, v.height, 6, size + 4, label, size);
    libbake::writePicture(path, v.width, v.height, 3, rgb);
    if (!global.quiet) std::printf("%s: %s over %llu pixels\n", path.c_str(), label.c_str(), (unsigned long long)covered);
}

void checkOptions(const PreviewOptions& o) {
    if (o.instances < 1 || o.instances > 100000)
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--instances must be 1 to 100000");
    if (o.contact_sheet < 0 || o.contact_sheet > 64)
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--contact-sheet must be 1 to 64");
    if (o.output.empty() && o.animate.empty())
        throw libbake::Error(libbake::ErrorCode::Usage, "", "give -o FILE (or --animate DIR)");
    if (o.frame != PreviewOptions::kUnset && o.frame < 0)
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--frame must be 0 or more");
    if (o.hasTime() && !std::isfinite(o.time))
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--time must be a finite number of seconds");
    if (!o.animate.empty()) {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (fs::exists(o.animate, ec) && (!fs::is_directory(o.animate, ec) ||
                                          (!fs::is_empty(o.animate, ec) && !fs::exists(fs::path(o.animate) / "frames.png", ec))))
            throw libbake::Error(libbake::ErrorCode::OutputFailed, o.animate,
                                 "exists and is not an empty folder or an earlier --animate folder; refusing to replace it");
    }
    if (o.ring < 0 || o.ring > 1000000) throw libbake::Error(libbake::ErrorCode::Usage, "", "--ring must be 1 to 1000000");
    if (o.ring > 0 && (o.instances > 1 || o.contact_sheet > 0 || !o.animate.empty()))
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--ring places its own instances: not with --instances, "
                                                            "--contact-sheet or --animate");
    if (o.planet && o.ring == 0) throw libbake::Error(libbake::ErrorCode::Usage, "", "--planet needs --ring");
    if (!o.triangles.empty() && (o.contact_sheet > 0 || !o.animate.empty() || !o.steps.empty() || o.output.empty()))
        throw libbake::Error(libbake::ErrorCode::Usage, "",
                             "--triangles draws one picture (-o FILE): not with --contact-sheet, --animate or --steps");
    checkDistinctOutputs({{"-o", &o.output}, {"--depth", &o.depth}, {"--steps", &o.steps}, {"--levels", &o.levels}},
                         {{"mesh", &o.triangles}, {"environment image", &o.view.env}});
    if (!o.output.empty()) checkPicturePath(o.output);
    if (!o.depth.empty()) checkPicturePath(o.depth);
    if (!o.steps.empty()) {
        if (o.output.empty() || o.contact_sheet > 0)
            throw libbake::Error(libbake::ErrorCode::Usage, "", "--steps maps one view: give -o FILE, not --contact-sheet");
        checkPicturePath(o.steps);
    }
    if (!o.levels.empty()) {
        if (o.output.empty() || o.contact_sheet > 0 || !o.triangles.empty())
            throw libbake::Error(libbake::ErrorCode::Usage, "",
                                 "--levels maps one view of the impostors: give -o FILE, not --contact-sheet or --triangles");
        checkPicturePath(o.levels);
    }
    if (o.steps_scale < 0 || o.steps_scale > 1000000)
        throw libbake::Error(libbake::ErrorCode::Usage, "", "--steps-scale must be 0 to 1000000");
}

// What every picture of one run shares: the renderer, the instances and the camera's sphere.
struct Stage {
    libpreview::ImpostorRenderer& renderer;
    std::vector<libpreview::Instance> instances;
    glm::dvec3 centre;
    double radius;
    libpreview::CameraRig rig;
    libpreview::RenderOptions render;
    libtrace::Camera camera(const libbake::ViewDirection& v) const { return rig.camera(v, centre, radius); }
};

libbake::ViewDirection firstView(const ViewOptions& v) {
    const auto views = v.explicitViews();
    return views.empty() ? libbake::ViewDirection{"default", 30.0, 20.0} : views.front();
}

// Every frame as DIR/frame_NNNN.png, a labelled contact sheet DIR/frames.png and DIR/animation.gif, written
// into a temporary folder that replaces DIR when complete.
void writeAnimationFolder(const PreviewOptions& o, const Stage& st, const GlobalOptions& global) {
    const libbake::Atlas& atlas = st.renderer.atlas();
    const int n = atlas.frameCount();
    const int w = st.rig.width, h = st.rig.height;
    bool gif = false;
    libbake::writeFolderAtomically(o.animate, [&](const std::filesystem::path& work) {
        libbake::PictureGrid sheet(n, w, h);
        std::vector<std::vector<uint8_t>> pictures;
        for (int k = 0; k < n; ++k) {
            std::vector<libpreview::Instance> at = st.instances;
            for (auto& in : at) in.frame = k;
            const libpreview::PreviewFrame f = st.renderer.render(st.camera(firstView(o.view)), at, st.render);
            char name[64], label[64];
            std::snprintf(name, sizeof name, "frame_%04d.png", k);
            libbake::writePicture((work / name).string(), w, h, 4, f.rgba);
            pictures.push_back(libbake::dropAlpha(f.rgba));
            std::snprintf(label, sizeof label, "frame %d, t %.3f s", k, atlas.frameTime(k));
            sheet.place(k, f.rgba, 4, label);
        }
        sheet.write((work / "frames.png").string());
        const double fps = n > 1 ? (n - 1) / std::max(1e-6, atlas.frameTime(n - 1) - atlas.frameTime(0)) : 1.0;
        gif = libbake::writeAnimation((work / "animation.gif").string(), w, h, pictures, fps);
    });
    if (!global.quiet)
        std::printf("%s: %d frames as PNG, frames.png%s\n", o.animate.c_str(), n,
                    gif ? ", animation.gif" : " (no GIF writer)");
}

void writeContactSheet(const PreviewOptions& o, const Stage& st, const GlobalOptions& global) {
    const auto views = libbake::contactSheetViews(o.contact_sheet);
    libbake::PictureGrid sheet(int(views.size()), st.rig.width, st.rig.height);
    for (size_t k = 0; k < views.size(); ++k) {
        const libpreview::PreviewFrame f = st.renderer.render(st.camera(views[k]), st.instances, st.render);
        char label[128];
        std::snprintf(label, sizeof label, "%s%saz %.0f, el %.0f", views[k].name.c_str(),
                      views[k].name.empty() ? "" : ": ", views[k].azimuth_deg, views[k].elevation_deg);
        sheet.place(int(k), f.rgba, 4, label);
    }
    sheet.write(o.output);
    if (!global.quiet)
        std::printf("%s: contact sheet of %zu views, %d x %d\n", o.output.c_str(), views.size(), sheet.width(),
                    sheet.height());
}

int runPreview(PreviewOptions& o, const GlobalOptions& global) {
    ViewOptions& v = o.view;
    v.resolve();
    checkOptions(o);
    // The pictures are drawn into framebuffer objects: the context's own buffer can stay small.
    libpreview::GlContext gl(16, 16, global.gl);
    checkPictureSize(v, gl);
    libpreview::ImpostorRenderer renderer(o.atlas, v.layerStorage());
    const libbake::Atlas& atlas = renderer.atlas();
    checkOutsideAtlas({{"-o", &o.output}, {"--depth", &o.depth}, {"--steps", &o.steps}, {"--levels", &o.levels}}, atlas);
    if (o.frame >= atlas.frameCount())
        throw libbake::Error(libbake::ErrorCode::Usage, "",
                             "--frame " + std::to_string(o.frame) + ": the atlas has " +
                                 std::to_string(atlas.frameCount()) + " frame(s)");
    double extent = 0.0;
    const bool many = o.instances > 1 || o.ring > 0;
    Stage st{renderer,
             o.ring > 0 ? libpreview::ringInstances(o.ring, o.seed, atlas.center, atlas.radius, extent)
                        : libpreview::scatterInstances(o.instances, o.seed, atlas.center, atlas.radius, extent),
             // One impostor: orbit its bounding sphere. Many: orbit the sphere around the whole scatter.
             many ? glm::dvec3(0.0) : atlas.center, many ? extent : atlas.radius, v.rig(), v.render(atlas)};
    // The ring: each instance at its own random phase of an animated clip, unless a frame is given.
    if (o.ring > 0 && o.frame == PreviewOptions::kUnset && !o.hasTime()) o.time = 0.0;
    if (!o.animate.empty()) {
        writeAnimationFolder(o, st, global);
        if (o.output.empty()) return 0;
    }
    if (o.contact_sheet > 0) {
        writeContactSheet(o, st, global);
        return 0;
    }
    // Frames per instance: a fixed --frame, or --time plus each instance's own offset in the clip.
    libpreview::assignFrames(st.instances, atlas, o.frame == PreviewOptions::kUnset ? -1 : o.frame, o.hasTime(), o.time,
                             o.seed);
    st.render.count_fetches = !o.steps.empty();
    // What a game draws, the colour and the depth (the port's shader), unless a picture needs the others.
    st.render.colour_only = !o.all_targets && o.steps.empty() && o.levels.empty();
    libpreview::PreviewFrame f;
    if (!o.triangles.empty()) {
        // The same scene as triangles: the mesh, placed by the atlas's volume, every instance as it is.
        const libbake::LoadedMesh mesh = libbake::loadMesh(o.triangles);
        libpreview::MeshRenderer triangles(mesh.mesh, atlas.center);
        // With --instance-culling on, less the instances the impostors' culling leaves out (MeshRenderer::render
        // with the impostors: an engine that culls its instances alike).
        const libtrace::Camera cam = st.camera(firstView(v));
        triangles.render(cam, st.instances, st.render, renderer);  // warm-up (buffers, shader)
        f = triangles.render(cam, st.instances, st.render, renderer);
    } else {
        // A warm-up draw first, as the triangles get (the same shader variant and textures; the GL compiles its
        // code for them on the first draw: the Fox --axes 1 162 ms first, 142 after), so the frame time printed
        // is the one a game sees every frame. One instance: at 8 x 8 pixels. Several: the frame itself, since
        // instance culling at 8 x 8 leaves out nearly every instance and the first full draw then paid for
        // what the small one had not drawn (20 000 scattered asteroids, orthographic: 505-521 ms timed after
        // an 8 x 8 warm-up, 429-432 after a full one, 426-439 without culling).
        libtrace::Camera warm = st.camera(firstView(v));
        if (st.instances.size() <= 1) warm.width = warm.height = 8;
        renderer.render(warm, st.instances, st.render);
        f = renderer.render(st.camera(firstView(v)), st.instances, st.render);
    }
    double planet_ms = 0.0;
    if (o.planet) {
        // The planet as triangles at the ring's centre, composited by depth.
        libpreview::MeshRenderer globe(libpreview::globe(libpreview::kPlanetRadius * atlas.radius), glm::dvec3(0.0));
        const std::vector<libpreview::Instance> at_origin = {libpreview::Instance{}};
        globe.render(st.camera(firstView(v)), at_origin, st.render);  // warm-up
        const libpreview::PreviewFrame g = globe.render(st.camera(firstView(v)), at_origin, st.render);
        libpreview::compositeByDepth(f, g);
        planet_ms = g.seconds * 1e3;
    }
    // The depth image and the heat map first: a failed one leaves no picture behind.
    if (!o.depth.empty()) libbake::writeDepthImage(o.depth, v.width, v.height, f.depth);
    if (!o.steps.empty()) writeStepsMap(o.steps, f, v, st.render, uint32_t(o.steps_scale), global);
    if (!o.levels.empty()) writeLevelsMap(o.levels, f, v, st.render.lod_pixels, st.render.lod_linear_pixels, global);
    libbake::writePicture(o.output, v.width, v.height, 4, f.rgba);
    if (!global.quiet) {
        uint64_t covered = 0;
        for (uint8_t c : f.frame.covered) covered += c;
        const int count = o.ring > 0 ? o.ring : o.instances;
        std::printf("%s: %d x %d, %d instance%s%s%s, %llu pixels covered, %.1f ms (timer query %.1f ms; %s)",
                    o.output.c_str(), v.width, v.height, count, count == 1 ? "" : "s", o.ring > 0 ? " in a ring" : "",
                    o.triangles.empty() ? "" : " as triangles", (unsigned long long)covered, f.seconds * 1e3,
                    f.gpu_seconds * 1e3,
                    st.render.colour_only ? "colour and depth only, as a game draws" : "every verification target");
        if (f.cull_seconds > 0.0)  // the culling ran (several instances), whether or not it left any out
            std::printf(" (of which %.1f ms on the CPU leaving out %zu of %zu instances: %zu off screen, %zu hidden)",
                        f.cull_seconds * 1e3, f.culled_off_screen + f.culled_hidden, f.instances, f.culled_off_screen,
                        f.culled_hidden);
        if (o.planet) std::printf(" (the planet's triangles %.1f ms more)", planet_ms);
        std::printf(" (%s)\n", gl.renderer().c_str());
    }
    return 0;
}

}  // namespace

std::function<int()> addPreviewCommand(CLI::App& app, GlobalOptions& global) {
    auto o = std::make_shared<PreviewOptions>();
    CLI::App* cmd =
        app.add_subcommand("preview", "Render an atlas the way a game draws it (OpenGL, headless)");
    cmd->add_option("atlas", o->atlas, "Atlas folder")->required();
    cmd->add_option("-o,--output", o->output, "Picture to write (PNG, or any format OpenImageIO writes)")->check(notAnOption());
    o->view.add(*cmd, "512x512");
    cmd->add_option("--instances", o->instances,
                    "Impostors to scatter with random orientation and scale (1 to 100000)")
        ->capture_default_str();
    cmd->add_option("--seed", o->seed, "Random seed for --instances")->capture_default_str();
    cmd->add_option(
        "--contact-sheet", o->contact_sheet,
        "Render K views (straight down, straight up, grazing, then around) into one labelled grid (1 to 64)");
    cmd->add_option("--depth", o->depth, "Also write the window depth as a float OpenEXR");
    cmd->add_option("--steps", o->steps,
                    "Also write a heat map of the march's texture fetches per pixel (depth slices and pyramid "
                    "blocks, every instance's fragments summed; logarithmic, labelled with the mean and most)");
    cmd->add_option("--steps-scale", o->steps_scale,
                    "The --steps map's top in fetches (0: the picture's most), so that maps of two runs compare")
        ->capture_default_str();
    cmd->add_option("--levels", o->levels,
                    "Also write a picture of the march's level of detail per pixel (--lod-pixels: 0 every voxel, "
                    "L blocks of 2^L voxels tested whole), labelled with the share of pixels at each level");
    cmd->add_flag("--all-targets", o->all_targets,
                  "Draw the verification targets too (distance, normal, albedo, flags: the preview's shader with "
                  "IMPOSTOR_INSTRUMENT 1), as verify, --steps and --levels do; by default the timed draw writes "
                  "the colour and the depth only, with the shader a port compiles, so its frame time is what a "
                  "game pays (the picture is the same byte for byte)");
    cmd->add_option("--triangles", o->triangles,
                    "Draw MESH (the atlas's source) as instanced indexed triangles instead of the impostors: the "
                    "same instances, camera and opaque lighting, to compare frame times (vertex colours and "
                    "base colour factors; textures are not sampled; frame 0 of an animation); with "
                    "--instance-culling on, less the instances the impostors' culling leaves out");
    auto number = [](double v) { return std::to_string(int(v)); };
    cmd->add_option("--ring", o->ring,
                    "The paper's showcase: N instances (1 to 1000000) in a ring " + number(libpreview::kRingInner) +
                        " to " + number(libpreview::kRingOuter) +
                        " bounding radii around the origin, random orientation, scale 0.5 to 1.5 and (animated "
                        "atlases) phase");
    cmd->add_flag("--planet", o->planet,
                  "With --ring: a planet of radius " + number(libpreview::kPlanetRadius) +
                      " bounding radii at the ring's centre, drawn as triangles and composited by depth");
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
    addGlOption(*cmd, global);
    return [o, &global]() { return runPreview(*o, global); };
}

}  // namespace impostor
