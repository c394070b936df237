#include "libtrace/reference_render.h"

#include "libtrace/tiles.h"

namespace libtrace {

glm::vec3 shade(const glm::vec3& albedo, const glm::vec3& normal, const Lighting& l) {
    const float diffuse = glm::max(0.0f, glm::dot(normal, glm::normalize(l.light_dir)));
    return albedo * (l.ambient + (1.0f - l.ambient) * diffuse);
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
            }
        return true;
    });
    return f;
}

}  // namespace libtrace
