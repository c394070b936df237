// OFF in one pass: the keyword [ST][C][N]OFF alone on its line (or "OFF BINARY"), then the vertex, face and
// edge counts, vertices "x y z [nx ny nz] [r g b [a]] [s t]" as the keyword's N, C and ST say (colours 0-1,
// or 0-255 when any exceeds 1), faces "k i1 .. ik [colour]" of 3 to 65 536 vertices; '#' starts a comment.
// Binary OFF: big-endian int32 counts, float32 vertices, faces of an int32 count, its indices and a count of
// float32 colour components. OpenMesh's reader, used before 2026-12-17, hung on a face of -1 or 1e11
// vertices and allocated from counts it had not checked: every count here is bounded by the file's size
// before anything is reserved from it.
#include <cstring>
#include <set>
#include <string_view>

#include "mesh_building.h"
#include "text_scan.h"

namespace libbake::detail {

namespace {

struct OffFlags {
    bool texture = false, color = false, normal = false;
};

OffFlags offFlags(std::string_view keyword) {
    OffFlags f;
    f.texture = keyword.substr(0, 2) == "ST";
    if (f.texture) keyword.remove_prefix(2);
    f.color = !keyword.empty() && keyword[0] == 'C';
    if (f.color) keyword.remove_prefix(1);
    f.normal = !keyword.empty() && keyword[0] == 'N';
    return f;
}

uint32_t bigEndian32(const std::string& bytes, size_t at) {
    return uint32_t(uint8_t(bytes[at])) << 24 | uint32_t(uint8_t(bytes[at + 1])) << 16 |
           uint32_t(uint8_t(bytes[at + 2])) << 8 | uint32_t(uint8_t(bytes[at + 3]));
}

void readBinary(const TextErrors& err, const std::string& bytes, size_t at, const OffFlags& flags, LoadedMesh& out) {
    if (flags.color || flags.normal || flags.texture)
        err.corrupt(0, "binary OFF with colours, normals or texture coordinates is not read (plain OFF BINARY is)");
    at = std::min(at, bytes.size());  // the keyword's line ran to the end of the file
    auto need = [&](uint64_t n, const char* what) {  // never at + n: it must not wrap
        if (n > bytes.size() - at) err.corrupt(0, std::string("truncated binary off: ") + what);
    };
    need(12, "the counts");
    const uint32_t nv = bigEndian32(bytes, at), nf = bigEndian32(bytes, at + 4);
    at += 12;
    if (nv > 0x7fffffffu || nf > 0x7fffffffu || uint64_t(nv) * 12 + uint64_t(nf) * 16 > bytes.size() - at)
        err.corrupt(0, "truncated binary off: " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                           " faces cannot fit in the file");
    libtrace::Mesh& m = out.mesh;
    m.positions.resize(nv);
    for (uint32_t i = 0; i < nv; ++i, at += 12)
        for (int c = 0; c < 3; ++c) {
            const uint32_t u = bigEndian32(bytes, at + size_t(c) * 4);
            float x;
            std::memcpy(&x, &u, 4);
            m.positions[i][c] = x;
        }
    std::vector<uint32_t> face;
    for (uint32_t i = 0; i < nf; ++i) {
        need(4, "a face's count");
        const uint32_t k = bigEndian32(bytes, at);
        at += 4;
        if (k < 3 || k > kMaxFaceVertices)
            err.corrupt(0, "face " + std::to_string(i) + " has " + std::to_string(k) + " vertices (3 to 65536)");
        need(uint64_t(k) * 4 + 4, "a face's indices");
        face.clear();
        for (uint32_t j = 0; j < k; ++j, at += 4) {
            const uint32_t v = bigEndian32(bytes, at);
            if (v >= nv) err.corrupt(0, "face " + std::to_string(i) + " has an index out of range (" + std::to_string(nv) + " vertices)");
            face.push_back(v);
        }
        const uint32_t colors = bigEndian32(bytes, at);
        at += 4;
        if (colors > 4) err.corrupt(0, "face " + std::to_string(i) + " has " + std::to_string(colors) + " colour components (0 to 4)");
        need(uint64_t(colors) * 4, "a face's colour");
        at += size_t(colors) * 4;
        addFan(m, face);
    }
    out.float32_positions = true;
    computeNormals(m);
}

// The keyword, then the counts (nv, nf, ne) on the next non-comment line; true for OFF BINARY (`body` is
// where its binary part starts).
bool readHeader(const TextErrors& err, LineReader& lines, OffFlags& flags, int64_t counts[3], size_t& body) {
    static const std::set<std::string_view> keywords = {"OFF", "COFF", "NOFF", "CNOFF", "STOFF", "STCOFF", "STNOFF", "STCNOFF"};
    std::vector<std::string_view> w;
    std::string_view line;
    do {
        if (!lines.next(line)) err.corrupt(0, "not an OFF file: no \"OFF\" and vertex, face and edge counts");
        splitWords(line, '#', w);
    } while (w.empty());
    if (!keywords.count(w[0])) err.corrupt(lines.lineNumber(), "not an OFF file: the first word is " + quotedWord(std::string(w[0])));
    flags = offFlags(w[0]);
    if (w.size() >= 2 && w[1] == "BINARY") {
        body = lines.offset();
        return true;
    }
    if (w.size() > 1)
        err.corrupt(lines.lineNumber(), "the OFF keyword's line holds more than the keyword (the counts go on the next line)");
    do {
        if (!lines.next(line)) err.corrupt(0, "not an OFF file: no vertex, face and edge counts");
        splitWords(line, '#', w);
    } while (w.empty());
    if (w.size() == 1 && w[0] == "BINARY") {
        body = lines.offset();
        return true;
    }
    if (w.size() != 3) err.corrupt(lines.lineNumber(), "the OFF counts' line holds " + std::to_string(w.size()) + " words, not the three counts");
    const char* names[3] = {"vertex count", "face count", "edge count"};
    for (int k = 0; k < 3; ++k) counts[k] = err.whole(w[size_t(k)], lines.lineNumber(), 0, 0x7fffffff, names[k]);
    return false;
}

}  // namespace

void readOff(const std::string& path, const std::string& bytes, LoadedMesh& out) {
    const TextErrors err{path};
    LineReader lines(bytes);
    OffFlags flags;
    int64_t counts[3] = {0, 0, 0};
    size_t body = 0;
    if (readHeader(err, lines, flags, counts, body)) return readBinary(err, bytes, body, flags, out);
    const int64_t nv = counts[0], nf = counts[1];
    // A vertex needs at least 6 bytes ("0 0 0\n"), a face 8: counts beyond the file are refused before any
    // storage is reserved from them.
    if (uint64_t(nv) * 6 + uint64_t(nf) * 8 > bytes.size())
        err.corrupt(0, "truncated off: " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                           " faces cannot fit in " + std::to_string(bytes.size()) + " bytes");
    libtrace::Mesh& m = out.mesh;
    m.positions.reserve(size_t(nv));
    std::vector<glm::vec3> normals, colors;
    bool color_255 = false;
    std::vector<uint32_t> face;
    std::vector<std::string_view> w;
    int64_t read = 0;
    for (std::string_view line; read < nv + nf && lines.next(line);) {
        splitWords(line, '#', w);
        if (w.empty()) continue;
        const size_t n = lines.lineNumber();
        // The file's last line without its newline: what is missing from it was cut off.
        const bool cut = lines.offset() >= bytes.size() && bytes.back() != '\n';
        auto shorter = [&](const std::string& why) {
            if (cut) err.corrupt(n, "truncated off: " + why + ", the file ends there");
            err.corrupt(n, why);
        };
        if (read < nv) {
            const std::string what = "vertex " + std::to_string(read);
            size_t need = 3 + (flags.normal ? 3 : 0) + (flags.color ? 3 : 0);
            if (w.size() < need) shorter(what + " has " + std::to_string(w.size()) + " numbers, not " + std::to_string(need));
            m.positions.push_back({err.finite(w[0], n, what), err.finite(w[1], n, what), err.finite(w[2], n, what)});
            size_t at = 3;
            if (flags.normal) {
                glm::vec3 nrm;
                for (int c = 0; c < 3; ++c) nrm[c] = float(err.number(w[at++], n, what + "'s normal"));
                normals.push_back(nrm);
            }
            if (flags.color) {
                glm::vec3 c;
                for (int k = 0; k < 3; ++k) c[k] = float(err.finite(w[at++], n, what + "'s colour"));
                if (c.x > 1.0f || c.y > 1.0f || c.z > 1.0f) color_255 = true;
                colors.push_back(c);
            }
            for (; at < w.size(); ++at) err.number(w[at], n, what);  // alpha, texture coordinates: numbers
        } else {
            const std::string what = "face " + std::to_string(read - nv);
            const int64_t k = err.whole(w[0], n, 3, int64_t(kMaxFaceVertices), what + "'s vertex count");
            if (int64_t(w.size()) - 1 < k) shorter(what + " lists fewer than its " + std::to_string(k) + " vertices");
            face.clear();
            for (int64_t j = 1; j <= k; ++j) face.push_back(uint32_t(err.whole(w[size_t(j)], n, 0, nv - 1, what + "'s vertex")));
            for (size_t at = size_t(k) + 1; at < w.size(); ++at) err.finite(w[at], n, what + "'s colour");
            addFan(m, face);
        }
        ++read;
    }
    if (read < nv + nf) err.corrupt(0, "truncated off: fewer lines than the header's counts");
    if (flags.normal) {
        m.normals = normals;
        normaliseNormals(m.normals);
    } else {
        computeNormals(m);
    }
    if (flags.color) setColours(m, colors, color_255 ? 255.0f : 1.0f);
}

}  // namespace libbake::detail
