// Embree scene, all-hits and first-hit queries.
//
// All hits come from one traversal: a context filter callback records each candidate and rejects it, so
// Embree keeps looking (Embree 3 "filter functions"). Candidates arrive in BVH order, so they are sorted
// afterwards; the robust traversal reports a crossing exactly on a shared edge or vertex once per adjacent
// triangle, and those copies are merged.
#include "libtrace/scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

namespace libtrace {

namespace {

std::mutex g_error_mutex;
std::string g_last_error;

void onEmbreeError(void*, RTCError code, const char* message) {
    std::lock_guard<std::mutex> lock(g_error_mutex);
    g_last_error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

RTCDevice sharedDevice() {
    static RTCDevice device = [] {
        RTCDevice d = rtcNewDevice(nullptr);
        if (!d) throw std::runtime_error("cannot create an Embree device");
        rtcSetDeviceErrorFunction(d, onEmbreeError, nullptr);
        return d;
    }();
    return device;
}

}  // namespace

struct Scene::Impl {
    RTCScene scene = nullptr;
    const Mesh* mesh = nullptr;
    std::vector<glm::vec3> local;        // vertex positions in the local frame
    std::vector<uint32_t> prim_to_tri;   // Embree primID -> Mesh triangle index
    std::vector<glm::vec3> face_normal;  // per Mesh triangle, unit, counter-clockwise side
    bool alpha_mask = false;
    RTCGeometry geom = nullptr;      // owned by the scene
    float* vertex_buffer = nullptr;  // Embree's, written by refits

    bool masked(uint32_t tri, float b1, float b2) const {
        const Material& m = mesh->material(tri);
        if (m.alpha_mode != AlphaMode::Mask) return false;
        return mesh->baseColor(tri, b1, b2).a < m.alpha_cutoff;
    }
};

namespace {

// RTCIntersectContext must come first: Embree hands the filter a pointer to it.
struct RecordContext {
    RTCIntersectContext ctx;
    const Scene::Impl* impl;
    const glm::vec3* dir;    // per ray: indexed by the ray's id
    std::vector<Hit>* hits;  // per ray: indexed by the ray's id
};

// Geometry filter: alpha-masked texels are holes for every query.
void alphaFilter(const RTCFilterFunctionNArguments* args) {
    const auto* impl = static_cast<const Scene::Impl*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        uint32_t tri = impl->prim_to_tri[RTCHitN_primID(args->hit, args->N, i)];
        if (impl->masked(tri, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i)))
            args->valid[i] = 0;
    }
}

// Context filter for allHits: record, then reject so traversal goes on to the next candidate.
void recordFilter(const RTCFilterFunctionNArguments* args) {
    auto* rc = reinterpret_cast<RecordContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned id = args->N == 1 ? 0 : RTCRayN_id(args->ray, args->N, i);
        Hit h;
        h.triangle = rc->impl->prim_to_tri[RTCHitN_primID(args->hit, args->N, i)];
        h.b1 = RTCHitN_u(args->hit, args->N, i);
        h.b2 = RTCHitN_v(args->hit, args->N, i);
        h.t = RTCRayN_tfar(args->ray, args->N, i);
        h.front = glm::dot(rc->impl->face_normal[h.triangle], rc->dir[id]) < 0.0f;
        rc->hits[id].push_back(h);
        args->valid[i] = 0;
    }
}

RTCRayHit makeRayHit(const Ray& ray) {
    RTCRayHit rh{};
    rh.ray.org_x = ray.origin.x;
    rh.ray.org_y = ray.origin.y;
    rh.ray.org_z = ray.origin.z;
    rh.ray.dir_x = ray.dir.x;
    rh.ray.dir_y = ray.dir.y;
    rh.ray.dir_z = ray.dir.z;
    rh.ray.tnear = ray.tnear;
    rh.ray.tfar = ray.tfar;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.flags = 0;
    rh.ray.time = 0.0f;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

}  // namespace

Scene::Scene(const Mesh& mesh, const Placement& placement, bool dynamic)
    : mesh_(mesh), placement_(placement), dynamic_(dynamic), impl_(std::make_unique<Impl>()) {
    build();
}

