#include "view_options.h"

#include <cmath>
#include <sstream>

#include "libbake/bake.h"
#include "libbake/environment.h"
#include "libpreview/impostor_renderer.h"
#include "libbake/error.h"
#include "libbake/system.h"

namespace impostor {

namespace {

libbake::Error usage(const std::string& why) {
    return libbake::Error(libbake::ErrorCode::Usage, "", why);
}

// An on/off switch (the renderer's optimisations that leave the picture as it is): the help ends "(on or off)".
void onOff(CLI::App& cmd, const std::string& name, std::string& value, const std::string& help) {
    cmd.add_option(name, value, help + " (on or off)")->check(CLI::IsMember({"on", "off"}))->capture_default_str();
}

std::vector<double> numbers(const std::string& s, char sep, size_t count, const std::string& option) {
    std::vector<double> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, sep);) {
        try {
            size_t used = 0;
            double v = std::stod(item, &used);
            if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
            out.push_back(v);
        } catch (const std::exception&) {
            throw usage(option + ": '" + s + "' is not " + std::to_string(count) + " numbers separated by '" +
                        sep + "'");
        }
    }
    if (out.size() != count)
        throw usage(option + ": '" + s + "' is not " + std::to_string(count) + " numbers separated by '" +
                    sep + "'");
    return out;
}

}  // namespace

glm::dvec3 parseVec3(const std::string& s, const std::string& option) {
    auto v = numbers(s, ',', 3, option);
    return {v[0], v[1], v[2]};
}

