// OBJ, PLY, OFF and STL, read by our own readers in double precision (libbake/src/import/obj.cpp, ply.cpp, ...):
// every digit a text file holds survives, far from the origin too; what the formats carry besides
// positions (normals, colours, polygons, negative indices, binary bodies of either byte order) arrives;
// float32 files say so where it matters. The hostile inputs are tests/regressions and the Cli tests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "libbake/error.h"
#include "libbake/load_mesh.h"

namespace fs = std::filesystem;

namespace {

class SimpleFormats : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() / ("impostor-formats-" + std::to_string(getpid()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    std::string write(const std::string& name, const std::string& bytes) {
        const fs::path p = dir / name;
        std::ofstream(p, std::ios::binary) << bytes;
        return p.string();
    }
    fs::path dir;
};

template <typename T>
void put(std::string& out, T v, bool big = false) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof v);
    if (big) std::reverse(b, b + sizeof v);
    out.append(b, sizeof v);
}

}  // namespace

TEST_F(SimpleFormats, TextCoordinatesKeepEveryDigitFarFromTheOrigin) {
    // A unit triangle 1e9 out: float32 would put all three corners on one point (119 apart); double
    // holds the half units exactly.
    const std::string obj = write("far.obj", "v 1000000000.5 1000000000 1000000000\nv 1000000001.5 1000000000 1000000000\n"
                                             "v 1000000000.5 1000000001 1000000000\nf 1 2 3\n");
    const libbake::LoadedMesh lm = libbake::loadMesh(obj);
    EXPECT_TRUE(lm.warnings.empty()) << lm.warnings[0];
    ASSERT_EQ(lm.mesh.positions.size(), 3u);
    EXPECT_EQ(lm.mesh.positions[0].x, 1000000000.5);
    EXPECT_EQ(lm.mesh.positions[1].x, 1000000001.5);
    EXPECT_EQ(lm.mesh.positions[2].y, 1000000001.0);
    const std::string off = write("far.off", "OFF\n3 1 0\n1e9 1e9 1e9\n1000000001 1e9 1e9\n1e9 1000000001 1e9\n3 0 1 2\n");
    EXPECT_EQ(libbake::loadMesh(off).mesh.positions[1].x, 1000000001.0);
    const std::string ply = write("far.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                                             "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                             "1e9 1e9 1e9\n1000000001 1e9 1e9\n1e9 1000000001 1e9\n3 0 1 2\n");
    EXPECT_EQ(libbake::loadMesh(ply).mesh.positions[2].y, 1000000001.0);
    const std::string stl = write("far.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 1e9 1e9 1e9\n"
                                             "vertex 1000000001 1e9 1e9\nvertex 1e9 1000000001 1e9\nendloop\nendfacet\nendsolid t\n");
    EXPECT_EQ(libbake::loadMesh(stl).mesh.positions[1].x, 1000000001.0);
}