void Scene::build() {
    const Mesh& mesh = mesh_;
    Impl& im = *impl_;
    if (im.scene) rtcReleaseScene(im.scene);
    im.scene = nullptr;
    im.geom = nullptr;
    im.mesh = &mesh;
    im.local.resize(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i)
        im.local[i] = glm::vec3(placement_.toLocal(mesh.positions[i]));

    stats_ = SceneStats{};
    stats_.triangles = mesh.triangles.size();
    im.face_normal.assign(mesh.triangles.size(), glm::vec3(0.0f));
    im.prim_to_tri.clear();
    std::vector<glm::uvec3> indices;
    indices.reserve(mesh.triangles.size());
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const glm::uvec3& tri = mesh.triangles[t];
        if (tri.x >= im.local.size() || tri.y >= im.local.size() || tri.z >= im.local.size()) {
            ++stats_.degenerate_triangles;
            continue;
        }
        // Face orientation in double from the float vertices Embree sees, so facing agrees with the BVH.
        glm::dvec3 a(im.local[tri.x]), b(im.local[tri.y]), c(im.local[tri.z]);
        glm::dvec3 n = glm::cross(b - a, c - a);
        double len = glm::length(n);
        if (!(len > 0.0) || !std::isfinite(len)) {
            ++stats_.degenerate_triangles;
            if (!dynamic_) continue;
        } else {
            im.face_normal[t] = glm::vec3(n / len);
        }
        im.prim_to_tri.push_back(uint32_t(t));
        indices.push_back(tri);
    }

    RTCDevice device = sharedDevice();
    im.scene = rtcNewScene(device);
    if (!im.scene) throw std::runtime_error("cannot create an Embree scene: " + g_last_error);
    rtcSetSceneFlags(im.scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION |
                                   (dynamic_ ? RTC_SCENE_FLAG_DYNAMIC : RTC_SCENE_FLAG_NONE));
    rtcSetSceneBuildQuality(im.scene, dynamic_ ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_MEDIUM);
    if (!indices.empty()) {
        RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        if (dynamic_) rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_REFIT);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), im.local.size()));
        auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), indices.size()));
        if (!vb || !ib) {
            rtcReleaseGeometry(geom);
            throw std::runtime_error("cannot allocate Embree buffers: " + g_last_error);
        }
        for (size_t i = 0; i < im.local.size(); ++i) {
            vb[3 * i + 0] = im.local[i].x;
            vb[3 * i + 1] = im.local[i].y;
            vb[3 * i + 2] = im.local[i].z;
        }
        for (size_t i = 0; i < indices.size(); ++i) {
            ib[3 * i + 0] = indices[i].x;
            ib[3 * i + 1] = indices[i].y;
            ib[3 * i + 2] = indices[i].z;
        }
        im.alpha_mask = mesh.hasAlphaMask();
        rtcSetGeometryUserData(geom, &im);
        if (im.alpha_mask) rtcSetGeometryIntersectFilterFunction(geom, alphaFilter);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(im.scene, geom);
        im.geom = geom;
        im.vertex_buffer = vb;
        rtcReleaseGeometry(geom);  // the scene keeps it
    }
    rtcCommitScene(im.scene);
}

void Scene::refit() {
    Impl& im = *impl_;
    if (!dynamic_ || !im.geom || mesh_.positions.size() != im.local.size()) {
        build();
        return;
    }
    for (size_t i = 0; i < mesh_.positions.size(); ++i) {
        im.local[i] = glm::vec3(placement_.toLocal(mesh_.positions[i]));
        im.vertex_buffer[3 * i + 0] = im.local[i].x;
        im.vertex_buffer[3 * i + 1] = im.local[i].y;
        im.vertex_buffer[3 * i + 2] = im.local[i].z;
    }
    for (uint32_t t : im.prim_to_tri) {
        const glm::uvec3& tri = mesh_.triangles[t];
        glm::dvec3 a(im.local[tri.x]), b(im.local[tri.y]), c(im.local[tri.z]);
        glm::dvec3 n = glm::cross(b - a, c - a);
        double len = glm::length(n);
        im.face_normal[t] = len > 0.0 && std::isfinite(len) ? glm::vec3(n / len) : glm::vec3(0.0f);
    }
    rtcUpdateGeometryBuffer(im.geom, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(im.geom);
    rtcCommitScene(im.scene);
}

Scene::~Scene() {
    if (impl_ && impl_->scene) rtcReleaseScene(impl_->scene);
}

void sortAndMergeHits(std::vector<Hit>& hits, float merge_distance) {
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
        if (a.t != b.t) return a.t < b.t;
        return a.front && !b.front;
    });
    // Merge copies of one crossing: same facing, within merge_distance of the first copy kept. Copies may
    // interleave with an opposite-facing crossing at the same spot (coincident faces), so look back over
    // the whole window, not just the previous hit.
    size_t kept = 0;
    for (size_t i = 0; i < hits.size(); ++i) {
        bool duplicate = false;
        for (size_t j = kept; j-- > 0;) {
            if (hits[i].t - hits[j].t > merge_distance) break;
            if (hits[j].front == hits[i].front) {
                duplicate = true;
                break;
            }
        }
        if (!duplicate) hits[kept++] = hits[i];
    }
    hits.resize(kept);
    // A back face and a front face at one spot (a sheet modelled as two opposite faces) enter first.
    for (size_t i = 0; i + 1 < hits.size(); ++i) {
        if (!hits[i].front && hits[i + 1].front && hits[i + 1].t - hits[i].t <= merge_distance) {
            std::swap(hits[i], hits[i + 1]);
            ++i;
        }
    }
}

