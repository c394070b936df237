// manifest.json: everything an engine needs to draw the atlas, and what the bake measured.
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "libbake/atlas.h"
#include "libbake/error.h"

namespace libbake {

namespace {

nlohmann::json vec3(const glm::dvec3& v) {
    return {v.x, v.y, v.z};
}

std::string isoNow() {
    std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::ostringstream o;
    o << std::put_time(&tm, "%Y-%m-%dT%H:%M:%SZ");
    return o.str();
}

}  // namespace

nlohmann::json makeManifest(const BakeResult& r, const BakeSettings& s, const SourceInfo& src,
                            const nlohmann::json& files, const AtlasLayout& layout) {
    using nlohmann::json;
    const glm::ivec3 uvw = uvwAxes(r.volume.axis);
    const int res = r.stack().resolution;
    json m;
    m["format"] = kManifestFormat;
    m["version"] = kManifestVersion;
    m["generator"] = "impostor 0.1.0";
    m["created"] = isoNow();
    m["source"] = {{"file", std::filesystem::path(src.path).filename().string()},
                   {"path", src.path},
                   {"format", src.format},
                   {"sha1", src.sha1},
                   {"bytes", src.bytes},
                   {"triangles", src.triangles},
                   {"vertices", src.vertices},
                   {"degenerate_triangles", r.stats.degenerate_triangles},
                   {"warnings", src.warnings}};
    if (!src.optics.is_null()) m["optics"] = src.optics;
    m["volume"] = {{"center", vec3(r.volume.sphere.center)},
                   {"radius", r.volume.sphere.radius},
                   {"half_size", r.volume.half_size},
                   {"padding", r.volume.padding},
                   {"to_texture",
                    "t = (p - center) / (2 * half_size) + 0.5, per world axis; then u = t[axes.u], "
                    "v = t[axes.v], w = t[axes.w]"}};
    m["axes"] = {
        {"bake", axisName(uvw.z)}, {"u", axisName(uvw.x)}, {"v", axisName(uvw.y)}, {"w", axisName(uvw.z)}};
    m["resolution"] = res;
    m["texel"] =
        "texel (x, y) holds the ray at u = (x + 0.5) / resolution, v = (y + 0.5) / resolution, "
        "travelling towards +w; row y = 0 is the first row stored in each file";
    m["atlas"] = {{"width", layout.width()}, {"height", layout.height()}};
    json frames = {{"count", int(r.frames.size())},
                   {"grid", {layout.cols, layout.rows}},
                   {"tile_size", layout.tile},
                   {"gutter", layout.gutter},
                   {"layout",
                    "frame k's tile starts at texel ((k % grid[0]) * (tile_size + 2 gutter) + gutter, "
                    "(k / grid[0]) * (tile_size + 2 gutter) + gutter) of each image; sample it at "
                    "(origin + clamp((u, v) * tile_size, 0.5, tile_size - 0.5)) / (atlas width, height)"}};
    if (!src.animation.is_null()) frames["clip"] = src.animation;
    json list = json::array();
    for (size_t k = 0; k < r.frames.size(); ++k) {
        const glm::ivec2 o = layout.origin(int(k));
        json f = {{"index", k},
                  {"time", k < r.frame_times.size() ? r.frame_times[k] : 0.0},
                  {"tile", {o.x, o.y, layout.tile, layout.tile}}};
        if (k < r.frame_stats.size()) {
            const BakeStats& fs = r.frame_stats[k];
            f["statistics"] = {{"covered_texels", fs.covered_texels},
                               {"truncated_texels", fs.truncated_texels},
                               {"max_depth_complexity", fs.max_depth_complexity},
                               {"hits", fs.hits},
                               {"open_surface_hits", fs.open_surface_hits},
                               {"trace_seconds", fs.trace_seconds}};
        }
        list.push_back(f);
    }
    frames["list"] = list;
    m["frames"] = frames;
    m["layers"] = {
        {"count", r.stack().layers},
        {"sentinel", 1.0},
        {"order", "increasing w; layers 2k and 2k+1 are the entry and exit of the k-th solid interval"},
        {"inside", "a point at depth w is inside the solid iff an odd number of layers are less than w"}};
    std::string denc;
    switch (s.depth_format) {
        case DepthFormat::U8:
            denc = "8-bit unsigned normalised PNG: w = value / 255";
            break;
        case DepthFormat::U16:
            denc = "16-bit unsigned normalised PNG: w = value / 65535";
            break;
        case DepthFormat::F16:
            denc = "half-float OpenEXR, channels R, G, B, A (look channels up by name): w = value";
            break;
        case DepthFormat::F32:
            denc = "float OpenEXR, channels R, G, B, A (look channels up by name): w = value";
            break;
    }
    m["maps"] = json::array({"depth"});
    m["maps_dropped"] = json::object();
    m["depth"] = {{"format", depthFormatName(s.depth_format)},
                  {"encoding", denc},
                  {"channels", "R, G, B, A hold the layers listed in `layers` (null: sentinel only)"},
                  {"files", files.value("depth", json::array())}};
    if (r.has_normals) {
        m["maps"].push_back("normal");
        json n = {{"format", normalFormatName(s.normal_format)},
                  {"space",
                   "world axes of the source asset (x, y, z), unit length; entry normals face -w's "
                   "origin side, exit normals face +w"},
                  {"files", files.value("normal", json::array())}};
        if (s.normal_format == NormalFormat::Oct16) {
            n["encoding"] =
                "16-bit PNG; per layer two channels e = value / 65535 * 2 - 1, octahedral map "
                "(n = (e.x, e.y, 1 - |e.x| - |e.y|); where n.z < 0: n.xy = (1 - |n.yx|) * sign(n.xy); "
                "normalise)";
            n["channels"] = "R, G: the first layer listed in `layers`; B, A: the second";
        } else {
            n["encoding"] = "8-bit PNG; n = value / 255 * 2 - 1 per channel, then normalise";
            n["channels"] = "R, G, B: x, y, z of the one layer listed in `layers`";
        }
        m["normal"] = n;
    } else {
        m["maps_dropped"]["normal"] = "not asked for (--maps)";
    }
    if (r.has_albedo) {
        m["maps"].push_back("albedo");
        m["albedo"] = {{"format", "srgb8"},
                       {"encoding",
                        "8-bit PNG, RGB sRGB-encoded base colour (texture x factor x vertex colour), "
                        "A linear base-colour alpha"},
                       {"channels", "R, G, B, A of the one layer listed in `layers`"},
                       {"files", files.value("albedo", json::array())}};
    } else {
        m["maps_dropped"]["albedo"] = s.albedo
                                          ? "the asset has no colour (no texture, vertex colour or factor)"
                                          : "not asked for (--maps)";
    }
    m["open_surfaces"] = {
        {"rule", "thin-shell"},
        {"thickness", r.shell_thickness},
        {"thickness_texels", s.shell_thickness},
        {"description",
         "a crossing the winding counter cannot pair (a back face met from outside, or the crossing that "
         "opens an "
         "interval still open where the ray leaves) becomes a solid shell of `thickness` behind the surface; "
         "intervals thinner than `thickness` are widened to it about their middle"}};
    const BakeStats& st = r.stats;
    m["statistics"] = {{"texels", st.texels},
                       {"covered_texels", st.covered_texels},
                       {"hits", st.hits},
                       {"max_depth_complexity", st.max_depth_complexity},
                       {"depth_complexity_histogram", st.depth_complexity_histogram},
                       {"truncated_texels", st.truncated_texels},
                       {"truncation_rule", "smallest gaps between intervals closed first"},
                       {"open_surface_hits", st.open_surface_hits},
                       {"open_surface_texels", st.open_surface_texels},
                       {"widened_intervals", st.widened_intervals},
                       {"back_face_first_texels", st.back_face_first_texels},
                       {"seconds",
                        {{"volume", st.volume_seconds},
                         {"bvh", st.bvh_seconds},
                         {"axis_probe", st.probe_seconds},
                         {"trace", st.trace_seconds},
                         {"bvh_update", st.bvh_update_seconds},
                         {"pose", st.pose_seconds},
                         {"fill", st.fill_seconds}}}};
    json probes = json::array();
    for (const AxisProbe& p : r.probes)
        probes.push_back({{"axis", axisName(p.axis)},
                          {"resolution", p.resolution},
                          {"covered_texels", p.covered_texels},
                          {"truncated_texels", p.truncated_texels},
                          {"max_depth_complexity", p.max_depth_complexity},
                          {"mean_depth_complexity", p.mean_depth_complexity}});
    m["axis_selection"] = probes;
    m["settings"] = {{"resolution", s.resolution},
                     {"layers", s.layers ? json(s.layers) : json("auto")},
                     {"max_layers", s.max_layers},
                     {"axis", s.axis < 0 ? "auto" : axisName(s.axis)},
                     {"depth_format", depthFormatName(s.depth_format)},
                     {"normal_format", normalFormatName(s.normal_format)},
                     {"shell_thickness_texels", s.shell_thickness},
                     {"padding_texels", s.padding_texels},
                     {"gutter", s.gutter},
                     {"bvh_between_frames", s.refit ? "refit" : "rebuild"}};
    m["bake_seconds"] = r.seconds;
    return m;
}

Optics readOptics(const std::string& dir, const nlohmann::json& m) {
    Optics o;
    if (!m.contains("optics") || m["optics"].is_null()) return o;
    const nlohmann::json& op = m["optics"];
    auto bad = [&](const std::string& why) {
        return Error(ErrorCode::BadAtlas, dir, "manifest optics: " + why);
    };
    if (!op.is_object()) throw bad("not an object");
    if (op.contains("ior")) {
        if (!op["ior"].is_number() || !(op["ior"].get<double>() > 0.0) ||
            !std::isfinite(op["ior"].get<double>()))
            throw bad("ior must be a number above 0");
        o.ior = op["ior"].get<float>();
    }
    if (op.contains("absorption")) {
        const nlohmann::json& a = op["absorption"];
        if (!a.is_array() || a.size() != 3) throw bad("absorption must be three numbers");
        for (int c = 0; c < 3; ++c) {
            if (!a[size_t(c)].is_number() || !(a[size_t(c)].get<double>() >= 0.0) ||
                !std::isfinite(a[size_t(c)].get<double>()))
                throw bad("absorption must be three numbers of 0 or more");
            o.absorption[c] = a[size_t(c)].get<float>();
        }
    }
    return o;
}

nlohmann::json readManifest(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(ErrorCode::BadAtlas, dir, "is not an atlas folder");
    fs::path mp = fs::path(dir) / "manifest.json";
    std::ifstream f(mp);
    if (!f) throw Error(ErrorCode::BadAtlas, mp.string(), "missing or unreadable");
    nlohmann::json m = nlohmann::json::parse(f, nullptr, false);
    if (m.is_discarded() || !m.is_object())
        throw Error(ErrorCode::BadAtlas, mp.string(), "is not valid JSON");
    if (m.value("format", std::string()) != kManifestFormat)
        throw Error(ErrorCode::BadAtlas, mp.string(),
                    std::string("is not a ") + kManifestFormat + " manifest");
    if (!m.contains("version") || !m["version"].is_number_integer() ||
        m["version"].get<int>() != kManifestVersion)
        throw Error(ErrorCode::BadAtlas, mp.string(),
                    "has manifest version " +
                        (m.contains("version") ? m["version"].dump() : std::string("(none)")) +
                        "; this impostor reads version " + std::to_string(kManifestVersion));
    return m;
}

std::string describeManifest(const nlohmann::json& m) {
    std::ostringstream o;
    o << std::setprecision(6);
    try {
        const auto& src = m.at("source");
        o << "Atlas of " << src.value("file", "?") << " (" << src.value("format", "?") << ", "
          << src.value("triangles", 0) << " triangles, sha1 " << src.value("sha1", "?") << ")\n";
        const auto& vol = m.at("volume");
        const auto& c = vol.at("center");
        o << "  volume: bounding sphere centre (" << c[0].get<double>() << ", " << c[1].get<double>() << ", "
          << c[2].get<double>() << "), radius " << vol.value("radius", 0.0) << "; cube half-size "
          << vol.value("half_size", 0.0) << "\n";
        const auto& ax = m.at("axes");
        o << "  baked along " << ax.value("bake", "?") << ": u = " << ax.value("u", "?")
          << ", v = " << ax.value("v", "?") << ", w = " << ax.value("w", "?") << "\n";
        const auto& layers = m.at("layers");
        o << "  " << m.value("resolution", 0) << " x " << m.value("resolution", 0) << " texels, "
          << layers.value("count", 0) << " depth layers (sentinel " << layers.value("sentinel", 1.0) << ")\n";
        if (m.contains("frames") && m["frames"].value("count", 1) > 1) {
            const auto& fr = m["frames"];
            o << "  " << fr.value("count", 1) << " frames in a " << fr["grid"][0].get<int>() << " x "
              << fr["grid"][1].get<int>() << " grid of " << fr.value("tile_size", 0) << "^2 tiles, gutter "
              << fr.value("gutter", 0) << "; atlas " << m["atlas"].value("width", 0) << " x "
              << m["atlas"].value("height", 0);
            if (fr.contains("clip")) o << "; clip " << fr["clip"].dump();
            o << "\n  frame times:";
            for (const auto& f : fr.at("list")) o << " " << f.value("time", 0.0);
            o << "\n";
        }
        o << "  maps:";
        for (const auto& map : m.at("maps")) {
            std::string name = map.get<std::string>();
            o << " " << name;
            if (m.contains(name) && m[name].contains("format"))
                o << " (" << m[name]["format"].get<std::string>() << ")";
        }
        o << "\n";
        const nlohmann::json dropped = m.value("maps_dropped", nlohmann::json::object());
        for (const auto& [name, why] : dropped.items())
            o << "  not written: " << name << ", " << why.get<std::string>() << "\n";
        o << "  files:";
        for (const char* map : {"depth", "normal", "albedo"})
            if (m.contains(map))
                for (const auto& f : m[map].at("files")) o << " " << f.value("file", "?");
        o << "\n";
        const auto& st = m.at("statistics");
        const double texels = double(st.value("texels", 1));
        o << "  covered texels: " << st.value("covered_texels", 0) << " ("
          << 100.0 * double(st.value("covered_texels", 0)) / texels << "%), crossings " << st.value("hits", 0)
          << "\n";
        o << "  depth complexity: max " << st.value("max_depth_complexity", 0)
          << ", histogram (boundaries: texels)";
        const auto& hist = st.at("depth_complexity_histogram");
        for (size_t k = 0; k < hist.size(); ++k)
            if (hist[k].get<uint64_t>()) o << " " << k << ": " << hist[k].get<uint64_t>();
        o << "\n";
        o << "  truncated texels: " << st.value("truncated_texels", 0) << " ("
          << st.value("truncation_rule", "") << ")\n";
        const auto& os = m.at("open_surfaces");
        o << "  open surfaces: rule " << os.value("rule", "?") << " (" << os.value("thickness_texels", 0.0)
          << " texel shells): " << st.value("open_surface_hits", 0) << " crossings in "
          << st.value("open_surface_texels", 0) << " texels; " << st.value("widened_intervals", 0)
          << " thin intervals widened\n";
        if (m.contains("optics") && m["optics"].is_object()) {
            const auto& op = m["optics"];
            o << "  optics (translucent defaults): IOR " << op.value("ior", 1.5);
            if (op.contains("absorption") && op["absorption"].is_array() && op["absorption"].size() == 3)
                o << ", absorption " << op["absorption"][0].get<double>() << ", "
                  << op["absorption"][1].get<double>() << ", " << op["absorption"][2].get<double>()
                  << " per unit";
            if (op.contains("material") && op["material"].is_string())
                o << " (material '" << op["material"].get<std::string>() << "')";
            else
                o << " (no glTF optics: defaults)";
            o << "\n";
        }
        if (m.contains("axis_selection") && !m["axis_selection"].empty()) {
            o << "  axis chosen from trial bakes:";
            for (const auto& p : m["axis_selection"])
                o << " " << p.value("axis", "?") << " (truncated " << p.value("truncated_texels", 0)
                  << ", max complexity " << p.value("max_depth_complexity", 0) << ")";
            o << "\n";
        }
        o << "  baked in " << m.value("bake_seconds", 0.0) << " s on " << m.value("created", "?") << " by "
          << m.value("generator", "?") << "\n";
        const nlohmann::json warnings = src.value("warnings", nlohmann::json::array());
        for (const auto& w : warnings) o << "  source warning: " << w.get<std::string>() << "\n";
    } catch (const nlohmann::json::exception& e) {
        throw Error(ErrorCode::BadAtlas, "manifest.json", std::string("is missing a field: ") + e.what());
    }
    return o.str();
}

}  // namespace libbake
