// A glTF asset kept in memory so it can be posed again and again: node TRS animation, skins and morph
// target weights sampled over a clip (glTF 2.0 section 3.11, LINEAR / STEP / CUBICSPLINE samplers).
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "libbake/animation_sampler.h"
#include "libbake/load_mesh.h"

namespace libbake {

// What an animation sets on a node at one instant; unset parts keep the node's own values.
struct NodePose {
    bool has_translation = false, has_rotation = false, has_scale = false;
    glm::dvec3 translation{0.0};
    glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
    glm::dvec3 scale{1.0};
    std::vector<double> weights;  // morph target weights of the node's mesh (empty: the mesh's defaults)
};
using Pose = std::map<int, NodePose>;  // by node index

struct AnimationClipInfo {
    std::string name;    // may be empty in the file
    double start = 0.0;  // earliest keyframe time
    double end = 0.0;    // latest keyframe time
    size_t channels = 0;
};

class GltfAsset {
  public:
    // Reads and checks the file (libbake::Error as loadMesh does).
    static std::unique_ptr<GltfAsset> open(const std::string& path);
    ~GltfAsset();

    const std::vector<AnimationClipInfo>& clips() const { return clips_; }
    // A clip by name or by index ("0", "1", ...); Error (Usage) listing the clips the file has otherwise.
    int findClip(const std::string& name_or_index) const;
    // Every channel of `clip` sampled at time t.
    Pose pose(int clip, double t) const;
    // The mesh in world space in `pose` (nullptr: the file's rest pose). The topology is the same for every
    // pose: only positions and normals move.
    LoadedMesh mesh(const Pose* pose = nullptr) const;
    const std::string& path() const { return path_; }

    struct Impl;

  private:
    GltfAsset() = default;
    std::string path_;
    std::unique_ptr<Impl> impl_;
    std::vector<AnimationClipInfo> clips_;
};

}  // namespace libbake
