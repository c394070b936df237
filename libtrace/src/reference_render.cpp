#include "libtrace/reference_render.h"

#include <cmath>

#include "libtrace/tiles.h"

namespace libtrace {

glm::vec3 shade(const glm::vec3& albedo, const glm::vec3& normal, const Lighting& l) {
    const float diffuse = glm::max(0.0f, glm::dot(normal, glm::normalize(l.light_dir)));
    return albedo * (l.ambient + (1.0f - l.ambient) * diffuse);
}

glm::vec3 environment(glm::vec3 d) {
    d = glm::normalize(d);
    if (d.y >= 0.0f)
        return glm::mix(glm::vec3(0.80f, 0.85f, 0.90f), glm::vec3(0.20f, 0.40f, 0.80f), std::sqrt(d.y));
    const float az = std::atan2(d.x, d.z), el = std::asin(glm::clamp(d.y, -1.0f, 1.0f));
    const int cell = int(std::floor(az * 8.0f / 3.14159265f)) + int(std::floor(el * 8.0f / 3.14159265f));
    return (cell & 1) == 0 ? glm::vec3(0.60f) : glm::vec3(0.15f);
}

void Frame::resize(int w, int h) {
    width = w;
    height = h;
    covered.assign(size(), 0);
    distance.assign(size(), 0.0f);
    normal.assign(size(), glm::vec3(0.0f));
    albedo.assign(size(), glm::vec4(0.0f));
    color.assign(size(), glm::vec3(0.0f));
    shadowed.assign(size(), 0);
}

Frame renderReference(const Scene& scene, const Camera& camera, const Lighting& lighting) {
    Frame f;
    f.resize(camera.width, camera.height);
    const Placement& pl = scene.placement();
    forEachTile(camera.width, camera.height, 16, [&](const TileRect& r) {
        for (int y = r.y0; y < r.y1; ++y)
            for (int x = r.x0; x < r.x1; ++x) {
                glm::dvec3 o, d;
                camera.pixelRay(x, y, o, d);
                Ray ray;
                ray.origin = glm::vec3(pl.toLocal(o));
                ray.dir = glm::vec3(d * pl.scale);  // t stays in world units
                ray.tnear = 0.0f;
                ray.tfar = 1e30f;
                Hit hit;
                if (!scene.firstHit(ray, hit)) continue;
                const size_t i = size_t(y) * size_t(camera.width) + size_t(x);
                SurfacePoint s = scene.surface(ray, hit);
                glm::vec3 n = glm::dot(s.normal, s.geometric_normal) < 0.0f ? -s.normal : s.normal;
                if (glm::dot(s.geometric_normal, ray.dir) > 0.0f) n = -n;  // face the viewer
                f.covered[i] = 1;
                f.distance[i] = hit.t;
                f.normal[i] = n;
                f.albedo[i] = s.albedo;
                libtrace::Lighting l = lighting;
                if (lighting.shadows && glm::dot(n, glm::normalize(lighting.light_dir)) > 0.0f) {
                    // Shadow ray from just off the surface (local frame: the scene's placement scale).
                    Ray sr;
                    const glm::vec3 ld = glm::normalize(lighting.light_dir);
                    sr.origin = s.position + n * 1e-3f;
                    sr.dir = ld;
                    sr.tnear = 0.0f;
                    sr.tfar = 1e30f;
                    Hit sh;
                    if (scene.firstHit(sr, sh)) {
                        f.shadowed[i] = 1;
                        f.color[i] = glm::vec3(s.albedo) * lighting.ambient;
                        continue;
                    }
                }
                f.color[i] = shade(glm::vec3(s.albedo), n, l);
                if (lighting.reflective) {
                    const glm::vec3 rd = glm::reflect(glm::normalize(ray.dir), n);
                    Ray rr;
                    rr.origin = s.position + n * 1e-3f;
                    rr.dir = rd;
                    rr.tnear = 0.0f;
                    rr.tfar = 1e30f;
                    Hit h2;
                    glm::vec3 reflected = environment(rd);
                    if (scene.firstHit(rr, h2)) {
                        SurfacePoint s2 = scene.surface(rr, h2);
                        glm::vec3 n2 =
                            glm::dot(s2.normal, s2.geometric_normal) < 0.0f ? -s2.normal : s2.normal;
                        if (glm::dot(s2.geometric_normal, rd) > 0.0f) n2 = -n2;
                        Lighting plain = lighting;
                        plain.shadows = false;
                        reflected = shade(glm::vec3(s2.albedo), n2, plain);
                    }
                    if (lighting.fresnel) {
                        const float fr =
                            0.04f +
                            0.96f *
                                std::pow(1.0f - glm::max(0.0f, glm::dot(n, -glm::normalize(ray.dir))), 5.0f);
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
