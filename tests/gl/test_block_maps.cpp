// Block-compressed maps drawn (--textures bc and astc): the preview uploads the BC5 normals and BC1/BC3 albedo,
// or the ASTC 4x4 ones, as the files hold them, and verify's figures against the real mesh stay within stated bounds of the PNG atlas's
// on man-made shapes (a cube with a colour per face, stacked boards, a torus through a box) and on a
// half-transparent one (BC3). The silhouette and depth do not move: depth stays PNG.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "analytic.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/ktx2.h"
#include "libpreview/gl_context.h"
#include "libpreview/impostor_renderer.h"
#include "libpreview/verify_atlas.h"

namespace fs = std::filesystem;
using namespace libbake;

namespace {

WorstCase verifyAt(const fs::path& dir, const libtrace::Mesh& mesh) {
    libpreview::GlContext gl(64, 64);
    libpreview::ImpostorRenderer renderer(dir.string());
    libpreview::VerifyOptions vo;
    vo.rig.width = vo.rig.height = 128;
    LoadedMesh lm;
    lm.mesh = mesh;
    return worstCase(libpreview::verifyAtlas(renderer, staticFrames(std::move(lm)), vo).views);
}

fs::path bakeTo(const libtrace::Mesh& mesh, TextureEncoding t, const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / ("impostor-bc-" + std::to_string(getpid()) + "-" + name);
    fs::remove_all(dir);
    BakeSettings s;
    s.resolution = 128;
    s.textures = t;
    SourceInfo src;
    src.path = name;
    src.format = "generated";
    writeAtlas(dir.string(), bake(mesh, s), s, src);
    return dir;
}

// A box on three stacked boards (thin, a few texels apart), a colour per face.
libtrace::Mesh boards() {
    libtrace::Mesh plates;
    for (int k = 0; k < 3; ++k) {
        libtrace::Mesh b = analytic::colouredCube(glm::dvec3(0.0), 0.5, 1);
        for (glm::dvec3& p : b.positions) p = glm::dvec3(p.x * 1.4, p.y * 0.06 - 0.45 + 0.2 * k, p.z * 0.9);
        plates = k ? analytic::merged(plates, b) : b;
    }
    return analytic::merged(analytic::colouredCube(glm::dvec3(0.0, 0.3, 0.0), 0.3, 1), plates);
}

}  // namespace

TEST(BlockMaps, DrawnWithinTheirBoundsOfThePngAtlasOnManMadeShapes) {
    struct Case {
        std::string name;
        libtrace::Mesh mesh;
    };
    const Case cases[] = {
        {"cube", analytic::colouredCube(glm::dvec3(0.05, 0.0, -0.02), 0.5, 2)},
        {"boards", boards()},
        {"torus-box", analytic::merged(analytic::colouredCube(glm::dvec3(0.1, 0.0, 0.0), 0.5, 2),
                                       analytic::torus(glm::dvec3(0.0, 0.2, 0.1), 0.6, 0.15, 48, 16))},
    };
    for (const Case& c : cases) {
        const fs::path png = bakeTo(c.mesh, TextureEncoding::Png, c.name + "-png");
        const WorstCase p = verifyAt(png, c.mesh);
        for (TextureEncoding t : {TextureEncoding::Bc, TextureEncoding::Astc}) {
            const std::string what = c.name + " " + textureEncodingNames()[size_t(t)];
            const fs::path bc = bakeTo(c.mesh, t, what);
            const WorstCase b = verifyAt(bc, c.mesh);
            // Silhouette and depth come from the depth maps alone, which stay PNG: equal.
            EXPECT_DOUBLE_EQ(b.iou_min, p.iou_min) << what;
            EXPECT_DOUBLE_EQ(b.depth_error_p95_max, p.depth_error_p95_max) << what;
            // Normals: the worst view's median within 1.5 degrees of the PNG atlas's (BC5 or ASTC of 8-bit
            // octahedral coordinates: about 0.3 degrees median on flat faces, more in blocks across a crease).
            EXPECT_LT(b.normal_error_median_deg_max, p.normal_error_median_deg_max + 1.5) << what;
            // Albedo: one colour per face, so a block away from an edge decodes within 565 rounding (BC1) or
            // exactly (ASTC's constant blocks); the worst view loses at most 1 dB. (The PNG atlases' own worst
            // views are 19-27 dB on these vertex-coloured shapes at 128^2: the error is at the faces' edges,
            // where a texel's colour is the neighbouring face's, and compression does not change it.)
            EXPECT_GT(b.albedo_psnr_min, p.albedo_psnr_min - 1.0) << what << ": PNG " << p.albedo_psnr_min;
            fs::remove_all(bc);
        }
        fs::remove_all(png);
    }
}

TEST(BlockMaps, HalfTransparentAlbedoKeepsItsAlpha) {
    // Only the -x face is half transparent: the x axis's bake sees it, the y and z axes' do not, and all
    // three share one texture, so one format (a bake once wrote BC1 for some axes and BC3 for others, and
    // refused its own atlas): BC3 with bc, and ASTC, which codes alpha with the colour, with astc.
    libtrace::Mesh m = analytic::colouredCube(glm::dvec3(0.0), 0.5, 2);
    for (size_t v = 0; v < m.colors.size() / 6; ++v) m.colors[v].a = 0.5f;
    const fs::path png = bakeTo(m, TextureEncoding::Png, "alpha-png");
    const WorstCase p = verifyAt(png, m);
    for (TextureEncoding t : {TextureEncoding::Bc, TextureEncoding::Astc}) {
        const std::string what = std::string("alpha-") + textureEncodingNames()[size_t(t)];
        const fs::path dir = bakeTo(m, t, what);
        const Atlas a = readAtlas(dir.string());
        ASSERT_EQ(a.bakes.size(), 3u);
        EXPECT_EQ(a.albedo_blocks, uint32_t(t == TextureEncoding::Bc ? VkFormat::BC3_SRGB_BLOCK : VkFormat::ASTC_4x4_SRGB_BLOCK));
        size_t covered = 0, off = 0, half = 0;
        float worst = 0.0f;
        for (size_t k = 0; k < a.bakes.size(); ++k) {
            const LayerStack st = readAtlasLayers(a, k);
            for (size_t i = 0; i < st.depth.size(); ++i)
                if (st.depth[i] < 1.0f) {
                    const float al = st.albedoAt(i).a, e = std::min(std::abs(al - 0.5f), std::abs(al - 1.0f));
                    ++covered, half += al < 0.75f;
                    off += e > 1.0f / 255.0f;
                    worst = std::max(worst, e);
                }
        }
        ASSERT_GT(covered, 1000u) << what;
        EXPECT_GT(half, 100u) << what;
        // A block of one alpha decodes exactly (BC3: its BC4 endpoints; ASTC: its constant-colour encoding); at
        // the -x face's rim a block holds both, 0.5 and 1, which are its endpoints: within a step of 8 bits too
        // (measured for ASTC: every texel within 0.002).
        EXPECT_EQ(off, 0u) << what << ": worst " << worst;
        // Drawn: the preview uploads the blocks and verify runs.
        const WorstCase w = verifyAt(dir, m);
        EXPECT_DOUBLE_EQ(w.iou_min, p.iou_min) << what;
        EXPECT_GT(w.albedo_psnr_min, p.albedo_psnr_min - 1.0) << what << ": PNG " << p.albedo_psnr_min;
        fs::remove_all(dir);
    }
    fs::remove_all(png);
}