void Scene::allHits(const Ray& ray, std::vector<Hit>& hits) const {
    hits.clear();
    RecordContext rc;
    rtcInitIntersectContext(&rc.ctx);
    rc.ctx.filter = recordFilter;
    rc.impl = impl_.get();
    rc.dir = &ray.dir;
    rc.hits = &hits;
    RTCRayHit rh = makeRayHit(ray);
    rtcIntersect1(impl_->scene, &rc.ctx, &rh);
    sortAndMergeHits(hits, kDefaultMergeDistance / glm::length(ray.dir));
}

void Scene::allHits16(const Ray* rays, int count, std::vector<Hit>* hits) const {
    if (count <= 0) return;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    glm::vec3 dirs[16];
    for (int k = 0; k < 16; ++k) {
        const bool on = k < count;
        valid[k] = on ? -1 : 0;
        const Ray& r = rays[on ? k : 0];
        rh.ray.org_x[k] = r.origin.x;
        rh.ray.org_y[k] = r.origin.y;
        rh.ray.org_z[k] = r.origin.z;
        rh.ray.dir_x[k] = r.dir.x;
        rh.ray.dir_y[k] = r.dir.y;
        rh.ray.dir_z[k] = r.dir.z;
        rh.ray.tnear[k] = r.tnear;
        rh.ray.tfar[k] = r.tfar;
        rh.ray.time[k] = 0.0f;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = unsigned(k);
        rh.ray.flags[k] = 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        dirs[k] = r.dir;
        if (on) hits[k].clear();
    }
    RecordContext rc;
    rtcInitIntersectContext(&rc.ctx);
    rc.ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rc.ctx.filter = recordFilter;
    rc.impl = impl_.get();
    rc.dir = dirs;
    rc.hits = hits;
    rtcIntersect16(valid, impl_->scene, &rc.ctx, &rh);
    for (int k = 0; k < count; ++k) sortAndMergeHits(hits[k], kDefaultMergeDistance / glm::length(rays[k].dir));
}

bool Scene::firstHit(const Ray& ray, Hit& hit) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = makeRayHit(ray);
    rtcIntersect1(impl_->scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.t = rh.ray.tfar;
    hit.triangle = impl_->prim_to_tri[rh.hit.primID];
    hit.b1 = rh.hit.u;
    hit.b2 = rh.hit.v;
    hit.front = glm::dot(impl_->face_normal[hit.triangle], ray.dir) < 0.0f;
    return true;
}

SurfacePoint Scene::surface(const Ray& ray, const Hit& hit) const {
    SurfacePoint s;
    const glm::uvec3& tri = mesh_.triangles[hit.triangle];
    const float b0 = 1.0f - hit.b1 - hit.b2;
    s.position = ray.origin + ray.dir * hit.t;
    s.geometric_normal = impl_->face_normal[hit.triangle];
    s.normal = s.geometric_normal;
    if (!mesh_.normals.empty()) {
        glm::vec3 n =
            mesh_.normals[tri.x] * b0 + mesh_.normals[tri.y] * hit.b1 + mesh_.normals[tri.z] * hit.b2;
        float len = glm::length(n);
        if (len > 1e-12f && std::isfinite(len)) s.normal = n / len;
    }
    s.albedo = mesh_.baseColor(hit.triangle, hit.b1, hit.b2);
    return s;
}

}  // namespace libtrace
