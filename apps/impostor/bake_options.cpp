#include "bake_options.h"

#include <cmath>
#include <sstream>

#include "libbake/error.h"

namespace impostor {

namespace {

libbake::Error usage(const std::string& why) {
    return libbake::Error(libbake::ErrorCode::Usage, "", why);
}

}  // namespace

void BakeOptions::resolve() {
    BakeOptions& o = *this;
    libbake::BakeSettings& s = o.settings;
    if (o.layers == "auto") {
        s.layers = 0;
    } else {
        try {
            size_t used = 0;
            s.layers = std::stoi(o.layers, &used);
            if (used != o.layers.size() || s.layers == 0) throw std::invalid_argument(o.layers);  // 0 is not auto
        } catch (const std::exception&) {
            throw usage("--layers must be auto or an even count from 2 to 64, not " + libbake::quoted(o.layers));
        }
    }
    s.axis = o.axis == "x" ? 0 : o.axis == "y" ? 1 : o.axis == "z" ? 2 : -1;
    if (!libbake::parseAxes(o.axes, s))
        throw usage("--axes must be auto, 1, 2, 3 or a list of distinct axes like x,z, not '" + o.axes + "'");
    s.normals = s.albedo = false;
    std::stringstream list(o.maps);
    for (std::string item; std::getline(list, item, ',');) {
        if (item == "depth") continue;  // always written
        if (item == "normal")
            s.normals = true;
        else if (item == "albedo")
            s.albedo = true;
        else
            throw usage("--maps: unknown map '" + item + "' (choose from depth, normal, albedo)");
    }
    if (!libbake::parseDepthFormat(o.depth_format, s.depth_format))
        throw usage("--depth-format must be u8, u16, f16 or f32");
    if (!libbake::parseNormalFormat(o.normal_format, s.normal_format))
        throw usage("--normal-format must be xyz8 or oct16");
    if (!o.time_range.empty()) {
        const auto comma = o.time_range.find(',');
        try {
            if (comma == std::string::npos) throw std::invalid_argument("");
            o.frames.start = std::stod(o.time_range.substr(0, comma));
            o.frames.end = std::stod(o.time_range.substr(comma + 1));
            o.frames.has_range = true;
        } catch (const std::exception&) {
            throw usage("--time-range must be START,END in seconds, not '" + o.time_range + "'");
        }
    }
    o.frames.loop = !o.no_loop;
    libbake::checkFrameRequest(o.frames);
    s.refit = !o.rebuild_bvh;
    if (s.gutter < 0 || s.gutter > 64) throw usage("--gutter must be 0 to 64 texels");
    if (!libbake::parseCompression(o.compression, s.png_compression))
        throw usage("--compression must be fast, default or small");
    s.reproducible = o.reproducible;
}


void addSettingOptions(CLI::App& cmd, BakeOptions& o) {
    cmd.add_option("--resolution", o.settings.resolution, "Texels per side of each layer texture (1 to 16384)")
        ->capture_default_str();
    cmd.add_option(
           "--layers", o.layers,
           "Depth layers: auto (the depth complexity the asset has, in pairs, capped by --max-layers) or an "
           "even count from 2 to 64")
        ->capture_default_str();
    cmd.add_option("--max-layers", o.settings.max_layers, "Cap for --layers auto (even, 2 to 64)")
        ->capture_default_str();
    cmd.add_option("--axis", o.axis,
                    "Bake axis: auto (fewest truncated texels, then lowest depth complexity), x, y or z")
        ->check(CLI::IsMember({"auto", "x", "y", "z"}))
        ->capture_default_str();
    // The share auto accepts is BakeSettings' (one place); the help quotes it.
    const std::string limit = std::to_string(int(std::lround(100.0 * libbake::BakeSettings{}.low_density_limit)));
    cmd.add_option("--axes", o.axes,
                   "Bake axes (a Layered Depth Cube): auto (add axes while more than " + limit +
                       "% of what a view along x, y or z sees would be sampled at less than half density), 1 (one "
                       "axis, --axis), 2, 3, or a list like x,z (the first primary)")
        ->capture_default_str();
    cmd.add_option(
           "--maps", o.maps,
           "Comma-separated maps: depth (always), normal, albedo (written only when the asset has colour)")
        ->capture_default_str();
    cmd.add_option("--depth-format", o.depth_format, "Depth encoding: u8, u16 (PNG), f16, f32 (OpenEXR)")
        ->check(CLI::IsMember({"u8", "u16", "f16", "f32"}))
        ->capture_default_str();
    cmd.add_option("--normal-format", o.normal_format,
                    "Normal encoding: oct16 (2 layers per RGBA16 PNG) or xyz8")
        ->check(CLI::IsMember({"xyz8", "oct16"}))
        ->capture_default_str();
    cmd.add_option("--shell-thickness", o.settings.shell_thickness,
                    "Thickness in texels given to open surfaces and paper-thin parts (above 0, at most 64)")
        ->capture_default_str();
    cmd.add_option("--padding", o.settings.padding_texels,
                    "Empty texels between the bounding sphere and the cube faces (1 or more)")
        ->capture_default_str();
    cmd.add_option("--animation", o.frames.animation,
                    "Bake an animation: the glTF clip by name or index (frames then default to 30 fps)");
    cmd.add_option("--frames", o.frames.frames, "Frames over the clip (1 to 4096)")
        ->check(CLI::Range(1, 4096));
    cmd.add_option("--fps", o.frames.fps, "Frames per second over the clip, instead of --frames");
    cmd.add_option("--time-range", o.time_range, "START,END in seconds (default: the clip's keyframes)");
    cmd.add_flag("--no-loop", o.no_loop,
                  "Sample [start, end] with both ends (default: a loop, [start, end))");
    cmd.add_option("--sequence-fps", o.frames.sequence_fps,
                    "Time between the files of a mesh sequence (INPUT with %d, or a .txt list of files)")
        ->capture_default_str();
    cmd.add_option("--gutter", o.settings.gutter, "Empty texels around each frame's tile (0 to 64)")
        ->capture_default_str();
    cmd.add_flag("--rebuild-bvh", o.rebuild_bvh, "Rebuild the BVH for every frame instead of refitting it");
    cmd.add_option("--compression", o.compression,
                   "PNG compression: fast (zlib level 1), default (zlib's default, level 6) or small (level 9); "
                   "fast writes in 0.62x the time of level 6 for 1.14x the bytes (the README's table)")
        ->check(CLI::IsMember({"fast", "default", "small"}))
        ->capture_default_str();
    cmd.add_flag("--reproducible", o.reproducible,
                 "Leave times and dates out of the manifest: the same input and options give the same bytes");
}

}  // namespace impostor
