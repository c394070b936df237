// A glTF asset kept in memory and posed at any time (libbake/gltf_asset.h).
#include "libbake/gltf_asset.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "gltf_document.h"
#include "gltf_reader.h"
#include "libbake/input_file.h"
#include "libbake/system.h"
#include "libbake/error.h"

namespace libbake {

using detail::GltfReader;

namespace {

namespace fs = std::filesystem;

// tinygltf reads buffers and images through these: the input rules (input_file.h) with the asset's own
// folder as the one they may lie in (a buffer uri of "../../../../etc/passwd", or a link out of the folder,
// is not read), regular files only.
bool fileExists(const std::string& file, void*) {
    std::error_code ec;
    return fs::exists(file, ec);  // found, then refused by readFile when it is outside or not a file
}

std::string expandPath(const std::string& file, void*) {
    return file;  // no ~ or $VAR expansion: a path in a file means that path
}

bool readFile(std::vector<unsigned char>* out, std::string* err, const std::string& file, void* folder) {
    InputRules rules;
    rules.what = "glTF buffer or image";
    rules.inside = *static_cast<const std::string*>(folder);
    rules.inside_name = "the asset's folder";
    try {
        const std::string bytes = readInputFile(file, rules);
        out->assign(bytes.begin(), bytes.end());
        return true;
    } catch (const Error& e) {
        if (err) *err += e.describe() + "\n";
        return false;
    }
}

// Images are kept encoded as tinygltf reads them and decoded only when a material uses one (ImageCache): a
// 16000^2 image nothing uses cost 2 GB before.
bool keepEncoded(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes,
                 int size, void*) {
    image->image.assign(bytes, bytes + size);
    image->width = image->height = image->component = image->bits = -1;
    image->as_is = true;  // still encoded
    return true;
}

}  // namespace

struct GltfAsset::Impl {
    tinygltf::Model model;
    std::unique_ptr<detail::ImageCache> images;
    std::string warning;
    std::vector<std::vector<std::pair<AnimationSampler, std::pair<int, std::string>>>> channels;  // per clip
};

GltfAsset::~GltfAsset() = default;

std::unique_ptr<GltfAsset> GltfAsset::open(const std::string& path) {
    std::unique_ptr<GltfAsset> a(new GltfAsset());
    a->path_ = path;
    a->impl_ = std::make_unique<Impl>();
    tinygltf::Model& model = a->impl_->model;
    InputRules rules;
    rules.what = "glTF file";
    const std::string bytes = readInputFile(path, rules);
    const bool glb = fileExtension(path) == "glb";
    detail::checkGltfDocument(detail::gltfJson(bytes, glb, path), path);
    tinygltf::TinyGLTF loader;
    std::string folder = fs::absolute(fs::path(path)).parent_path().string();
    loader.SetFsCallbacks(tinygltf::FsCallbacks{fileExists, expandPath, readFile, nullptr, &folder});
    loader.SetImageLoader(keepEncoded, nullptr);
    std::string err, warn;
    bool ok = false;
    try {
        ok = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                               unsigned(bytes.size()), folder)
                 : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), folder);
    } catch (const std::exception& e) {
        err = e.what();
    }
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        throw Error(ErrorCode::InputCorrupt, path,
                    "not a valid glTF 2.0 file: " + (err.empty() ? "parse failed" : err));
    }
    a->impl_->images = std::make_unique<detail::ImageCache>(model, path);
    a->impl_->warning = warn;
    // Animations: read and check every sampler once.
    LoadedMesh scratch;
    GltfReader reader(path, model, scratch);
    for (size_t ai = 0; ai < model.animations.size(); ++ai) {
        const tinygltf::Animation& an = model.animations[ai];
        AnimationClipInfo info;
        info.name = an.name;
        info.start = 1e300;
        info.end = -1e300;
        std::vector<std::pair<AnimationSampler, std::pair<int, std::string>>> list;
        for (const tinygltf::AnimationChannel& ch : an.channels) {
            if (ch.sampler < 0 || size_t(ch.sampler) >= an.samplers.size())
                throw Error(ErrorCode::InputCorrupt, path,
                            "animation " + std::to_string(ai) + ": a channel's sampler does not exist");
            if (ch.target_node < 0 || size_t(ch.target_node) >= model.nodes.size())
                continue;  // no target: ignored
            const std::string& p = ch.target_path;
            if (p != "translation" && p != "rotation" && p != "scale" && p != "weights") continue;
            const tinygltf::AnimationSampler& gs = an.samplers[size_t(ch.sampler)];
            AnimationSampler smp;
            smp.interpolation = gs.interpolation == "STEP"          ? Interpolation::Step
                                : gs.interpolation == "CUBICSPLINE" ? Interpolation::CubicSpline
                                                                    : Interpolation::Linear;
            int nc = 0;
            const std::string what =
                "animation " + std::to_string(ai) + " sampler " + std::to_string(ch.sampler);
            smp.times = reader.floats(gs.input, 1, 1, nc, what + " input");
            smp.values = reader.floats(gs.output, 1, 4, nc, what + " output");
            if (smp.times.empty()) throw Error(ErrorCode::InputCorrupt, path, what + ": no keyframes");
            for (size_t k = 1; k < smp.times.size(); ++k)
                if (!(smp.times[k] > smp.times[k - 1]))
                    throw Error(ErrorCode::InputCorrupt, path, what + ": keyframe times must increase");
            const size_t per_key = smp.interpolation == Interpolation::CubicSpline ? 3 : 1;
            if (smp.values.size() % (smp.times.size() * per_key) != 0)
                throw Error(ErrorCode::InputCorrupt, path,
                            what + ": output count does not match the keyframes");
            smp.components = int(smp.values.size() / (smp.times.size() * per_key));
            const int want = p == "rotation" ? 4 : p == "weights" ? -1 : 3;
            if (want > 0 && smp.components != want)
                throw Error(ErrorCode::InputCorrupt, path,
                            what + ": " + p + " needs " + std::to_string(want) + " components");
            info.start = std::min(info.start, double(smp.times.front()));
            info.end = std::max(info.end, double(smp.times.back()));
            list.push_back({smp, {ch.target_node, p}});
        }
        info.channels = list.size();
        if (list.empty()) info.start = info.end = 0.0;
        a->clips_.push_back(info);
        a->impl_->channels.push_back(std::move(list));
    }
    return a;
}

