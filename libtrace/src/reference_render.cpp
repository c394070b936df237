#include "libtrace/reference_render.h"

#include <cmath>

#include "libtrace/shading.h"
#include "libtrace/tiles.h"

namespace libtrace {

const char* shadingModeName(ShadingMode mode) {
    switch (mode) {
        case ShadingMode::Opaque:
            return "opaque";
        case ShadingMode::Reflective:
            return "reflective";
        case ShadingMode::Translucent:
            return "translucent";
    }
    return "opaque";
}

bool parseShadingMode(const std::string& name, ShadingMode& mode) {
    for (ShadingMode m : {ShadingMode::Opaque, ShadingMode::Reflective, ShadingMode::Translucent})
        if (name == shadingModeName(m)) {
            mode = m;
            return true;
        }
    return false;
}

glm::vec3 shade(const glm::vec3& albedo, const glm::vec3& normal, const Lighting& l) {
    return glsl::lambert(albedo, normal, glm::normalize(l.light_dir), l.ambient);
}

glm::vec3 environment(glm::vec3 d) {
    return glsl::proceduralEnvironment(d);
}

glm::vec3 EnvironmentMap::sample(glm::vec3 d) const {
    if (width < 1 || height < 1 || texels.size() != size_t(width) * size_t(height)) return glm::vec3(0.0f);
    const glm::vec2 uv = glsl::equirectUv(d);
    const float u = uv.x, v = uv.y;
    // GL_LINEAR: texel centres at (i + 0.5) / size; u repeats, v clamps to the edge texels.
    const float x = u * float(width) - 0.5f, y = v * float(height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const float ax = x - fx, ay = y - fy;
    auto at = [&](int i, int j) {
        i = ((i % width) + width) % width;
        j = glm::clamp(j, 0, height - 1);
        return texels[size_t(j) * size_t(width) + size_t(i)];
    };
    const int i0 = int(fx), j0 = int(fy);
    return glm::mix(glm::mix(at(i0, j0), at(i0 + 1, j0), ax),
                    glm::mix(at(i0, j0 + 1), at(i0 + 1, j0 + 1), ax), ay);
}

glm::vec3 environment(const glm::vec3& dir, const Lighting& l) {
    return l.environment_map ? l.environment_map->sample(dir) : environment(dir);
}

glm::vec3 translucentColor(const glm::vec3& tint, const TranslucentPath& p, const Lighting& l) {
    return tint * glm::exp(-l.absorption * p.inside) * environment(p.exit_dir, l);
}

void GBuffer::resize(int w, int h) {
    width = w;
    height = h;
    covered.assign(size(), 0);
    distance.assign(size(), 0.0f);
    normal.assign(size(), glm::vec3(0.0f));
    albedo.assign(size(), glm::vec4(0.0f));
    color.assign(size(), glm::vec3(0.0f));
    shadowed.assign(size(), 0);
    exit_dir.assign(size(), glm::vec3(0.0f));
    inside.assign(size(), 0.0f);
}

namespace {

// The shading normal at a hit, on the geometric normal's side.
glm::vec3 shadingNormal(const SurfacePoint& s) {
    return glm::dot(s.normal, s.geometric_normal) < 0.0f ? -s.normal : s.normal;
}

}  // namespace

bool traceTranslucent(const Scene& scene, const glm::dvec3& o, const glm::dvec3& d, const Lighting& l,
                      TranslucentPath& path) {
    const Placement& pl = scene.placement();
    Ray ray;
    ray.origin = glm::vec3(pl.toLocal(o));
    ray.dir = glm::vec3(d * pl.scale);  // t in world units
    ray.tnear = 0.0f;
    ray.tfar = 1e30f;
    Hit hit;
    path = TranslucentPath{};
    if (!scene.firstHit(ray, hit)) return false;
    glm::vec3 dir = glm::normalize(glm::vec3(d));
    bool inside = false;
    const float tnear = float(1e-4 / pl.scale);  // 1e-4 bounding radii
    for (;;) {
        const SurfacePoint s = scene.surface(ray, hit);
        glm::vec3 n = shadingNormal(s);
        if (glm::dot(n, dir) > 0.0f) n = -n;  // against the ray
        const float eta = inside ? l.ior : 1.0f / l.ior;
        glm::vec3 r = glm::refract(dir, n, eta);
        if (glm::dot(r, r) == 0.0f)
            r = glm::reflect(dir, n);  // total internal reflection: stays on its side
        else
            inside = !inside;
        dir = glm::normalize(r);
        ++path.events;
        if (path.events >= l.max_bounces) break;
        ray.origin = s.position;
        ray.dir = dir * float(pl.scale);
        ray.tnear = tnear;
        ray.tfar = 1e30f;
        if (!scene.firstHit(ray, hit)) break;
        if (inside) path.inside += hit.t;
    }
    path.exit_dir = dir;
    return true;
}

GBuffer renderReference(const Scene& scene, const Camera& camera, const Lighting& lighting) {
    GBuffer f;
    f.resize(camera.width, camera.height);
    const Placement& pl = scene.placement();
    forEachTile(camera.width, camera.height, 16, [&](const TileRect& r) {
        for (int y = r.y0; y < r.y1; ++y)
            for (int x = r.x0; x < r.x1; ++x) {
                glm::dvec3 o, d;
                camera.pixelRay(x, y, o, d);
                const size_t i = size_t(y) * size_t(camera.width) + size_t(x);
                Ray ray;
                ray.origin = glm::vec3(pl.toLocal(o));
                ray.dir = glm::vec3(d * pl.scale);  // t stays in world units
                ray.tnear = 0.0f;
                ray.tfar = 1e30f;
                Hit hit;
                if (!scene.firstHit(ray, hit)) {
                    if (lighting.mode == ShadingMode::Translucent) f.color[i] = environment(glm::vec3(d), lighting);
                    continue;
                }
                SurfacePoint s = scene.surface(ray, hit);
                glm::vec3 n = shadingNormal(s);
                if (glm::dot(s.geometric_normal, ray.dir) > 0.0f) n = -n;  // face the viewer
                f.covered[i] = 1;
                f.distance[i] = hit.t;
                f.normal[i] = n;
                f.albedo[i] = s.albedo;
                const glm::vec3 ld = glm::normalize(lighting.light_dir);
                if (lighting.shadows && lighting.mode != ShadingMode::Translucent && glm::dot(n, ld) > 0.0f) {
                    // Shadow ray from just off the surface (local frame: the scene's placement scale).
                    Ray sr;
                    sr.origin = s.position + n * 1e-3f;
                    sr.dir = ld;
                    sr.tnear = 0.0f;
                    sr.tfar = 1e30f;
                    Hit sh;
                    f.shadowed[i] = scene.firstHit(sr, sh);
                }
                if (lighting.mode == ShadingMode::Translucent) {
                    TranslucentPath path;
                    traceTranslucent(scene, o, d, lighting, path);
                    f.exit_dir[i] = path.exit_dir;
                    f.inside[i] = path.inside;
                    f.color[i] = translucentColor(glm::vec3(s.albedo), path, lighting);
                    continue;
                }
                if (f.shadowed[i]) {
                    f.color[i] = glm::vec3(s.albedo) * lighting.ambient;
                    continue;
                }
                f.color[i] = shade(glm::vec3(s.albedo), n, lighting);
                if (lighting.mode == ShadingMode::Reflective) {
                    const glm::vec3 rd = glm::reflect(glm::normalize(ray.dir), n);
                    Ray rr;
                    rr.origin = s.position + n * 1e-3f;
                    rr.dir = rd;
                    rr.tnear = 0.0f;
                    rr.tfar = 1e30f;
                    Hit h2;
                    glm::vec3 reflected = environment(rd, lighting);
                    if (scene.firstHit(rr, h2)) {
                        SurfacePoint s2 = scene.surface(rr, h2);
                        glm::vec3 n2 = shadingNormal(s2);
                        if (glm::dot(s2.geometric_normal, rd) > 0.0f) n2 = -n2;
                        reflected = shade(glm::vec3(s2.albedo), n2, lighting);
                    }
                    if (lighting.fresnel) {
                        const float fr = glsl::schlick(glm::dot(n, -glm::normalize(ray.dir)));
                        f.color[i] = glm::mix(f.color[i], reflected, fr);
                    } else {
                        f.color[i] = glm::vec3(s.albedo) * reflected;
                    }
                }
            }
        return true;
    });
    return f;
}

}  // namespace libtrace
