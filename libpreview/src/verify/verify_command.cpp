// verifyWithCommand: another renderer's pictures of an atlas (an engine's port; web/render.mjs --verify)
// compared with the real mesh by verify's metrics, views and frames (impostor verify --draw-command).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "libbake/encoding.h"
#include "libbake/error.h"
#include "libpreview/verify_atlas.h"

namespace libpreview {

namespace {

namespace fs = std::filesystem;

struct Shot {
    libtrace::Camera camera;
    int frame;
};

// A word for /bin/sh, single-quoted.
std::string shellQuoted(const std::string& word) {
    std::string out = "'";
    for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

// What the command is asked to draw: cameras.json's contents (docs/cli.md, verify --draw-command).
nlohmann::json request(const libbake::Atlas& atlas, const std::vector<Shot>& shots, const VerifyOptions& vo,
                       const std::string& environment) {
    nlohmann::json cams = nlohmann::json::array();
    for (const Shot& s : shots) {
        const libtrace::Camera& c = s.camera;
        cams.push_back({{"frame", s.frame},
                        {"eye", {c.eye.x, c.eye.y, c.eye.z}},
                        {"target", {c.target.x, c.target.y, c.target.z}},
                        {"up", {c.up.x, c.up.y, c.up.z}},
                        {"fov_deg", c.fov_deg},
                        {"ortho", c.ortho},
                        {"ortho_height", c.ortho_height},
                        {"width", c.width},
                        {"height", c.height},
                        {"near", c.near_plane},
                        {"far", c.far_plane}});
    }
    bool ignored = true;
    const libtrace::Lighting& li = vo.render.lighting;
    nlohmann::json r = {
        {"atlas", fs::absolute(atlas.dir).string()},
        {"picture", {{"file", "view_K.f32 (K from 0, as cameras lists them)"},
                     {"pixel", "12 float32, little-endian, rows from the top: covered (0 or 1), distance from the "
                               "eye (world), world normal (3), linear albedo (4), sRGB-encoded colour (3, the "
                               "background or environment where not covered)"}}},
        {"render", verifyReport(VerifyResult{}, vo, libbake::Thresholds{}, ignored)["render"]},
        {"lighting", {{"light_dir", {li.light_dir.x, li.light_dir.y, li.light_dir.z}}, {"ambient", li.ambient}}},
        {"background", {vo.render.background.r, vo.render.background.g, vo.render.background.b}},
        {"cameras", cams}};
    r["render"]["environment"] = environment;
    return r;
}

void runCommand(const std::string& command, const fs::path& json, const fs::path& dir) {
    std::fflush(nullptr);
    const int status = std::system((command + " " + shellQuoted(json.string()) + " " + shellQuoted(dir.string())).c_str());
    if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw libbake::Error(libbake::ErrorCode::CommandFailed, "",
                             "--draw-command '" + libbake::printable(command) + "' " +
                                 (status != -1 && WIFEXITED(status)
                                      ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                      : std::string("did not exit normally")));
}

// Picture `file` for `cam`: a regular file of exactly kCommandPictureFloats float32 a pixel, all finite.
PreviewFrame readPicture(const fs::path& file, const libtrace::Camera& cam) {
    const size_t n = size_t(cam.width) * size_t(cam.height), bytes = n * kCommandPictureFloats * sizeof(float);
    std::error_code ec;
    const bool regular = fs::is_regular_file(file, ec);  // not a FIFO or a device the command left there
    const uintmax_t size = regular ? fs::file_size(file, ec) : 0;
    if (!regular || ec || size != bytes)
        throw libbake::Error(libbake::ErrorCode::CommandFailed, file.string(),
                             "--draw-command wrote " +
                                 (!regular || ec ? std::string("no picture") : std::to_string(size) + " bytes") +
                                 " here; " + std::to_string(bytes) + " expected (" + std::to_string(cam.width) + " x " +
                                 std::to_string(cam.height) + " x 12 float32)");
    std::vector<float> px(n * kCommandPictureFloats);
    std::ifstream in(file, std::ios::binary);
    in.read(reinterpret_cast<char*>(px.data()), std::streamsize(bytes));
    if (!in) throw libbake::Error(libbake::ErrorCode::CommandFailed, file.string(), "cannot read the picture");
    PreviewFrame f;
    f.frame.resize(cam.width, cam.height);
    f.rgba.assign(n * 4, 255);
    for (size_t i = 0; i < n; ++i) {
        const float* p = &px[i * kCommandPictureFloats];
        if (!std::all_of(p, p + kCommandPictureFloats, [](float v) { return std::isfinite(v); }))
            throw libbake::Error(libbake::ErrorCode::CommandFailed, file.string(),
                                 "--draw-command wrote a value that is not a finite number");
        for (int c = 0; c < 3; ++c) {
            const float s = std::clamp(p[9 + c], 0.0f, 1.0f);
            f.frame.color[i][c] = libbake::srgbToLinear(s);
            f.rgba[i * 4 + size_t(c)] = libbake::toUnorm8(s);
        }
        if (p[0] < 0.5f) continue;
        f.frame.covered[i] = 1;
        f.frame.distance[i] = p[1];
        f.frame.normal[i] = glm::vec3(p[2], p[3], p[4]);
        f.frame.albedo[i] = glm::vec4(p[5], p[6], p[7], p[8]);
    }
    return f;
}

// The renderer's name where the command wrote DIR/renderer.json ({"renderer": "..."}), else "".
std::string rendererNamed(const fs::path& file) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return "";
    std::ifstream said(file);
    const nlohmann::json r = nlohmann::json::parse(said, nullptr, false);
    return r.is_object() && r.contains("renderer") && r["renderer"].is_string()
               ? libbake::printable(r["renderer"].get<std::string>())
               : "";
}

}  // namespace

CommandVerifyResult verifyWithCommand(const libbake::Atlas& atlas, const libbake::FrameSet& posed, VerifyOptions vo,
                                      const std::string& command, const std::string& environment, bool quiet) {
    ReferenceCache references;  // traced once, in the first pass
    vo.references = &references;
    const bool diff = vo.diff;
    vo.diff = false;
    std::vector<Shot> shots;
    VerifySubject subject;
    subject.name = atlas.dir;
    subject.center = atlas.center;
    subject.radius = atlas.radius;
    subject.frame_count = atlas.frameCount();
    subject.draw = [&](const libtrace::Camera& cam, int k, const RenderOptions&) {
        shots.push_back({cam, k});
        PreviewFrame f;
        f.frame.resize(cam.width, cam.height);
        return f;
    };
    verifySubject(subject, posed, vo);  // the cameras, in the order the second pass asks for them

    std::string pattern = (fs::temp_directory_path() / "impostor-verify-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
        throw libbake::Error(libbake::ErrorCode::OutputFailed, pattern, "cannot make a temporary folder");
    const fs::path dir(pattern);
    struct Cleanup {
        fs::path dir;
        ~Cleanup() {
            std::error_code ec;
            fs::remove_all(dir, ec);
        }
    } cleanup{dir};
    const fs::path json = dir / "cameras.json";
    {
        std::ofstream f(json);
        f << request(atlas, shots, vo, environment).dump(2) << "\n";
        if (!f) throw libbake::Error(libbake::ErrorCode::OutputFailed, json.string(), "cannot write the cameras");
    }
    if (!quiet)
        std::fprintf(stderr, "impostor: verify: %zu pictures to draw with: %s\n", shots.size(),
                     libbake::printable(command).c_str());
    runCommand(command, json, dir);

    size_t next = 0;
    subject.draw = [&](const libtrace::Camera& cam, int k, const RenderOptions&) {
        if (next >= shots.size() || shots[next].frame != k || shots[next].camera.eye != cam.eye)
            throw libbake::Error(libbake::ErrorCode::Internal, "", "verify asked for another camera the second time");
        return readPicture(dir / ("view_" + std::to_string(next++) + ".f32"), cam);
    };
    vo.diff = diff;
    CommandVerifyResult out;
    out.result = verifySubject(subject, posed, vo);
    out.renderer = rendererNamed(dir / "renderer.json");
    return out;
}

}  // namespace libpreview
