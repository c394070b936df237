// The glTF asset's images decoded on first use (gltf_reader.h, ImageCache).
#include <cstring>

#include "gltf_reader.h"
#include "libbake/system.h"

namespace libbake::detail {

namespace {

uint32_t be32(const std::vector<unsigned char>& b, size_t at) {
    return uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 | uint32_t(b[at + 2]) << 8 | uint32_t(b[at + 3]);
}

// Width and height from a PNG's IHDR or a JPEG's frame header, without decoding; false for anything else.
bool imageSize(const std::vector<unsigned char>& b, uint32_t& w, uint32_t& h) {
    static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (b.size() >= 24 && std::memcmp(b.data(), png, 8) == 0 && std::memcmp(b.data() + 12, "IHDR", 4) == 0) {
        w = be32(b, 16);
        h = be32(b, 20);
        return true;
    }
    if (b.size() < 4 || b[0] != 0xff || b[1] != 0xd8) return false;
    for (size_t at = 2; at + 9 < b.size();) {
        if (b[at] != 0xff) return false;
        const unsigned char marker = b[at + 1];
        if (marker == 0xff) {  // fill byte
            ++at;
            continue;
        }
        const size_t length = size_t(b[at + 2]) << 8 | b[at + 3];
        const bool frame = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
        if (frame) {
            h = uint32_t(b[at + 5]) << 8 | b[at + 6];
            w = uint32_t(b[at + 7]) << 8 | b[at + 8];
            return true;
        }
        if (length < 2) return false;
        at += 2 + length;
    }
    return false;
}

}  // namespace

const tinygltf::Image* ImageCache::decoded(int index, std::string& why) {
    const std::lock_guard<std::mutex> guard(lock_);
    auto it = done_.find(index);
    if (it == done_.end()) {
        const tinygltf::Image& source = model_.images[size_t(index)];
        auto img = std::make_unique<tinygltf::Image>(source);
        std::string reason;
        uint32_t w = 0, h = 0;
        if (!source.as_is) {
            // Not kept encoded (decoded by another loader): as it is.
        } else if (source.image.empty()) {
            reason = "has no data";
        } else if (!imageSize(source.image, w, h)) {
            reason = "is neither a PNG nor a JPEG";
        } else if (w == 0 || h == 0 || w > 16384 || h > 16384) {
            reason = "is " + std::to_string(w) + " x " + std::to_string(h) + " (a texture is 1 to 16384 texels a side)";
        } else if (uint64_t(w) * h * 8 * 2 > memoryBudgetBytes()) {
            reason = "is " + std::to_string(w) + " x " + std::to_string(h) + ", more than the memory available to decode it";
        } else {
            std::string err, warn;
            if (!tinygltf::LoadImageData(img.get(), index, &err, &warn, 0, 0, source.image.data(), int(source.image.size()),
                                         nullptr))
                reason = "could not be decoded" + (err.empty() ? std::string() : ": " + oneLine(err));
            img->as_is = false;
        }
        it = done_.emplace(index, std::make_pair(reason.empty() ? std::move(img) : nullptr, reason)).first;
    }
    why = it->second.second;
    return it->second.first.get();
}

}  // namespace libbake::detail
