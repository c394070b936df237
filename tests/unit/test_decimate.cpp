// libbake::decimate (OpenMesh's decimater) and libbake::writeGlb on shapes whose answers are known: a
// sphere keeps its vertices on the sphere and its volume, a cube's seams stay shut, what the half-edge
// structure refuses is kept and named; a written .glb reads back as the mesh it was.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <tuple>

#include "analytic.h"
#include "libbake/decimate.h"
#include "libbake/error.h"
#include "libbake/gltf_writer.h"
#include "libbake/load_mesh.h"
#include "libbake/topology.h"

namespace fs = std::filesystem;
using namespace libbake;

TEST(Decimate, ASphereKeepsItsVerticesOnTheSphereAndItsVolume) {
    const libtrace::Mesh m = analytic::sphere(glm::dvec3(0.3, -0.2, 0.1), 1.0, 4);  // 5120 triangles
    DecimateOptions o;
    o.target_ratio = 0.25;
    const DecimateResult d = decimate(m, o);
    EXPECT_TRUE(d.reached_target) << d.note;
    EXPECT_LE(d.triangles, 1280u);
    EXPECT_GT(d.triangles, 1200u);
    EXPECT_EQ(d.kept_unstructured, 0u);
    EXPECT_TRUE(d.note.empty()) << d.note;
    // A half-edge collapse keeps one of its vertices where it was: every vertex is a source vertex.
    for (const glm::dvec3& p : d.mesh.positions) EXPECT_NEAR(glm::length(p - glm::dvec3(0.3, -0.2, 0.1)), 1.0, 1e-9);
    const Topology before = topologyOf(m), after = topologyOf(d.mesh);
    EXPECT_TRUE(after.closed() && after.consistent());
    EXPECT_NEAR(after.signed_volume / before.signed_volume, 1.0, 0.05);
    EXPECT_EQ(d.mesh.normals.size(), d.mesh.positions.size());
}

TEST(Decimate, ACubesSeamsStayShutAndItsFacesFlat) {
    // analytic::cube gives each face its own vertices: the edges are seams (one position, two vertices).
    // Locked, they keep the faces joined; inside each face the flat grid collapses freely.
    const libtrace::Mesh cube = analytic::cube(glm::dvec3(0.0), 1.0, 8);
    DecimateOptions o;
    o.target_ratio = 0.1;
    const DecimateResult d = decimate(cube, o);
    EXPECT_GT(d.locked_seam_vertices, 0u);
    EXPECT_LT(d.triangles, cube.triangles.size() / 2);
    const Topology t = topologyOf(d.mesh);
    EXPECT_EQ(t.boundary_edges, 0u);  // welded by position: no crack opened at a seam
    EXPECT_TRUE(t.consistent());
    EXPECT_NEAR(t.signed_volume, 8.0, 1e-9);  // a cube of half-size 1: flat faces lose nothing
}

TEST(Decimate, NoFaceIsLeftWithCornerNormalsFarFromItsOwn) {
    // The cube's vertices welded by position and their normals averaged over the faces meeting there: a
    // smooth-shaded box, whose corner normals lie 54.7 degrees from each face. Decimated freely, a face's
    // grid collapses to its corners and the renderer interpolates those across the whole face; the corner
    // bound keeps every face's corner normals within the normal deviation (30 degrees) of the face.
    const libtrace::Mesh cube = analytic::cube(glm::dvec3(0.0), 1.0, 8);
    libtrace::Mesh smooth;
    std::map<std::tuple<double, double, double>, uint32_t> at;
    std::vector<uint32_t> id(cube.positions.size());
    for (size_t v = 0; v < cube.positions.size(); ++v) {
        const glm::dvec3 p = cube.positions[v];
        const auto [it, added] = at.try_emplace({p.x, p.y, p.z}, uint32_t(smooth.positions.size()));
        if (added) smooth.positions.push_back(p);
        id[v] = it->second;
    }
    smooth.normals.assign(smooth.positions.size(), glm::vec3(0.0f));
    for (const glm::uvec3& t : cube.triangles) {
        const glm::uvec3 w(id[t.x], id[t.y], id[t.z]);
        smooth.triangles.push_back(w);
        const glm::vec3 n = glm::normalize(glm::vec3(glm::cross(smooth.positions[w.y] - smooth.positions[w.x],
                                                                smooth.positions[w.z] - smooth.positions[w.x])));
        for (int c = 0; c < 3; ++c) smooth.normals[w[c]] += n;
    }
    for (glm::vec3& n : smooth.normals) n = glm::normalize(n);
    DecimateOptions o;
    o.target_ratio = 0.1;
    const DecimateResult d = decimate(smooth, o);
    EXPECT_LT(d.triangles, smooth.triangles.size());
    for (const glm::uvec3& t : d.mesh.triangles) {
        const glm::dvec3 n = glm::normalize(glm::cross(d.mesh.positions[t.y] - d.mesh.positions[t.x],
                                                       d.mesh.positions[t.z] - d.mesh.positions[t.x]));
        // Faces the source already had are left as they were (the rings along the edges and corners).
        bool original = false;
        for (const glm::uvec3& s : smooth.triangles)
            original = original || (smooth.positions[s.x] == d.mesh.positions[t.x] &&
                                    smooth.positions[s.y] == d.mesh.positions[t.y] &&
                                    smooth.positions[s.z] == d.mesh.positions[t.z]);
        if (original) continue;
        for (int c = 0; c < 3; ++c)
            EXPECT_GE(glm::dot(n, glm::dvec3(d.mesh.normals[t[c]])), std::cos(30.0 * M_PI / 180.0) - 1e-6);
    }
}

