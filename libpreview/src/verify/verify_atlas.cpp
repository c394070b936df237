#include "libpreview/verify_atlas.h"

#include <algorithm>
#include <memory>

#include "libbake/error.h"
#include "libbake/volume.h"

namespace libpreview {

VerifyResult verifyAtlas(ImpostorRenderer& renderer, const libbake::FrameSet& posed, const VerifyOptions& o) {
    const libbake::Atlas& atlas = renderer.atlas();
    VerifySubject subject;
    subject.name = atlas.dir;
    subject.center = atlas.center;
    subject.radius = atlas.radius;
    subject.frame_count = atlas.frameCount();
    subject.draw = [&renderer](const libtrace::Camera& cam, int k, const RenderOptions& ro) {
        return renderer.render(cam, {Instance{glm::dmat4(1.0), k}}, ro);
    };
    VerifyResult out = verifySubject(subject, posed, o);
    out.layer_storage = renderer.sparseLayers() ? (renderer.sparseMaps() ? "sparse" : "sparse depth") : "dense";
    out.gpu_bytes = renderer.gpuBytes();
    return out;
}

VerifyResult verifyMeshes(const libtrace::Mesh& reference, const libtrace::Mesh& other, const std::string& other_name,
                          const VerifyOptions& o) {
    const libbake::Sphere sphere = libbake::boundingSphere(reference);
    // The other mesh in the reference's unit frame, as the reference is traced.
    const libtrace::Scene scene(other, libtrace::Placement{sphere.center, 1.0 / sphere.radius, glm::dvec3(0.0)});
    VerifySubject subject;
    subject.name = other_name;
    subject.center = sphere.center;
    subject.radius = sphere.radius;
    subject.draw = [&](const libtrace::Camera& cam, int, const RenderOptions& ro) {
        PreviewFrame f;
        f.frame = libtrace::renderReference(scene, cam, ro.lighting);
        return f;
    };
    VerifyOptions unanimated = o;
    unanimated.frames = {};
    return verifySubject(subject, libbake::staticFrames(libbake::LoadedMesh{reference}), unanimated);
}

VerifyResult verifySubject(const VerifySubject& atlas, const libbake::FrameSet& posed, const VerifyOptions& o) {
    const int frame_count = atlas.frame_count;
    std::vector<int> frames = o.frames;
    if (frames.empty())
        for (int k = 0; k < frame_count; ++k) frames.push_back(k);
    for (int k : frames)
        if (k < 0 || k >= frame_count)
            throw libbake::Error(libbake::ErrorCode::Usage, atlas.name,
                                 "has no frame " + std::to_string(k) + " (0 to " + std::to_string(frame_count - 1) + ")");
    const std::vector<libbake::ViewDirection> views = o.views.empty() ? libbake::defaultViews() : o.views;
    const bool color_error = o.render.lighting.mode != libtrace::ShadingMode::Opaque;
    RenderOptions render = o.render;
    render.count_fetches = true;
    VerifyResult out;
    ReferenceCache* cache = o.references;
    if (cache && (cache->center != atlas.center || cache->radius != atlas.radius || cache->width != o.rig.width ||
                  cache->height != o.rig.height)) {
        cache->frames.clear();
        cache->center = atlas.center;
        cache->radius = atlas.radius;
        cache->width = o.rig.width;
        cache->height = o.rig.height;
    }
    libtrace::Mesh mesh = posed.first.mesh;
    int posed_as = 0;
    for (int k : frames) {
        // The scene (posing and a BVH build) only when some view of this frame is not cached.
        std::unique_ptr<libtrace::Scene> scene;
        for (const libbake::ViewDirection& view : views) {
            const libtrace::Camera cam = o.rig.camera(view, atlas.center, atlas.radius);
            const std::pair<int, std::string> key{k, view.name};
            libtrace::GBuffer rendered;
            const libtrace::GBuffer* cached = nullptr;
            if (cache) {
                const auto it = cache->frames.find(key);
                if (it != cache->frames.end()) cached = &it->second;
            }
            if (!cached) {
                if (!scene) {
                    if (k != posed_as) {
                        if (k == 0)
                            mesh = posed.first.mesh;
                        else
                            posed.pose(k, mesh);
                        posed_as = k;
                    }
                    scene = std::make_unique<libtrace::Scene>(
                        mesh, libtrace::Placement{atlas.center, 1.0 / atlas.radius, glm::dvec3(0.0)});
                }
                rendered = libtrace::renderReference(*scene, cam, o.render.lighting);
                if (cache) cached = &(cache->frames[key] = std::move(rendered));
            }
            const libtrace::GBuffer& ref = cached ? *cached : rendered;
            const PreviewFrame imp = atlas.draw(cam, k, render);
            libbake::ViewMetrics m = libbake::compareFrames(ref, imp.frame, atlas.radius);
            uint64_t sum = 0, pixels = 0;
            for (uint32_t n : imp.fetches)
                if (n > 0) sum += n, ++pixels, m.fetches_max = std::max(m.fetches_max, n);
            m.fetches_mean = pixels ? double(sum) / double(pixels) : 0.0;
            m.fetches_total = sum;
            m.fetches_per_covered_pixel = m.impostor_pixels ? double(sum) / double(m.impostor_pixels) : 0.0;
            m.view = view;
            if (frame_count > 1) m.view.name = "frame " + std::to_string(k) + ": " + view.name;
            out.views.push_back(m);
            if (o.diff) libbake::diffRow(ref, imp.frame, atlas.radius, out.diff, color_error);
        }
    }
    if (o.diff) {
        out.diff_width = (color_error ? 4 : 3) * o.rig.width;
        out.diff_height = o.rig.height * int(out.views.size());
    }
    return out;
}

nlohmann::json verifyReport(const VerifyResult& r, const VerifyOptions& o, const libbake::Thresholds& t,
                            bool& pass) {
    nlohmann::json report = libbake::verificationReport(r.views, t, pass);
    const RenderOptions& ro = o.render;
    const libtrace::Lighting& li = ro.lighting;
    report["size"] = {o.rig.width, o.rig.height};
    report["render"] = {{"march", marchName(ro.march)},
                        {"linear_steps", ro.linear_steps},
                        {"binary_steps", ro.binary_steps},
                        {"lod_pixels", ro.lod_pixels},
                        {"fetch_budget", ro.fetch_budget},
                        {"lod_linear_pixels", ro.lod_linear_pixels},
                        {"lod_on_shells", ro.lod_on_shells},
                        {"filter", filterName(ro.filter)},
                        {"mode", libtrace::shadingModeName(li.mode)},
                        {"normal_lod", int(ro.normal_lod)},
                        {"shadows", li.shadows},
                        {"fresnel", li.fresnel},
                        {"distance_radii", o.rig.distance},
                        {"fov", o.rig.fov_deg},
                        {"ortho", o.rig.ortho}};
    if (!r.layer_storage.empty()) {  // what the GPU held (the preview's atlases)
        report["render"]["layer_storage"] = r.layer_storage;
        report["render"]["gpu_bytes"] = r.gpu_bytes;
    }
    if (li.mode == libtrace::ShadingMode::Translucent) {
        report["render"]["ior"] = li.ior;
        report["render"]["max_bounces"] = li.max_bounces;
        report["render"]["absorption"] = {li.absorption.x, li.absorption.y, li.absorption.z};
    }
    return report;
}

}  // namespace libpreview
