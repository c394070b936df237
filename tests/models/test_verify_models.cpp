// Every shared model baked and verified against itself from the 28 default views, with the bounds each
// one reaches written down and why it reaches no better. Rendered at the defaults (the hierarchical march,
// the default filter): what users get. The marches' trade is measured in bench/bench_march.cpp and
// bench/bench_preview.cpp, not asserted here.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/load_mesh.h"
#include "libbake/frames.h"
#include "libbake/verify.h"
#include "libpreview/verify_atlas.h"
#include "models.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

struct ModelBound {
    const char* file;
    double min_iou, max_depth_p95, max_normal_median_deg;
    double min_albedo_psnr;  // 0: the model has no colour (albedo is white on both sides)
    const char* reason;
    // Views that cannot reach the normal bound, by construction, with their own (elevation within this many
    // degrees of the horizon; 0: none): an open sheet seen edge-on shows its shell's side.
    double edge_on_deg = 0.0, edge_on_normal_deg = 0.0;
};

// Bounds measured at a 256^2 bake with the default axes (auto: 3 on every model but the open sheet),
// 128^2 views, the default march (hierarchical) and filter (smooth on multi-axis atlases). In brackets
// one axis (`--axes 1`, nearest, the version-1 bake) with the linear march at 64 + 8 steps: IoU, depth
// p95, normal median, albedo. bench_march lists both marches on the same atlases.
const ModelBound kBounds[] = {
    {"Box.glb", 0.995, 0.005, 1.0, 60.0, "closed box: three axes see every face straight on [0.995, 0.0053, 0.00, 64.9]"},
    {"Duck.glb", 0.985, 0.01, 1.0, 27.0, "closed; the beak and tail are a few texels thick [0.982, 0.0093, 3.6, 25.8]"},
    {"bunny_closed.off", 0.98, 0.01, 1.0, 0.0, "closed scan; ears a few texels thick at 256^2 [0.978, 0.0098, 5.2]"},
    {"bun_zipper.ply", 0.98, 0.02, 1.5, 0.0,
     "open scan, one open piece: by topology every crossing is a 1-texel shell, so through its holes the "
     "impostor shows the inside as the mesh does (depth p95 0.0136; 0.853 when the counter paired its "
     "crossings and filled it, --open-surfaces rays); the hollow scan's silhouette texels are shells seen "
     "edge-on: IoU 0.985 (0.989 filled), normal median 1.38 deg (0.47) [0.976, 0.85, 6.9]"},
    {"spot/spot_triangulated.obj", 0.98, 0.01, 0.5, 0.0, "closed; horns and ears thin [0.980, 0.0098, 1.6]"},
    {"MorphPrimitivesTest/MorphPrimitivesTest.gltf", 0.91, 0.03, 0.5, 16.0,
     "a single open sheet facing one axis, so auto bakes that one: a 1-texel shell; edge-on views see its "
     "thickness, not the sheet: the hierarchical march finds that shell in every column (0.913; the linear "
     "march at 64 steps missed some of it: 0.930) [the same]. Seen edge-on (the horizontal views) the pixels "
     "are the shell's side, whose normal faces the viewer while the sheet's lies in the view plane: 90 deg "
     "by construction, bounded there at 90.5; 0.00 from every other view",
     1.0, 90.5},
    {"FlightHelmet/FlightHelmet.gltf", 0.98, 0.015, 2.0, 25.0,
     "82 thin pieces, up to 32 boundaries per texel truncated to 8 layers (stated in the manifest); the lens "
     "rims and straps at grazing views [0.971, 0.017, 9.6, 19.2]"},
    {"kenney/grass-trees-tall.glb", 0.96, 0.01, 0.5, 28.0,
     "thin trunks and crossing leaves; straight down, the ground slab's edge texels (solid to the texel's "
     "edge) are found in every column they cover: 0.965 (linear at 64 steps 0.974) [0.970, 0.020, 3.0, 22.0]"},
    {"kenney/grass-small.glb", 0.955, 0.05, 2.0, 42.0,
     "every face duplicated back to back: each crossing is a zero-thickness pair, baked as a 1-texel "
     "shell (thin-shell rule); three axes see the blades straight on [0.22, 1.3, 84, 23.4]"},
    {"AlphaBlendModeTest.glb", 0.95, 0.6, 1.0, 13.5,
     "cut-out cards (alpha MASK) and single-sided panels: shells 1 texel thick, cut edges a texel off; IoU "
     "a little below one axis's 0.961 (the cards' cut edges) [0.961, 0.47, 28, 13.4]"},
    {"Fox.glb", 0.965, 0.01, 1.0, 24.0,
     "rest pose; thin legs and ears; 576 faceted triangles, which three axes see flat [0.958, 0.0083, 9.6, 17.5]"},
    {"RiggedFigure.glb", 0.975, 0.01, 0.5, 58.0,
     "rest pose; thin limbs; flat faces parallel to one axis, straight on to another [0.959, 0.029, 7.4, 23.3]"},
    {"AnimatedMorphCube.glb", 0.995, 0.005, 1.0, 60.0, "rest weights: a cube [0.995, 0.0053, 0.00, 64.0]"},
    {"BoxAnimated.glb", 0.995, 0.005, 1.0, 28.0,
     "rest pose: a small box inside a hollow one, both open pieces (82 boundary edges), so shells by topology; "
     "from below, through the hollow box's open side, the inner box's outline is a pixel off: albedo 29.4 dB "
     "(40.0 with --open-surfaces rays) [0.996, 0.0010, 0.00, 24.7]"},
};