TEST(Decimate, WhatTheHalfEdgeStructureRefusesIsKeptAndNamed) {
    // A sphere with a flipped triangle and a fin of three triangles on one edge: decimated, not refused.
    libtrace::Mesh m = analytic::sphere(glm::dvec3(0.0), 1.0, 3);
    std::swap(m.triangles[5].y, m.triangles[5].z);
    const uint32_t a = m.triangles[40].x, b = m.triangles[40].y;
    for (int k = 0; k < 2; ++k) {
        m.positions.push_back(glm::dvec3(2.0 + k, 0.0, 0.0));
        m.triangles.push_back({a, b, uint32_t(m.positions.size() - 1)});
    }
    DecimateOptions o;
    o.target_ratio = 0.5;
    const DecimateResult d = decimate(m, o);
    EXPECT_GE(d.kept_unstructured, 1u);
    EXPECT_NE(d.note.find("kept as they are"), std::string::npos) << d.note;
    EXPECT_LT(d.triangles, m.triangles.size());
    EXPECT_THROW(decimate(m, DecimateOptions{0.0}), Error);
    EXPECT_THROW(decimate(m, DecimateOptions{1.5}), Error);
}

TEST(Glb, AWrittenMeshReadsBackAsItWas) {
    // Two materials (one textured with a transform on its UVs, one with a colour factor), vertex colours,
    // normals, far from the origin: what the reader gets is the mesh.
    libtrace::Mesh m = analytic::transformed(analytic::cube(glm::dvec3(0.0), 0.5, 2), 1.0, glm::dvec3(1e6, 2e6, -3e6));
    for (size_t v = 0; v < m.positions.size(); ++v) {
        m.uv0.push_back(glm::vec2(float(v % 7) / 7.0f, float(v % 5) / 5.0f));
        m.colors.push_back(glm::vec4(0.25f, 0.5f, 1.0f, 1.0f));
    }
    libtrace::Texture tex;
    tex.width = 4;
    tex.height = 2;
    // Colours that are not premultiplied, under alpha from 255 to 80: they must come back as they are.
    for (int k = 0; k < 8; ++k)
        tex.rgba.insert(tex.rgba.end(), {uint8_t(30 * k), 40, uint8_t(255 - 30 * k), uint8_t(255 - 25 * k)});
    m.textures.push_back(tex);
    m.materials.resize(2);
    m.materials[0].base_color_texture = 0;
    m.materials[0].base_color_transform.scale = glm::vec2(2.0f, 1.0f);
    m.materials[1].base_color_factor = glm::vec4(0.8f, 0.1f, 0.1f, 1.0f);
    m.materials[1].alpha_mode = libtrace::AlphaMode::Mask;
    m.materials[1].alpha_cutoff = 0.25f;
    m.triangle_material.assign(m.triangles.size(), 0);
    for (size_t k = m.triangles.size() / 2; k < m.triangles.size(); ++k) m.triangle_material[k] = 1;
    const fs::path path = fs::temp_directory_path() / ("impostor-glb-" + std::to_string(getpid()) + ".glb");
    writeGlb(m, path.string(), "test");
    const LoadedMesh back = loadMesh(path.string());
    fs::remove(path);
    ASSERT_EQ(back.mesh.triangles.size(), m.triangles.size());
    ASSERT_EQ(back.mesh.materials.size(), 2u);
    ASSERT_EQ(back.mesh.textures.size(), 1u);
    EXPECT_EQ(back.mesh.textures[0].rgba, tex.rgba);
    EXPECT_EQ(back.mesh.materials[1].alpha_mode, libtrace::AlphaMode::Mask);
    EXPECT_FLOAT_EQ(back.mesh.materials[1].alpha_cutoff, 0.25f);
    EXPECT_NEAR(back.mesh.materials[1].base_color_factor.r, 0.8f, 1e-6f);
    // Every triangle's corners where they were (float precision about the centre: within 1e-6 at 3e6 from
    // the origin, where floats of the absolute position would be 0.25 apart), and the same base colour at
    // each triangle's centre. Primitives go in material order, which is the source's order here.
    for (size_t k = 0; k < m.triangles.size(); ++k) {
        const size_t source = k;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(glm::length(back.mesh.positions[back.mesh.triangles[k][c]] - m.positions[m.triangles[source][c]]), 0.0, 1e-6);
        const glm::vec4 want = m.baseColor(uint32_t(source), 1.0f / 3.0f, 1.0f / 3.0f),
                        got = back.mesh.baseColor(uint32_t(k), 1.0f / 3.0f, 1.0f / 3.0f);
        EXPECT_NEAR(glm::length(want - got), 0.0f, 1e-3f) << "triangle " << k;
    }
    EXPECT_THROW(writeGlb(libtrace::Mesh{}, path.string(), "test"), Error);
    EXPECT_FALSE(fs::exists(path));
}
