// libFuzzer target: the atlas reader. The input is manifest.json of a real atlas folder (a small sphere
// baked once at start-up, with its block maps, BC and ASTC, beside its PNGs); readAtlas, readAtlasLayers, readBlockMap and
// readShaderData must answer every manifest with libbake::Error or
// an atlas, never a crash or an allocation the images do not back.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "analytic.h"
#include "libbake/atlas.h"
#include "libbake/bake.h"
#include "libbake/error.h"
#include "libbake/shader_data.h"

namespace {

const std::string& atlasDir() {
    static const std::string dir = [] {
        const auto d = std::filesystem::temp_directory_path() / ("impostor-fuzz-atlas-" + std::to_string(getpid()));
        libbake::BakeSettings s;
        s.resolution = 16;
        const libbake::BakeResult r = libbake::bake(analytic::sphere(glm::dvec3(0.0), 1.0, 2), s);
        libbake::SourceInfo src;
        src.path = "sphere";
        src.format = "generated";
        libbake::writeAtlas(d.string(), r, s, src);
        // The same sphere's block maps (--textures bc) beside its PNGs, so a version-4 manifest (the seed
        // manifest_bc.json) reaches the KTX2 arrays' reader and decoder.
        const auto bc = d.string() + "-bc";
        s.textures = libbake::TextureEncoding::Bc;
        libbake::writeAtlas(bc, r, s, src);
        for (const char* f : {"normal_layers.ktx2", "normal_x_layers.ktx2", "normal_y_layers.ktx2"})
            if (std::filesystem::exists(bc + "/" + f)) std::filesystem::copy_file(bc + "/" + f, d / f);
        std::filesystem::remove_all(bc);
        // And its ASTC ones (--textures astc) under names of their own (the seed manifest_astc.json).
        s.textures = libbake::TextureEncoding::Astc;
        libbake::writeAtlas(bc, r, s, src);
        for (const char* f : {"layers.ktx2", "x_layers.ktx2", "y_layers.ktx2"})
            if (std::filesystem::exists(bc + "/normal_" + f))
                std::filesystem::copy_file(bc + "/normal_" + f, d / (std::string("normal_astc_") + f));
        std::filesystem::remove_all(bc);
        static std::string keep = d.string();
        std::atexit([] { std::error_code ec; std::filesystem::remove_all(keep, ec); });
        return d.string();
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string dir = atlasDir();
    {
        std::ofstream f(dir + "/manifest.json", std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        const libbake::Atlas a = libbake::readAtlas(dir);
        for (size_t k = 0; k < a.bakes.size(); ++k) {
            libbake::readAtlasLayers(a, k);
            if (a.normal_blocks) libbake::readBlockMap(a, k, "normal");
            if (a.albedo_blocks) libbake::readBlockMap(a, k, "albedo");
        }
        libbake::readShaderData(a);  // the manifest's shader_data block against the stored KTX2 files
        libbake::describeAtlas(a);
        a.frameAt(0.5);
    } catch (const libbake::Error&) {
    }
    return 0;
}