// Bakes `file` at `res`, verifies it from the 28 default views at `size` (the default march); the report.
nlohmann::json bakeAndVerify(const std::string& file, int res, int size, libpreview::RenderOptions ro = {},
                             bool filter_given = false) {
    LoadedMesh lm = loadMesh(modelPath(file));
    const fs::path dir = fs::temp_directory_path() / ("impostor-verify-" + std::to_string(getpid()));
    BakeSettings s;
    s.resolution = res;
    BakeResult r = bake(lm.mesh, s);
    writeAtlas(dir.string(), r, s, describeSource(modelPath(file)));
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer(dir.string());
    libpreview::VerifyOptions vo;  // the 28 default views, orbit at 3 R
    vo.rig.width = vo.rig.height = size;
    vo.render = ro;
    if (!filter_given) vo.render.filter = libpreview::defaultFilter(ro.lighting.mode, int(renderer.atlas().bakes.size()));
    const libpreview::VerifyResult result = libpreview::verifyAtlas(renderer, staticFrames(std::move(lm)), vo);
    fs::remove_all(dir);
    bool pass = false;
    return verificationReport(result.views, Thresholds{}, pass);
}

// gtest prints parameters as bytes without this.
void PrintTo(const ModelBound& b, std::ostream* os) {
    *os << b.file;
}

}  // namespace

class VerifyModel : public ::testing::TestWithParam<ModelBound> {};

TEST_P(VerifyModel, ReachesItsStatedBounds) {
    REQUIRE_MODELS();
    const ModelBound& b = GetParam();
    const nlohmann::json report = bakeAndVerify(b.file, 256, 128);
    const nlohmann::json& sm = report["summary"];
    std::printf("%s: IoU min %.4f, depth p95 max %.4f R, normal median max %.2f deg, albedo PSNR min %.1f dB (%s)\n",
                b.file, sm["iou_min"].get<double>(), sm["depth_error_p95_max"].get<double>(),
                sm["normal_error_median_deg_max"].get<double>(), sm["albedo_psnr_min"].get<double>(), b.reason);
    EXPECT_GE(sm["iou_min"].get<double>(), b.min_iou) << b.reason;
    EXPECT_LE(sm["depth_error_p95_max"].get<double>(), b.max_depth_p95) << b.reason;
    // The normal bound per view: edge-on views of an open sheet (where the model says so) have their own.
    for (const nlohmann::json& v : report["views"]) {
        const bool edge_on = std::abs(v["elevation"].get<double>()) < b.edge_on_deg;
        EXPECT_LE(v["normal_error_median_deg"].get<double>(), edge_on ? b.edge_on_normal_deg : b.max_normal_median_deg)
            << v["name"].get<std::string>() << ": " << b.reason;
    }
    if (b.min_albedo_psnr > 0.0) {
        EXPECT_GE(sm["albedo_psnr_min"].get<double>(), b.min_albedo_psnr) << b.reason;
    }
}