void ViewOptions::add(CLI::App& cmd, const std::string& default_size) {
    size = default_size;
    cmd.add_option("--size", size, "Picture size WxH in pixels (1 to the GL limit)")->capture_default_str();
    cmd.add_option("--view", views,
                   "Orbit view AZ,EL in degrees (azimuth about +y from +z, elevation); repeatable");
    cmd.add_option("--eye", eye, "Camera position X,Y,Z (world units), instead of --view");
    cmd.add_option("--target", target, "Point looked at X,Y,Z (default: the bounding sphere's centre)");
    cmd.add_option("--up", up, "Up hint X,Y,Z")->capture_default_str();
    cmd.add_option("--distance", distance, "Orbit distance in bounding radii (above 1)")
        ->capture_default_str();
    cmd.add_option("--fov", fov, "Vertical field of view in degrees (1 to 170)")->capture_default_str();
    cmd.add_flag("--ortho", ortho, "Orthographic projection (the view covers the bounding sphere)");
    cmd.add_option("--march", march,
                   "How rays find the layers: hierarchical (skips empty blocks of the atlas's occupancy "
                   "pyramid and tests every texel column the ray crosses, so no thin part is stepped over), "
                   "linear (the paper's --linear-steps equal steps, then --binary-steps of bisection), or "
                   "auto: hierarchical")
        ->check(CLI::IsMember({"auto", "hierarchical", "linear"}))
        ->capture_default_str();
    cmd.add_option("--linear-steps", linear_steps, "--march linear: steps through the bounding sphere (1 to 1024)")
        ->capture_default_str();
    cmd.add_option("--binary-steps", binary_steps, "Bisection steps where a crossing is bracketed (0 to 64)")
        ->capture_default_str();
    cmd.add_option("--lod-linear-pixels", lod_linear_pixels,
                   "Hierarchical march, far away: impostors whose bounding sphere is at most this many pixels "
                   "across (chosen per instance) are drawn by the linear march with two steps per pixel of its "
                   "diameter (4 to 64) instead of the pyramid walk; 0: never (0 to 4096)")
        ->capture_default_str();
    cmd.add_option("--fetch-budget", fetch_budget,
                   "Hierarchical march, a bounded worst case: once a pixel's march has made N texture fetches, "
                   "the walk descends no further and tests each block the occupancy pyramid does not rule out "
                   "as one segment (the columns under its midpoint); from 2N on, the next such block is the hit at "
                   "its entry (never beyond the surface) and an empty one ends the ray, a miss; 0: no budget "
                   "(0 to 100000)")
        ->capture_default_str();
    cmd.add_option("--proxy", proxy,
                   "What each impostor's quad covers: box (the projection of the frame's box from the manifest's "
                   "frames.list[].bounds, fewer fragments that miss; atlases without bounds draw the sphere's) or "
                   "sphere (the projected bounding sphere's square)")
        ->check(CLI::IsMember({"box", "sphere"}))
        ->capture_default_str();
    onOff(cmd, "--occlusion", occlusion,
          "Occlusion culling (opaque and reflective, several instances): a depth pre-pass draws a ball "
          "inside each instance's solid, and impostor fragments behind such a ball skip their march; "
          "the picture does not change");
    onOff(cmd, "--instance-culling", instance_culling,
          "Several instances (perspective or orthographic): before the draw, the CPU leaves out the instances with no "
          "pixel on screen where they could show and, with --occlusion on, those behind nearer "
          "instances' balls at every such pixel (whose fragments the pre-pass would all cull); the "
          "picture does not change, the fetch counts (--steps) lose those fragments");
    onOff(cmd, "--quad-clip", quad_clip,
          "With --instance-culling on: an instance drawn that nearer ones hide a quarter or more of is "
          "clipped to the rectangle of pixels where the same test finds it may show, so its fragments the "
          "shader would discard are never set up; only rounding moves (a ray grazing an edge may round "
          "the other way)");
    onOff(cmd, "--dop-clip", dop_clip,
          "With --proxy box: each view ray is also clipped to its frame's 26-DOP (the ten slabs across the "
          "box's edges and corners, computed at load from the layers), so rays through the box's empty "
          "corners miss at once and a linear march skips its steps outside it; the picture does not change");
    cmd.add_option("--layer-storage", layer_storage,
                   "How the GPU holds the depth slices beyond each bake axis's first (layers 5 and up), and the "
                   "normals and albedo of every layer: sparse (8 x 8 tiles stored only where some texel has that "
                   "many layers; the duck 78.8 -> 31.1 MiB with PNG maps, 33.8 -> 21.9 with --textures bc, its "
                   "frame on llvmpipe up to 8 % slower) or dense (whole, as before); the picture does not change "
                   "(bilinear reads within a colour value)")
        ->check(CLI::IsMember({"sparse", "dense"}))
        ->capture_default_str();
    cmd.add_option("--lod-pixels", lod_pixels,
                   "Hierarchical march, level of detail by screen footprint: the walk stops descending the "
                   "occupancy pyramid at blocks at most this many pixels wide and tests them whole (where an "
                   "impostor covers few pixels; at verify's sizes a voxel is wider than a pixel and nothing "
                   "changes); 0: every voxel, the exact march (0 to 64)")
        ->capture_default_str();
    cmd.add_flag("--lod-on-shells", lod_on_shells,
                 "Keep --lod-pixels and --lod-linear-pixels on atlases whose open pieces are 1-texel shells "
                 "(open_surfaces.open_triangles > 0), which they otherwise walk to voxels: faster crowds that "
                 "step over the shells at small sizes");
    cmd.add_option("--filter", filter,
                   "Layer texture filtering: nearest, bilinear (the GPU's, across silhouettes too), smooth "
                   "(bilinear only where the 2 x 2 texels hold the same layers), or auto: smooth for "
                   "reflective and translucent, nearest for opaque")
        ->check(CLI::IsMember({"auto", "nearest", "bilinear", "smooth"}))
        ->capture_default_str();
    cmd.add_option("--light", light, "Direction towards the light X,Y,Z (world)")->capture_default_str();
    cmd.add_flag("--shadows", shadows, "Self-shadowing: march from each hit towards the light");
    cmd.add_option("--mode", mode,
                   "opaque; reflective: a mirror tinted by albedo that marches its reflection through the "
                   "volume (one bounce), else samples the environment; translucent: refracts through "
                   "every surface it crosses (Snell, total internal reflection, Beer-Lambert absorption) "
                   "and shows the environment where it leaves")
        ->check(CLI::IsMember({"opaque", "reflective", "translucent"}))
        ->capture_default_str();
    cmd.add_flag("--fresnel", fresnel,
                 "Reflective: Schlick blend (F0 0.04) of the lit surface and its reflection");
    cmd.add_option("--ior", ior,
                   "Translucent: index of refraction inside the solid (above 0; default: the glTF's "
                   "KHR_materials_ior, else 1.5)");
    cmd.add_option("--normal-lod", normal_lod,
                   "Read normals from mip level L (each texel the mean of 2^L x 2^L surface texels; the "
                   "paper's remedy for stray refraction normals, at the price of creases; 0 to 6)")
        ->capture_default_str();
    cmd.add_option("--max-bounces", max_bounces,
                   "Translucent: refractions and total internal reflections per ray (1 to 64)")
        ->capture_default_str();
    cmd.add_option("--absorption", absorption,
                   "Translucent: Beer-Lambert coefficient per world unit, S or R,G,B (default: the glTF's "
                   "KHR_materials_volume attenuation, else 0)");
    cmd.add_option("--env", env,
                   "Equirectangular environment image (any format OpenImageIO reads; 8-bit taken as sRGB) "
                   "for what reflects or leaves the volume; default: a procedural sky and checker floor");
}

