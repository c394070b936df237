#include "gltf_document.h"

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>

#include "libbake/error.h"
#include "libbake/input_file.h"

namespace libbake::detail {

namespace {

using nlohmann::json;

uint32_t le32(const std::string& b, size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}

[[noreturn]] void corrupt(const std::string& path, const std::string& why) {
    throw Error(ErrorCode::InputCorrupt, path, why);
}

// A whole number from lo to hi where the key is present; `fallback` where it is not.
int64_t wholeKey(const json& obj, const char* key, int64_t lo, int64_t hi, int64_t fallback, const std::string& at,
                 const std::string& path) {
    if (!obj.contains(key)) return fallback;
    const json& v = obj[key];
    const std::string name = at + "." + key;
    if (!v.is_number_integer()) corrupt(path, name + " must be a whole number, not " + printable(v.dump(), 40));
    const bool big = v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(INT64_MAX);
    const int64_t i = big ? INT64_MAX : v.get<int64_t>();
    if (i < lo || i > hi)
        corrupt(path, name + " is " + printable(v.dump(), 40) + ", not " + std::to_string(lo) + " to " + std::to_string(hi));
    return i;
}

void checkBufferViews(const json& doc, const std::string& path) {
    if (!doc.contains("bufferViews")) return;
    const json& views = doc["bufferViews"];
    if (!views.is_array()) corrupt(path, "bufferViews must be a list");
    const json& buffers = doc.contains("buffers") && doc["buffers"].is_array() ? doc["buffers"] : json::array();
    for (size_t i = 0; i < views.size(); ++i) {
        const json& v = views[i];
        const std::string at = "bufferViews[" + std::to_string(i) + "]";
        if (!v.is_object()) corrupt(path, at + " must be an object");
        const int64_t buffer = wholeKey(v, "buffer", 0, int64_t(buffers.size()) - 1, -1, at, path);
        if (buffer < 0) corrupt(path, at + ".buffer is missing");
        const int64_t offset = wholeKey(v, "byteOffset", 0, INT64_MAX / 2, 0, at, path);
        const int64_t length = wholeKey(v, "byteLength", 1, INT64_MAX / 2, -1, at, path);
        if (length < 0) corrupt(path, at + ".byteLength is missing");
        const int64_t stride = wholeKey(v, "byteStride", 4, 252, 0, at, path);
        if (stride % 4) corrupt(path, at + ".byteStride " + std::to_string(stride) + " is not a multiple of 4");
        const json& b = buffers[size_t(buffer)];
        const int64_t declared = b.is_object() ? wholeKey(b, "byteLength", 1, INT64_MAX / 2, -1,
                                                          "buffers[" + std::to_string(buffer) + "]", path)
                                               : -1;
        if (declared >= 0 && offset + length > declared)
            corrupt(path, at + " (" + std::to_string(offset) + " + " + std::to_string(length) + " bytes) lies outside its buffer " +
                              std::to_string(buffer) + " (" + std::to_string(declared) + " bytes)");
    }
}

void checkAccessors(const json& doc, const std::string& path) {
    if (!doc.contains("accessors")) return;
    const json& list = doc["accessors"];
    if (!list.is_array()) corrupt(path, "accessors must be a list");
    for (size_t i = 0; i < list.size(); ++i) {
        const json& a = list[i];
        const std::string at = "accessors[" + std::to_string(i) + "]";
        if (!a.is_object()) corrupt(path, at + " must be an object");
        wholeKey(a, "byteOffset", 0, INT64_MAX / 2, 0, at, path);
        if (wholeKey(a, "count", 1, INT64_MAX / 2, -1, at, path) < 0) corrupt(path, at + ".count is missing");
        const int64_t type = wholeKey(a, "componentType", 5120, 5126, -1, at, path);
        if (type < 0 || type == 5124) corrupt(path, at + ".componentType must be one of 5120, 5121, 5122, 5123, 5125, 5126");
        if (a.contains("bufferView")) wholeKey(a, "bufferView", 0, INT32_MAX, 0, at, path);
    }
}

}  // namespace

std::string gltfJson(const std::string& bytes, bool glb, const std::string& path) {
    if (!glb) return bytes;
    if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0)
        corrupt(path, "not a valid glTF 2.0 file: not a GLB (no \"glTF\" magic and header)");
    const uint32_t version = le32(bytes, 4), length = le32(bytes, 8);
    if (version != 2)
        corrupt(path, "not a valid glTF 2.0 file: a GLB of version " + std::to_string(version) + " (version 2 is read)");
    if (length > bytes.size() || length < 20)
        corrupt(path, "not a valid glTF 2.0 file: its GLB header says " + std::to_string(length) + " bytes, the file has " +
                          std::to_string(bytes.size()));
    const uint32_t chunk = le32(bytes, 12), type = le32(bytes, 16);
    if (type != 0x4E4F534Au) corrupt(path, "not a valid glTF 2.0 file: the GLB's first chunk is not its JSON");
    if (chunk > length - 20)
        corrupt(path, "not a valid glTF 2.0 file: the GLB's JSON chunk of " + std::to_string(chunk) + " bytes runs past the file");
    return bytes.substr(20, chunk);
}

void checkGltfDocument(const std::string& text, const std::string& path) {
    checkJsonDepth(text, path);
    const json doc = json::parse(text, nullptr, false);
    if (doc.is_discarded()) return;  // tinygltf says what is wrong with it
    if (!doc.is_object()) corrupt(path, "not a glTF document (its JSON is not an object)");
    checkBufferViews(doc, path);
    checkAccessors(doc, path);
}

}  // namespace libbake::detail
