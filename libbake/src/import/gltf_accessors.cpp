// glTF accessors read with every bound checked (tinygltf parses the JSON and the buffers but does not check
// that an accessor fits inside its bufferView and buffer, nor that indices are in range).
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "gltf_reader.h"
#include "libbake/error.h"
#include "libbake/system.h"

namespace libbake {

using tinygltf::Model;
using detail::GltfReader;

namespace {

float componentToFloat(const unsigned char* p, int type, bool normalized) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            std::memcpy(&f, p, 4);
            return f;
        }
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            int8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return normalized ? float(*p) / 255.0f : float(*p);
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? float(v) / 65535.0f : float(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return float(v);
        }
    }
    return 0.0f;
}

uint32_t componentToIndex(const unsigned char* p, int type) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return *p;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
    }
    return UINT32_MAX;
}

// Checks that `count` elements of `elem_size` bytes, `stride` apart, starting at `offset` of bufferView
// `view`, lie inside the view and its buffer; returns a pointer to the first element.
const unsigned char* checkedRange(const Model& model, int view, size_t offset, size_t count, size_t elem_size,
                                  size_t stride, const std::string& what, const std::string& path) {
    if (view < 0 || size_t(view) >= model.bufferViews.size())
        throw Error(ErrorCode::InputCorrupt, path,
                    what + ": bufferView " + std::to_string(view) + " does not exist");
    const tinygltf::BufferView& bv = model.bufferViews[size_t(view)];
    if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size())
        throw Error(ErrorCode::InputCorrupt, path,
                    what + ": buffer " + std::to_string(bv.buffer) + " does not exist");
    const tinygltf::Buffer& buf = model.buffers[size_t(bv.buffer)];
    if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
        throw Error(ErrorCode::InputCorrupt, path,
                    what + ": bufferView " + std::to_string(view) + " lies outside its buffer (" +
                        std::to_string(bv.byteOffset) + "+" + std::to_string(bv.byteLength) + " > " +
                        std::to_string(buf.data.size()) + " bytes)");
    if (count == 0) return buf.data.data() + bv.byteOffset;
    // The last element ends at offset + stride * (count - 1) + elem_size; compute without overflow.
    const size_t avail = bv.byteLength;
    if (offset > avail || elem_size > avail - offset ||
        (count - 1) > (avail - offset - elem_size) / std::max<size_t>(stride, 1))
        throw Error(ErrorCode::InputCorrupt, path,
                    what + ": " + std::to_string(count) + " elements do not fit in bufferView " +
                        std::to_string(view) + " (" + std::to_string(avail) + " bytes)");
    return buf.data.data() + bv.byteOffset + offset;
}

}  // namespace

const unsigned char* GltfReader::elements(const tinygltf::Accessor& a, const std::string& what, size_t& stride) const {
    const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    const int ncomp = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    if (csize <= 0 || ncomp <= 0) fail(what + ": invalid component type or element type");
    const size_t elem = size_t(csize) * size_t(ncomp);
    if (a.count > (size_t(1) << 31)) fail(what + ": absurd element count " + std::to_string(a.count));
    if (a.bufferView < 0) {
        if (!a.sparse.isSparse) fail(what + ": accessor has neither a bufferView nor sparse data");
        // Sparse only: `count` zero elements that no buffer backs. They are free in the file, so they are
        // bounded by what the asset holds (no more elements than its buffers have bytes: a real sparse-only
        // accessor, a morph target's, has its POSITION's count, which a buffer backs), then by the memory guard.
        uint64_t held = 0;
        for (const tinygltf::Buffer& b : model_.buffers) held += b.data.size();
        if (a.count > std::max<uint64_t>(held, 65536))
            fail(what + ": a sparse-only accessor of " + std::to_string(a.count) + " elements in an asset whose buffers hold " +
                 std::to_string(held) + " bytes");
        checkMemory(uint64_t(a.count) * uint64_t(ncomp) * sizeof(float), path_, what + ": " + std::to_string(a.count) + " sparse elements");
        return nullptr;
    }
    stride = elem;
    if (size_t(a.bufferView) < model_.bufferViews.size() && model_.bufferViews[size_t(a.bufferView)].byteStride != 0)
        stride = model_.bufferViews[size_t(a.bufferView)].byteStride;
    if (stride < elem) fail(what + ": byteStride " + std::to_string(stride) + " is smaller than an element");
    return checkedRange(model_, a.bufferView, a.byteOffset, a.count, elem, stride, what, path_);
}

