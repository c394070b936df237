// Verification: the same camera rendered from the real mesh (libtrace) and from the atlas (the preview),
// compared pixel by pixel. The figures a pipeline gates on, and the picture a person reads.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "libtrace/reference_render.h"

namespace libbake {

struct ViewDirection {
    std::string name;
    double azimuth_deg = 0.0;    // about +y, from +z towards +x
    double elevation_deg = 0.0;  // above the x-z plane; 90 looks straight down from above
};

// The 26 directions of a cube's faces, edges and corners (faces include straight up and down) and two
// views 0.01 degrees off the vertical, where the paper's billboard formulation breaks.
std::vector<ViewDirection> defaultViews();
// K directions spread evenly over the sphere (6: the cube's faces; otherwise a Fibonacci spiral that
// starts straight down and ends straight up).
std::vector<ViewDirection> evenViews(int k);
// Views for a contact sheet: straight down, straight up, a grazing view, then evenly spread ones.
std::vector<ViewDirection> contactSheetViews(int k);

struct ViewMetrics {
    ViewDirection view;
    uint64_t reference_pixels = 0, impostor_pixels = 0, both_pixels = 0;
    double iou = 0.0;                 // silhouette intersection over union
    double depth_error_median = 0.0;  // |distance difference| / R over pixels both cover
    double depth_error_p95 = 0.0;
    double normal_error_median_deg = 0.0;  // angle between the normals, pixels both cover
    double albedo_psnr_db = 0.0;           // sRGB albedo, pixels both cover; 100 when identical
    double color_psnr_db = 0.0;            // shaded sRGB colour, pixels both cover
    double image_psnr_db = 0.0;     // the whole picture, background included (the environment, translucent)
    double shadow_agreement = 1.0;  // share of pixels both cover where both agree on shadowed or lit
    // The march's cost (filled by the caller that rendered the impostor): texture fetches per pixel, mean
    // and most over the pixels impostor fragments ran on (its quad's footprint, misses included).
    double fetches_mean = 0.0;
    uint32_t fetches_max = 0;
    // Every fetch of the view, and that over the pixels the impostor covers: what each pixel it shows costs,
    // the misses around it included (comparable to an octahedral impostor's fixed fetches per pixel; a ray the
    // proxy or the 26-DOP rejects lowers it, where it raises fetches_mean by reading nothing).
    uint64_t fetches_total = 0;
    double fetches_per_covered_pixel = 0.0;
};

ViewMetrics compareFrames(const libtrace::GBuffer& reference, const libtrace::GBuffer& impostor, double radius);

struct Thresholds {  // each one checked only when set
    std::optional<double> min_iou;
    std::optional<double> max_depth_error;  // applies to depth_error_p95
    std::optional<double> max_normal_error_deg;
    std::optional<double> min_albedo_psnr;
    std::optional<double> min_color_psnr;  // applies to color_psnr_db (the modes' colour error)
};

// The worst case over views (the report's `summary`): the lowest IoU and PSNRs, the highest errors, and
// the fetches' mean over views and most.
struct WorstCase {
    double iou_min = 1.0, depth_error_median_max = 0.0, depth_error_p95_max = 0.0, normal_error_median_deg_max = 0.0;
    double albedo_psnr_min = 100.0, color_psnr_min = 100.0, image_psnr_min = 100.0;
    double fetches_mean = 0.0;
    uint32_t fetches_max = 0;
    double fetches_per_covered_pixel_max = 0.0;  // the costliest view's
};
WorstCase worstCase(const std::vector<ViewMetrics>& views);

// The JSON report: per view, a `summary` with the worst case over views, the thresholds and `pass`.
nlohmann::json verificationReport(const std::vector<ViewMetrics>& views, const Thresholds& thresholds,
                                  bool& pass);

// Appends one view to a diff picture: reference | impostor | error heat map (depth error over pixels both
// cover, 0 black to 0.05 R and above white-hot; blue: only the reference covers; magenta: only the
// impostor), sRGB RGB8 rows of width 3 * w; with `color_error` a fourth column, the colour difference
// (grey, 4x the mean absolute sRGB difference), rows of width 4 * w.
void diffRow(const libtrace::GBuffer& reference, const libtrace::GBuffer& impostor, double radius,
             std::vector<uint8_t>& rgb, bool color_error = false);

}  // namespace libbake