int GltfAsset::findClip(const std::string& key) const {
    for (size_t i = 0; i < clips_.size(); ++i)
        if (clips_[i].name == key) return int(i);
    try {
        size_t used = 0;
        int i = std::stoi(key, &used);
        if (used == key.size() && i >= 0 && size_t(i) < clips_.size()) return i;
    } catch (const std::exception&) {
    }
    std::string list;
    for (size_t i = 0; i < clips_.size(); ++i)
        list +=
            (i ? ", " : "") + std::to_string(i) + (clips_[i].name.empty() ? "" : " " + quotedWord(clips_[i].name));
    throw Error(ErrorCode::Usage, path_,
                "has no animation " + quotedWord(key) + (clips_.empty() ? " (it has no animations)" : "; it has: " + list));
}

Pose GltfAsset::pose(int clip, double t) const {
    Pose pose;
    if (clip < 0 || size_t(clip) >= impl_->channels.size()) return pose;
    for (const auto& [smp, target] : impl_->channels[size_t(clip)]) {
        const auto& [node, path] = target;
        std::vector<double> v = sampleAnimation(smp, t, path == "rotation");
        NodePose& np = pose[node];
        if (path == "translation") {
            np.has_translation = true;
            np.translation = glm::dvec3(v[0], v[1], v[2]);
        } else if (path == "rotation") {
            np.has_rotation = true;
            np.rotation = glm::dquat(v[3], v[0], v[1], v[2]);
        } else if (path == "scale") {
            np.has_scale = true;
            np.scale = glm::dvec3(v[0], v[1], v[2]);
        } else {
            np.weights = v;
        }
    }
    return pose;
}

LoadedMesh GltfAsset::mesh(const Pose* pose) const {
    LoadedMesh out;
    out.format = fileExtension(path_);
    if (!impl_->warning.empty()) out.warnings.push_back(impl_->warning);
    GltfReader(path_, impl_->model, out, pose, impl_->images.get()).run();
    return out;
}

}  // namespace libbake