void ViewOptions::resolve() {
    auto wh = numbers(size, 'x', 2, "--size");
    if (wh[0] < 1 || wh[1] < 1 || wh[0] != std::floor(wh[0]) || wh[1] != std::floor(wh[1]) || wh[0] > 1e6 ||
        wh[1] > 1e6)
        throw usage("--size " + size + ": width and height must be whole numbers of at least 1");
    width = int(wh[0]);
    height = int(wh[1]);
    for (const std::string& v : views) numbers(v, ',', 2, "--view");
    if (!eye.empty()) parseVec3(eye, "--eye");
    if (!target.empty()) parseVec3(target, "--target");
    if (glm::length(parseVec3(up, "--up")) == 0.0) throw usage("--up must not be zero");
    if (glm::length(parseVec3(light, "--light")) == 0.0) throw usage("--light must not be zero");
    if (!(distance > 1.0) || distance > 1e6) throw usage("--distance must be above 1 (bounding radii)");
    if (!(fov >= 1.0 && fov <= 170.0)) throw usage("--fov must be between 1 and 170 degrees");
    if (linear_steps < 1 || linear_steps > 1024) throw usage("--linear-steps must be between 1 and 1024");
    if (!(lod_linear_pixels >= 0.0 && lod_linear_pixels <= 4096.0))
        throw usage("--lod-linear-pixels must be between 0 and 4096");
    if (fetch_budget < 0 || fetch_budget > 100000) throw usage("--fetch-budget must be between 0 and 100000");
    if (!(lod_pixels >= 0.0 && lod_pixels <= 64.0)) throw usage("--lod-pixels must be between 0 and 64");
    if (binary_steps < 0 || binary_steps > 64) throw usage("--binary-steps must be between 0 and 64");
    if (!ior.empty()) {
        double v = std::nan("");
        try {
            size_t used = 0;
            v = std::stod(ior, &used);
            if (used != ior.size()) v = std::nan("");
        } catch (const std::exception&) {
        }
        if (!(v > 0.0) || !std::isfinite(v) || v > 100.0)
            throw usage("--ior '" + ior +
                        "': the index of refraction must be a number above 0 (at most 100)");
    }
    if (max_bounces < 1 || max_bounces > 64) throw usage("--max-bounces must be between 1 and 64");
    if (normal_lod < 0 || normal_lod > 6) throw usage("--normal-lod must be between 0 and 6");
    if (!absorption.empty()) {
        const bool one = absorption.find(',') == std::string::npos;
        for (double a : numbers(absorption, ',', one ? 1 : 3, "--absorption"))
            if (a < 0.0 || a > 1e9) throw usage("--absorption must be 0 or more per world unit");
    }
    if (!env.empty()) env_map = libbake::loadEnvironment(env);
}

