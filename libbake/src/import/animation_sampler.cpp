// glTF animation samplers: LINEAR (slerp for rotations), STEP, CUBICSPLINE (glTF 2.0, Appendix C).
#include <algorithm>
#include <cmath>

#include "libbake/animation_sampler.h"

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace libbake {

std::vector<double> sampleAnimation(const AnimationSampler& s, double t, bool rotation) {
    const size_t n = s.times.size(), c = size_t(s.components);
    const bool cubic = s.interpolation == Interpolation::CubicSpline;
    // Value of keyframe k (for CUBICSPLINE the middle of in-tangent, value, out-tangent).
    auto value = [&](size_t k, size_t part) {
        std::vector<double> v(c);
        const size_t base = cubic ? (k * 3 + part) * c : k * c;
        for (size_t i = 0; i < c; ++i) v[i] = s.values[base + i];
        return v;
    };
    auto normalised = [&](std::vector<double> v) {
        if (rotation && c == 4) {
            double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
            if (len > 0.0)
                for (double& x : v) x /= len;
        }
        return v;
    };
    if (n == 0) return std::vector<double>(c, 0.0);
    if (t <= s.times.front() || n == 1) return normalised(value(0, 1));
    if (t >= s.times.back()) return normalised(value(n - 1, 1));
    const size_t k = size_t(std::upper_bound(s.times.begin(), s.times.end(), float(t)) - s.times.begin()) - 1;
    const double t0 = s.times[k], t1 = s.times[k + 1], dt = t1 - t0, u = (t - t0) / dt;
    if (s.interpolation == Interpolation::Step) return normalised(value(k, 1));
    if (cubic) {
        // glTF 2.0, Appendix C: p(u) = (2u^3 - 3u^2 + 1) v_k + dt (u^3 - 2u^2 + u) b_k
        //                             + (-2u^3 + 3u^2) v_k+1 + dt (u^3 - u^2) a_k+1
        const auto vk = value(k, 1), bk = value(k, 2), vk1 = value(k + 1, 1), ak1 = value(k + 1, 0);
        const double u2 = u * u, u3 = u2 * u;
        std::vector<double> p(c);
        for (size_t i = 0; i < c; ++i)
            p[i] = (2 * u3 - 3 * u2 + 1) * vk[i] + dt * (u3 - 2 * u2 + u) * bk[i] +
                   (-2 * u3 + 3 * u2) * vk1[i] + dt * (u3 - u2) * ak1[i];
        return normalised(p);
    }
    const auto a = value(k, 1), b = value(k + 1, 1);
    if (rotation && c == 4) {
        glm::dquat qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
        if (glm::dot(qa, qb) < 0.0) qb = -qb;  // the shortest arc
        glm::dquat q = glm::normalize(glm::slerp(qa, qb, u));
        return {q.x, q.y, q.z, q.w};
    }
    std::vector<double> p(c);
    for (size_t i = 0; i < c; ++i) p[i] = a[i] + (b[i] - a[i]) * u;
    return p;
}

}  // namespace libbake
