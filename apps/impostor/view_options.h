// Camera options shared by `impostor preview` and `impostor verify`, parsed from the command line.
#pragma once

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "libbake/atlas.h"
#include "libbake/verify.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/scene.h"

namespace impostor {

struct ViewOptions {
    std::string size = "512x512";
    std::vector<std::string> views;  // "AZ,EL" in degrees
    std::string eye, target, up = "0,1,0";
    double distance = 3.0;  // in bounding radii, for orbit views
    double fov = 40.0;
    bool ortho = false;
    std::string march = "auto";
    int linear_steps = 16, binary_steps = 8;
    int fetch_budget = 0;     // hierarchical march: fetches per pixel before the fallback (0: none)
    double lod_pixels = 0.5;
    bool lod_on_shells = false;
    double lod_linear_pixels = 16.0;  // hierarchical march: the linear march below this many pixels across
    std::string proxy = "box";        // what each quad covers: the frame's box or the bounding sphere
    std::string occlusion = "on";     // the occluder balls' depth pre-pass
    std::string instance_culling = "on";  // with it: instances the pre-pass would cull whole left out on the CPU
    std::string quad_clip = "on";         // with it: partly hidden instances' quads clipped to where they may show
    std::string dop_clip = "on";          // with --proxy box: the view ray clipped to each frame's 26-DOP too
    std::string layer_storage = "sparse";  // the layers beyond each axis's first four: pages, or whole
    std::string filter = "auto";
    std::string light = "0.4,0.8,0.45";
    bool shadows = false;
    std::string mode = "opaque";
    bool fresnel = false;
    std::string ior;         // translucent: empty = the atlas's optics (glTF), else 1.5
    int max_bounces = 8;     // translucent: surface events per path
    int normal_lod = 0;      // normals from this mip level
    std::string absorption;  // translucent: "S" or "R,G,B" per world unit; empty = the atlas's optics
    std::string env;         // equirectangular environment image; empty = procedural sky and checker
    std::shared_ptr<const libtrace::EnvironmentMap> env_map;  // loaded by resolve()

    void add(CLI::App& cmd, const std::string& default_size);
    int width = 0, height = 0;
    // Checks the values (libbake::Error Usage); call after parsing.
    void resolve();
    // How views become cameras: size, orbit distance, field of view, --eye/--target/--up.
    libpreview::CameraRig rig() const;
    std::vector<libbake::ViewDirection> explicitViews() const;
    // For `atlas`: its optics are the defaults for --ior and --absorption, its axes decide --filter auto.
    libpreview::RenderOptions render(const libbake::Atlas& atlas) const;
    libtrace::ShadingMode shadingMode() const;
    libpreview::LayerStorage layerStorage() const {
        return layer_storage == "dense" ? libpreview::LayerStorage::Dense : libpreview::LayerStorage::Sparse;
    }
};

glm::dvec3 parseVec3(const std::string& s, const std::string& option);

// --size against the GL's framebuffer limit and the memory a render of that size needs, before either is
// allocated (libbake::Error TooLarge).
void checkPictureSize(const ViewOptions& v, const libpreview::GlContext& gl);

}  // namespace impostor
