#include "libbake/verify.h"
#include "libbake/pictures.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "libbake/encoding.h"
#include "libbake/error.h"

namespace libbake {

namespace {

constexpr double kPi = 3.14159265358979323846;

ViewDirection fromVector(glm::dvec3 v, const std::string& name) {
    v = glm::normalize(v);
    ViewDirection d;
    d.name = name;
    d.elevation_deg = std::asin(std::clamp(v.y, -1.0, 1.0)) * 180.0 / kPi;
    d.azimuth_deg =
        (std::fabs(v.x) < 1e-12 && std::fabs(v.z) < 1e-12) ? 0.0 : std::atan2(v.x, v.z) * 180.0 / kPi;
    return d;
}

double percentile(std::vector<double>& v, double p) {
    if (v.empty()) return 0.0;
    size_t k = size_t(std::clamp(p, 0.0, 1.0) * double(v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
}

double psnr(double mse) {
    return mse <= 1e-10 ? 100.0 : std::min(100.0, 10.0 * std::log10(1.0 / mse));
}

}  // namespace

std::vector<ViewDirection> defaultViews() {
    std::vector<ViewDirection> v;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z) {
                if (!x && !y && !z) continue;
                std::string name = std::string(x < 0   ? "-x"
                                               : x > 0 ? "+x"
                                                       : "") +
                                   (y < 0   ? "-y"
                                    : y > 0 ? "+y"
                                            : "") +
                                   (z < 0   ? "-z"
                                    : z > 0 ? "+z"
                                            : "");
                v.push_back(fromVector(glm::dvec3(x, y, z), name));
            }
    v.push_back({"near +y (0.01 deg off)", 30.0, 89.99});
    v.push_back({"near -y (0.01 deg off)", 30.0, -89.99});
    return v;
}

std::vector<ViewDirection> evenViews(int k) {
    std::vector<ViewDirection> v;
    if (k == 6) {
        const glm::dvec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        const char* names[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
        for (int i = 0; i < 6; ++i) v.push_back(fromVector(axes[i], names[i]));
        return v;
    }
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < k; ++i) {
        double y = k == 1 ? 0.0 : -1.0 + 2.0 * i / (k - 1);
        double r = std::sqrt(std::max(0.0, 1.0 - y * y)), a = golden * i;
        v.push_back(fromVector(glm::dvec3(r * std::sin(a), y, r * std::cos(a)), "view " + std::to_string(i)));
    }
    return v;
}

std::vector<ViewDirection> contactSheetViews(int k) {
    std::vector<ViewDirection> v = {
        {"straight down", 0.0, 90.0}, {"straight up", 0.0, -90.0}, {"grazing", 45.0, 1.0}};
    if (k <= 3) {
        v.resize(size_t(std::max(k, 1)));
        return v;
    }
    const int rest = k - 3;
    for (int i = 0; i < rest; ++i) {
        ViewDirection d;
        d.azimuth_deg = 360.0 * i / rest;
        d.elevation_deg = (i % 3 == 0) ? 30.0 : (i % 3 == 1 ? 0.0 : -30.0);
        d.name = "";
        v.push_back(d);
    }
    return v;
}

ViewMetrics compareFrames(const libtrace::GBuffer& ref, const libtrace::GBuffer& imp, double radius) {
    ViewMetrics m;
    std::vector<double> depth, normal;
    double albedo_se = 0.0, color_se = 0.0, image_se = 0.0;
    uint64_t shadow_same = 0;
    for (size_t i = 0; i < ref.size() && i < imp.size(); ++i) {
        const bool a = ref.covered[i], b = imp.covered[i];
        for (int k = 0; k < 3; ++k) {
            double e = linearToSrgb(ref.color[i][k]) - linearToSrgb(imp.color[i][k]);
            image_se += e * e;
        }
        m.reference_pixels += a;
        m.impostor_pixels += b;
        if (!(a && b)) continue;
        ++m.both_pixels;
        if (i < ref.shadowed.size() && i < imp.shadowed.size())
            shadow_same += ref.shadowed[i] == imp.shadowed[i];
        depth.push_back(std::fabs(double(ref.distance[i]) - double(imp.distance[i])) / radius);
        const float la = glm::length(ref.normal[i]), lb = glm::length(imp.normal[i]);
        if (la > 0.5f && lb > 0.5f && std::isfinite(la) && std::isfinite(lb)) {
            const double c = std::clamp(double(glm::dot(ref.normal[i] / la, imp.normal[i] / lb)), -1.0, 1.0);
            normal.push_back(std::acos(c) * 180.0 / kPi);
        } else {
            normal.push_back(90.0);  // a missing normal counts as badly wrong, never as right
        }
        for (int k = 0; k < 3; ++k) {
            double d = linearToSrgb(ref.albedo[i][k]) - linearToSrgb(imp.albedo[i][k]);
            albedo_se += d * d;
            double e = linearToSrgb(ref.color[i][k]) - linearToSrgb(imp.color[i][k]);
            color_se += e * e;
        }
    }
    const uint64_t uni = m.reference_pixels + m.impostor_pixels - m.both_pixels;
    m.iou = uni ? double(m.both_pixels) / double(uni) : 1.0;
    m.depth_error_median = percentile(depth, 0.5);
    m.depth_error_p95 = percentile(depth, 0.95);
    m.normal_error_median_deg = percentile(normal, 0.5);
    const double n = double(std::max<uint64_t>(m.both_pixels, 1)) * 3.0;
    m.albedo_psnr_db = psnr(albedo_se / n);
    m.color_psnr_db = psnr(color_se / n);
    m.image_psnr_db = psnr(image_se / (double(std::max<size_t>(std::min(ref.size(), imp.size()), 1)) * 3.0));
    m.shadow_agreement = m.both_pixels ? double(shadow_same) / double(m.both_pixels) : 1.0;
    return m;
}

WorstCase worstCase(const std::vector<ViewMetrics>& views) {
    WorstCase w;
    double fetches_sum = 0.0;
    for (const ViewMetrics& m : views) {
        fetches_sum += m.fetches_mean;
        w.fetches_max = std::max(w.fetches_max, m.fetches_max);
        w.fetches_per_covered_pixel_max = std::max(w.fetches_per_covered_pixel_max, m.fetches_per_covered_pixel);
        w.iou_min = std::min(w.iou_min, m.iou);
        w.depth_error_median_max = std::max(w.depth_error_median_max, m.depth_error_median);
        w.depth_error_p95_max = std::max(w.depth_error_p95_max, m.depth_error_p95);
        w.normal_error_median_deg_max = std::max(w.normal_error_median_deg_max, m.normal_error_median_deg);
        w.albedo_psnr_min = std::min(w.albedo_psnr_min, m.albedo_psnr_db);
        w.color_psnr_min = std::min(w.color_psnr_min, m.color_psnr_db);
        w.image_psnr_min = std::min(w.image_psnr_min, m.image_psnr_db);
    }
    w.fetches_mean = views.empty() ? 0.0 : fetches_sum / double(views.size());
    return w;
}

nlohmann::json verificationReport(const std::vector<ViewMetrics>& views, const Thresholds& t, bool& pass) {
    nlohmann::json j;
    nlohmann::json list = nlohmann::json::array();
    for (const ViewMetrics& m : views) {
        list.push_back({{"name", m.view.name},
                        {"azimuth", m.view.azimuth_deg},
                        {"elevation", m.view.elevation_deg},
                        {"reference_pixels", m.reference_pixels},
                        {"impostor_pixels", m.impostor_pixels},
                        {"iou", m.iou},
                        {"depth_error_median", m.depth_error_median},
                        {"depth_error_p95", m.depth_error_p95},
                        {"normal_error_median_deg", m.normal_error_median_deg},
                        {"albedo_psnr_db", m.albedo_psnr_db},
                        {"color_psnr_db", m.color_psnr_db},
                        {"image_psnr_db", m.image_psnr_db},
                        {"shadow_agreement", m.shadow_agreement},
                        {"fetches_mean", m.fetches_mean},
                        {"fetches_max", m.fetches_max},
                        {"steps_mean", m.fetches_mean},  // the names before 2026-12-18, kept for one version
                        {"steps_max", m.fetches_max},
                        {"fetches_total", m.fetches_total},
                        {"fetches_per_covered_pixel", m.fetches_per_covered_pixel}});
    }
    const WorstCase w = worstCase(views);
    j["views"] = list;
    j["summary"] = {{"views", views.size()},
                    {"iou_min", w.iou_min},
                    {"depth_error_median_max", w.depth_error_median_max},
                    {"depth_error_p95_max", w.depth_error_p95_max},
                    {"normal_error_median_deg_max", w.normal_error_median_deg_max},
                    {"albedo_psnr_min", w.albedo_psnr_min},
                    {"color_psnr_min", w.color_psnr_min},
                    {"image_psnr_min", w.image_psnr_min},
                    {"fetches_mean", w.fetches_mean},
                    {"fetches_max", w.fetches_max},
                    {"steps_mean", w.fetches_mean},  // aliases, one version
                    {"steps_max", w.fetches_max},
                    {"fetches_per_covered_pixel_max", w.fetches_per_covered_pixel_max}};
    // Views where the real mesh covers no pixel (a sheet without thickness seen edge-on): IoU is 0 there by
    // definition wherever the impostor draws anything (its open-surface shell is a texel thick), and iou_min
    // counts them as they are; this says how many.
    size_t empty = 0;
    for (const ViewMetrics& m : views) empty += m.reference_pixels == 0;
    j["summary"]["views_without_mesh_pixels"] = empty;
    nlohmann::json th = nlohmann::json::object(), failed = nlohmann::json::array();
    auto check = [&](const char* name, const std::optional<double>& limit, double value, bool lower_is_better) {
        if (!limit) return;
        th[name] = *limit;
        if (lower_is_better ? value > *limit : value < *limit) failed.push_back(name);
    };
    check("min_iou", t.min_iou, w.iou_min, false);
    check("max_depth_error", t.max_depth_error, w.depth_error_p95_max, true);
    check("max_normal_error", t.max_normal_error_deg, w.normal_error_median_deg_max, true);
    check("min_albedo_psnr", t.min_albedo_psnr, w.albedo_psnr_min, false);
    check("min_color_psnr", t.min_color_psnr, w.color_psnr_min, false);
    j["thresholds"] = th;
    j["failed"] = failed;
    pass = failed.empty();
    j["pass"] = pass;
    return j;
}

void diffRow(const libtrace::GBuffer& ref, const libtrace::GBuffer& imp, double radius, std::vector<uint8_t>& rgb,
             bool color_error) {
    const int w = ref.width, h = ref.height;
    const std::vector<uint8_t> a = toSrgb8(ref, glm::vec3(0.02f)), b = toSrgb8(imp, glm::vec3(0.02f));
    const size_t base = rgb.size(), cols = color_error ? 4 : 3;
    rgb.resize(base + size_t(w) * size_t(h) * 3 * cols);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * size_t(w) + size_t(x);
            uint8_t* row = &rgb[base + size_t(y) * size_t(w) * 3 * cols];
            if (color_error) {
                // Mean absolute sRGB difference over the three channels, 4x: 1/64 -> 16, 1/4 and above white.
                int e = 0;
                for (int c = 0; c < 3; ++c)
                    e += std::abs(int(a[i * 3 + size_t(c)]) - int(b[i * 3 + size_t(c)]));
                const uint8_t g = uint8_t(std::min(255, e * 4 / 3));
                for (int c = 0; c < 3; ++c) row[size_t(3 * w + x) * 3 + size_t(c)] = g;
            }
            for (int c = 0; c < 3; ++c) {
                row[size_t(x) * 3 + size_t(c)] = a[i * 3 + size_t(c)];
                row[size_t(w + x) * 3 + size_t(c)] = b[i * 3 + size_t(c)];
            }
            uint8_t heat[3] = {0, 0, 0};
            if (ref.covered[i] && imp.covered[i]) {
                // 0 -> black, 0.025 R -> red, 0.05 R and above -> yellow-white.
                double e = std::min(
                    1.0, std::fabs(double(ref.distance[i]) - double(imp.distance[i])) / radius / 0.05);
                heat[0] = uint8_t(std::min(255.0, 510.0 * e));
                heat[1] = uint8_t(std::max(0.0, std::min(255.0, 510.0 * (e - 0.5))));
                heat[2] = uint8_t(std::max(0.0, std::min(255.0, 255.0 * (e - 0.9) * 10.0)));
                heat[0] = std::max<uint8_t>(heat[0], 24), heat[1] = std::max<uint8_t>(heat[1], 24),
                heat[2] = std::max<uint8_t>(heat[2], 24);  // covered but exact: dark grey, not background
            } else if (ref.covered[i]) {
                heat[2] = 255, heat[1] = 96;  // reference only: the impostor misses it
            } else if (imp.covered[i]) {
                heat[0] = 255, heat[2] = 255;  // impostor only: it draws where nothing is
            }
            for (int c = 0; c < 3; ++c) row[size_t(2 * w + x) * 3 + size_t(c)] = heat[c];
        }
}

}  // namespace libbake