INSTANTIATE_TEST_SUITE_P(All, VerifyModel, ::testing::ValuesIn(kBounds), [](const auto& param) {
    std::string n = fs::path(param.param.file).stem().string();
    for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return n;
});

// The level the project promises on closed real scans: the bunny baked at 512^2, default views.
TEST(VerifyLevel, ClosedBunnyAt512) {
    REQUIRE_MODELS();
    const nlohmann::json sm = bakeAndVerify("bunny_closed.off", 512, 256)["summary"];
    const double iou = sm["iou_min"].get<double>(), p95 = sm["depth_error_p95_max"].get<double>(),
                 nmed = sm["normal_error_median_deg_max"].get<double>();
    std::printf("bunny_closed at 512^2: IoU min %.4f, depth p95 max %.4f R, normal median max %.2f deg\n",
                iou, p95, nmed);
    EXPECT_GE(iou, 0.98);
    EXPECT_LE(p95, 0.02);
    EXPECT_LE(nmed, 5.0);
}

// The translucent mode on the shared models that are meant to be seen through (alpha-blended lenses and
// panels) and on closed ones made of glass: the whole object refracts with IOR 1.5 (one optical material
// per impostor), against the reference tracer's same optics. Colour PSNR over pixels both cover; the
// bounds are what each reaches, with the reason it reaches no better.
struct TranslucentBound {
    const char* file;
    double min_iou, min_color_psnr;
    const char* reason;
};

const TranslucentBound kTranslucent[] = {
    // Measured: Duck 15.8, bunny 13.3, FlightHelmet 18.1, AlphaBlendModeTest 12.0 dB.
    {"Duck.glb", 0.975, 14.0,
     "closed: two refractions; the checker floor's hard edges turn small direction errors into full "
     "black-white differences"},
    {"bunny_closed.off", 0.975, 12.0,
     "closed scan: its bumpy surface scatters refracted rays over many checker cells, so a normal a degree "
     "off lands in another cell (the pictures agree to the eye)"},
    {"FlightHelmet/FlightHelmet.gltf", 0.95, 16.0,
     "82 open thin pieces: the impostor refracts through 1-texel shells (thin-shell rule), the reference "
     "through single-sided sheets it counts as one crossing each, so paths part after the first sheet; "
     "8 of up to 32 boundaries kept"},
    {"AlphaBlendModeTest.glb", 0.9, 10.0,
     "single-sided panels: the same thin-sheet difference as the helmet, and a backdrop seen through them"},
};

void PrintTo(const TranslucentBound& b, std::ostream* os) {
    *os << b.file;
}

class VerifyTranslucent : public ::testing::TestWithParam<TranslucentBound> {};

TEST_P(VerifyTranslucent, ReachesItsStatedBounds) {
    REQUIRE_MODELS();
    const TranslucentBound& b = GetParam();
    libpreview::RenderOptions ro;
    ro.lighting.mode = libtrace::ShadingMode::Translucent;
    ro.filter = libpreview::defaultFilter(ro.lighting.mode);  // --filter auto
    const nlohmann::json sm = bakeAndVerify(b.file, 256, 128, ro)["summary"];
    std::printf("%s translucent: IoU min %.4f, colour PSNR min %.1f dB, picture PSNR min %.1f dB (%s)\n",
                b.file, sm["iou_min"].get<double>(), sm["color_psnr_min"].get<double>(),
                sm["image_psnr_min"].get<double>(), b.reason);
    EXPECT_GE(sm["iou_min"].get<double>(), b.min_iou) << b.reason;
    EXPECT_GE(sm["color_psnr_min"].get<double>(), b.min_color_psnr) << b.reason;
}

INSTANTIATE_TEST_SUITE_P(All, VerifyTranslucent, ::testing::ValuesIn(kTranslucent), [](const auto& param) {
    std::string n = fs::path(param.param.file).stem().string();
    for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return n;
});
