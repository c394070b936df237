// libFuzzer target: the KTX2 reader (libbake/ktx2.h), as the shader data's files reach it. Every input is
// answered with libbake::Error or a texture whose levels hold exactly what its header says, never a crash,
// a read past the input or an allocation the header's limits do not allow; a block format's blocks decode.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "libbake/block_compression.h"
#include "libbake/error.h"
#include "libbake/ktx2.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    try {
        // At most 1024 a side and 64 MiB of levels: what the fuzzer's memory limit leaves room for.
        const libbake::Ktx2Image img = libbake::parseKtx2(bytes, "fuzz.ktx2", 1024, uint64_t(64) << 20);
        for (int k = 0; k < int(img.levels.size()); ++k)
            if (img.levels[size_t(k)].size() != img.levelBytes(k)) std::abort();
        // What it read writes again and reads back the same.
        if (libbake::parseKtx2(libbake::serializeKtx2(img, 1), "again.ktx2").levels != img.levels) std::abort();
        // A block format's first image decodes (BC1/BC3 through libsquish, BC4/BC5 here, ASTC through astcenc)
        // within its bytes.
        if (libbake::vkFormatBlockSide(img.vk_format) == 4 && img.width <= 256 && img.height <= 256) {
            const std::vector<uint8_t> px = libbake::decompressBlocks(img.levels[0].data(), img.width, img.height, img.vk_format);
            if (px.size() != size_t(img.width) * size_t(img.height) * 4) std::abort();
        }
    } catch (const libbake::Error&) {
    }
    return 0;
}