std::vector<libbake::ViewDirection> ViewOptions::explicitViews() const {
    std::vector<libbake::ViewDirection> out;
    for (const std::string& v : views) {
        auto n = numbers(v, ',', 2, "--view");
        out.push_back({v, n[0], n[1]});
    }
    return out;
}

void checkPictureSize(const ViewOptions& v, const libpreview::GlContext& gl) {
    const int limit = gl.maxSize();
    if (v.width > limit || v.height > limit)
        throw libbake::Error(libbake::ErrorCode::TooLarge, "",
                             "--size " + v.size + " exceeds this OpenGL's limit of " + std::to_string(limit));
    const uint64_t need = libpreview::frameBytes(v.width, v.height), have = libbake::availableMemoryBytes();
    if (need > have / 10 * 8)
        throw libbake::Error(libbake::ErrorCode::TooLarge, "",
                             "--size " + v.size + " needs about " + std::to_string(need >> 20) + " MiB to render; " +
                                 std::to_string(have >> 20) + " MiB are available");
}

libpreview::CameraRig ViewOptions::rig() const {
    libpreview::CameraRig r;
    r.width = width;
    r.height = height;
    r.distance = distance;
    r.fov_deg = fov;
    r.ortho = ortho;
    r.up = parseVec3(up, "--up");
    r.has_eye = !eye.empty();
    if (r.has_eye) r.eye = parseVec3(eye, "--eye");
    r.has_target = !target.empty();
    if (r.has_target) r.target = parseVec3(target, "--target");
    if (r.has_eye && r.has_target && r.eye == r.target) throw usage("--eye and --target must differ");
    return r;
}

libtrace::ShadingMode ViewOptions::shadingMode() const {
    libtrace::ShadingMode m = libtrace::ShadingMode::Opaque;
    if (!libtrace::parseShadingMode(mode, m)) throw usage("--mode must be opaque, reflective or translucent");
    return m;
}

libpreview::RenderOptions ViewOptions::render(const libbake::Atlas& atlas) const {
    const libbake::Optics& optics = atlas.optics;
    libpreview::RenderOptions r;
    if (!libpreview::parseMarch(march, r.march)) throw usage("--march must be auto, hierarchical or linear");
    r.linear_steps = linear_steps;
    r.binary_steps = binary_steps;
    r.lod_pixels = float(lod_pixels);
    r.fetch_budget = fetch_budget;
    r.lod_linear_pixels = float(lod_linear_pixels);
    r.lod_on_shells = lod_on_shells;
    r.proxy = proxy == "sphere" ? libpreview::Proxy::Sphere : libpreview::Proxy::Box;
    r.occlusion = occlusion == "on";
    r.instance_culling = instance_culling == "on";
    r.quad_clip = quad_clip == "on";
    r.dop_clip = dop_clip == "on";
    libtrace::Lighting& li = r.lighting;
    li.mode = shadingMode();
    if (!libpreview::parseFilter(filter, li.mode, r.filter, int(atlas.bakes.size())))
        throw usage("--filter must be auto, nearest, bilinear or smooth");
    li.light_dir = glm::vec3(glm::normalize(parseVec3(light, "--light")));
    li.shadows = shadows;
    li.fresnel = fresnel;
    li.max_bounces = max_bounces;
    r.normal_lod = float(normal_lod);
    li.environment_map = env_map;
    li.ior = !ior.empty() ? float(std::stod(ior)) : optics.ior;
    li.absorption = optics.absorption;
    if (!absorption.empty()) {
        const bool one = absorption.find(',') == std::string::npos;
        auto a = numbers(absorption, ',', one ? 1 : 3, "--absorption");
        li.absorption = one ? glm::vec3(float(a[0])) : glm::vec3(float(a[0]), float(a[1]), float(a[2]));
    }
    return r;
}

}  // namespace impostor