void GltfReader::forEachElement(const tinygltf::Accessor& a, const std::string& what,
                                const std::function<void(size_t, const unsigned char*)>& fn) const {
    size_t stride = 0;
    const unsigned char* base = elements(a, what, stride);
    if (!base) return;
    for (size_t i = 0; i < a.count; ++i) fn(i, base + i * stride);
}

std::vector<float> GltfReader::readFloats(int index, int min_components, int max_components, int& components,
                                          const std::string& what) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
        fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    const int ncomp = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    if (ncomp < min_components || ncomp > max_components || csize <= 0)
        fail(what + ": unexpected accessor type (" + std::to_string(ncomp) + " components)");
    components = ncomp;
    size_t stride = 0;
    elements(a, what, stride);  // every bound checked before anything is allocated from `count`
    std::vector<float> values(a.count * size_t(ncomp), 0.0f);
    forEachElement(a, what, [&](size_t i, const unsigned char* p) {
        for (int c = 0; c < ncomp; ++c)
            values[i * size_t(ncomp) + size_t(c)] =
                componentToFloat(p + size_t(c * csize), a.componentType, a.normalized);
    });
    if (a.sparse.isSparse) {
        const auto& sp = a.sparse;
        if (sp.count < 0 || size_t(sp.count) > a.count)
            fail(what + ": sparse count exceeds the accessor's count");
        const int isize = tinygltf::GetComponentSizeInBytes(uint32_t(sp.indices.componentType));
        if (isize <= 0) fail(what + ": invalid sparse index type");
        const unsigned char* ip =
            checkedRange(model_, sp.indices.bufferView, size_t(sp.indices.byteOffset), size_t(sp.count),
                         size_t(isize), size_t(isize), what + " (sparse indices)", path_);
        const size_t velem = size_t(csize) * size_t(ncomp);
        const unsigned char* vp =
            checkedRange(model_, sp.values.bufferView, size_t(sp.values.byteOffset), size_t(sp.count), velem,
                         velem, what + " (sparse values)", path_);
        for (size_t k = 0; k < size_t(sp.count); ++k) {
            uint32_t target = componentToIndex(ip + k * size_t(isize), sp.indices.componentType);
            if (target >= a.count) fail(what + ": sparse index " + std::to_string(target) + " out of range");
            for (int c = 0; c < ncomp; ++c)
                values[target * size_t(ncomp) + size_t(c)] =
                    componentToFloat(vp + k * velem + size_t(c * csize), a.componentType, a.normalized);
        }
    }
    for (float v : values)
        if (!std::isfinite(v))
            throw Error(ErrorCode::BadGeometry, path_, what + ": non-finite value (NaN or Inf)");
    return values;
}

std::vector<uint32_t> GltfReader::readIndices(int index, const std::string& what) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
        fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[size_t(index)];
    if (tinygltf::GetNumComponentsInType(uint32_t(a.type)) != 1) fail(what + ": indices must be scalars");
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail(what + ": indices must be unsigned integers");
    if (a.sparse.isSparse) fail(what + ": sparse index accessors are not supported");
    size_t stride = 0;
    elements(a, what, stride);  // every bound checked before anything is allocated from `count`
    std::vector<uint32_t> idx(a.count);
    forEachElement(a, what,
                   [&](size_t i, const unsigned char* p) { idx[i] = componentToIndex(p, a.componentType); });
    return idx;
}

}  // namespace libbake
