// glTF animation samplers (glTF 2.0 section 3.11): keyframes and their interpolation.
#pragma once

#include <vector>

namespace libbake {

enum class Interpolation { Linear, Step, CubicSpline };

// One animation sampler: keyframe times and values (`components` floats per value; CUBICSPLINE stores
// in-tangent, value, out-tangent per keyframe).
struct AnimationSampler {
    std::vector<float> times;
    std::vector<float> values;
    int components = 1;
    Interpolation interpolation = Interpolation::Linear;
};

// The sampler's value at time t (seconds): the first value before the first key, the last after the last.
// `rotation`: unit quaternions (x, y, z, w), LINEAR by slerp along the shortest arc, results normalised.
std::vector<double> sampleAnimation(const AnimationSampler& s, double t, bool rotation);

}  // namespace libbake