TEST_F(SimpleFormats, ObjPolygonsNegativeIndicesNormalsAndColours) {
    // A quad by negative indices (a fan of two triangles), its normals named per corner, colours 0-1.
    const std::string obj = write("quad.obj", "# a quad\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\n"
                                              "vn 0 0 2\no quad\ng g\ns 1\nf -4//1 -3//1 -2//1 -1//1\n");
    const libbake::LoadedMesh lm = libbake::loadMesh(obj);
    ASSERT_EQ(lm.mesh.triangles.size(), 2u);
    EXPECT_EQ(lm.mesh.triangles[1], glm::uvec3(0, 2, 3));
    ASSERT_EQ(lm.mesh.normals.size(), 4u);
    EXPECT_EQ(lm.mesh.normals[2], glm::vec3(0, 0, 1));  // normalised
    ASSERT_EQ(lm.mesh.colors.size(), 4u);
    EXPECT_EQ(lm.mesh.colors[0], glm::vec4(1, 0, 0, 1));
    EXPECT_NEAR(lm.mesh.colors[3].g, 1.0f, 1e-6f);
    // Without vn, normals are computed: the quad faces +z.
    const libbake::LoadedMesh plain = libbake::loadMesh(write("plain.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
    ASSERT_EQ(plain.mesh.normals.size(), 4u);
    EXPECT_NEAR(plain.mesh.normals[0].z, 1.0f, 1e-6f);
    EXPECT_TRUE(plain.mesh.colors.empty());
}

TEST_F(SimpleFormats, OffColoursNormalsAndTheBinaryBody) {
    const libbake::LoadedMesh c = libbake::loadMesh(
        write("c.off", "COFF\n# comment\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 9 9 9\n"));
    ASSERT_EQ(c.mesh.colors.size(), 3u);
    EXPECT_EQ(c.mesh.colors[1], glm::vec4(0, 1, 0, 1));  // 0-255 read as 0-1, sRGB to linear
    const libbake::LoadedMesh n = libbake::loadMesh(
        write("n.off", "NOFF\n4 1 0\n0 0 0 0 0 -3\n1 0 0 0 0 -3\n1 1 0 0 0 -3\n0 1 0 0 0 -3\n4 0 1 2 3\n"));
    ASSERT_EQ(n.mesh.triangles.size(), 2u);
    EXPECT_EQ(n.mesh.normals[3], glm::vec3(0, 0, -1));
    // OFF BINARY: big-endian int32 counts, float32 vertices, faces with a colour count.
    std::string b = "OFF BINARY\n";
    for (int32_t v : {3, 1, 0}) put(b, v, true);
    for (float v : {0.f, 0.f, 0.f, 2.f, 0.f, 0.f, 0.f, 2.f, 0.f}) put(b, v, true);
    for (int32_t v : {3, 0, 1, 2, 0}) put(b, v, true);
    const libbake::LoadedMesh bin = libbake::loadMesh(write("b.off", b));
    ASSERT_EQ(bin.mesh.triangles.size(), 1u);
    EXPECT_EQ(bin.mesh.positions[1], glm::dvec3(2, 0, 0));
    EXPECT_TRUE(bin.float32_positions);
    // An index past the vertices, and a body cut short, are errors naming the file.
    std::string bad = b.substr(0, b.size() - 12);
    for (int32_t v : {7, 1, 0}) put(bad, v, true);
    EXPECT_THROW(libbake::loadMesh(write("bad.off", bad)), libbake::Error);
    EXPECT_THROW(libbake::loadMesh(write("cut.off", b.substr(0, b.size() - 6))), libbake::Error);
}

TEST_F(SimpleFormats, PlyBinaryBodiesOfEitherByteOrderSkippingWhatIsNotUsed) {
    for (bool big : {false, true}) {
        std::string p = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                        " 1.0\ncomment made here\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
                        "property float confidence\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
                        "element face 1\nproperty uchar flags\nproperty list uchar uint vertex_indices\n"
                        "element edge 1\nproperty list ushort int vertex\nend_header\n";
        const double xyz[4][3] = {{1e9 + 0.25, 0, 0}, {1e9 + 1.25, 0, 0}, {1e9 + 1.25, 1, 0}, {1e9 + 0.25, 1, 0}};
        for (const auto& v : xyz) {
            for (double c : v) put(p, c, big);
            put(p, 0.5f, big);
            for (uint8_t c : {uint8_t(255), uint8_t(0), uint8_t(0)}) put(p, c, big);
        }
        put(p, uint8_t(7), big);
        put(p, uint8_t(4), big);
        for (uint32_t i : {0u, 1u, 2u, 3u}) put(p, i, big);
        put(p, uint16_t(2), big);
        for (int32_t i : {0, 1}) put(p, i, big);
        const libbake::LoadedMesh lm = libbake::loadMesh(write(big ? "be.ply" : "le.ply", p));
        ASSERT_EQ(lm.mesh.positions.size(), 4u) << big;
        EXPECT_EQ(lm.mesh.positions[1].x, 1e9 + 1.25) << big;
        EXPECT_EQ(lm.mesh.triangles.size(), 2u) << big;
        ASSERT_EQ(lm.mesh.colors.size(), 4u);
        EXPECT_EQ(lm.mesh.colors[2], glm::vec4(1, 0, 0, 1));
        EXPECT_FALSE(lm.float32_positions);
        // Cut inside the face's list: an error, not a short mesh.
        EXPECT_THROW(libbake::loadMesh(write("cut.ply", p.substr(0, p.size() - 14))), libbake::Error) << big;
    }
}

TEST_F(SimpleFormats, StlWeldsCornersAndBinaryFloatsWarnFarOut) {
    // Two facets sharing an edge: four distinct corners, flat (no vertex normals).
    const std::string ascii = write("two.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
                                               "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\n"
                                               "vertex 0 1 0\nendloop\nendfacet\nendsolid s\n");
    const libbake::LoadedMesh lm = libbake::loadMesh(ascii);
    EXPECT_EQ(lm.mesh.positions.size(), 4u);
    EXPECT_EQ(lm.mesh.triangles.size(), 2u);
    EXPECT_TRUE(lm.mesh.normals.empty());
    // Binary STL holds float32: 1e6 out a unit triangle has 8 steps across, which the load warns about.
    std::string b(80, ' ');
    put(b, uint32_t(1));
    for (float v : {0.f, 0.f, 1.f, 1e6f, 1e6f, 1e6f, 1e6f + 1.f, 1e6f, 1e6f, 1e6f, 1e6f + 1.f, 1e6f}) put(b, v);
    put(b, uint16_t(0));
    const libbake::LoadedMesh far = libbake::loadMesh(write("far.stl", b));
    EXPECT_TRUE(far.float32_positions);
    ASSERT_EQ(far.warnings.size(), 1u);
    EXPECT_NE(far.warnings[0].find("float32 in the file"), std::string::npos) << far.warnings[0];
}

TEST_F(SimpleFormats, AByteOrderMarkIsSkippedAndFaceCountsAreWholeNumbers) {
    // Hostile files, class 9: a UTF-8 byte-order mark before the first "v" dropped that vertex and shifted
    // every index; a PLY list count of 4.5 was read as 4.
    const libbake::LoadedMesh lm = libbake::loadMesh(write("bom.obj", "\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    ASSERT_EQ(lm.mesh.positions.size(), 3u);
    EXPECT_EQ(lm.mesh.positions[0], glm::dvec3(0, 0, 0));
    EXPECT_EQ(lm.mesh.triangles[0], glm::uvec3(0, 1, 2));
    const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                            "element face 1\nproperty list float int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
    EXPECT_EQ(libbake::loadMesh(write("whole.ply", ply + "3 0 1 2\n")).mesh.triangles.size(), 1u);
    try {
        libbake::loadMesh(write("half.ply", ply + "3.5 0 1 2\n"));
        ADD_FAILURE() << "a list count of 3.5 was read";
    } catch (const libbake::Error& e) {
        EXPECT_EQ(e.code(), libbake::ErrorCode::InputCorrupt);
        EXPECT_NE(std::string(e.what()).find("not a whole number"), std::string::npos) << e.what();
    }
}
