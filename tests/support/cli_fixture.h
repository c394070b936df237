// The fixture every command-line test file shares: a scratch folder per test, files written into it, a
// glTF triangle, and checks that a failure left nothing behind.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "models.h"

namespace fs = std::filesystem;

// Not in an anonymous namespace: every file's TEST_F(Cli, ...) must see one fixture type.
class Cli : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = fs::temp_directory_path() / ("impostor-cli-" + std::to_string(getpid()) + "-" +
                                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }

    std::string write(const std::string& name, const std::string& bytes) {
        fs::path p = dir / name;
        std::ofstream(p, std::ios::binary) << bytes;
        return p.string();
    }
    // Nothing but the inputs the test wrote: no atlas, no temporary folder.
    void expectNoOutput(const std::string& out) {
        EXPECT_FALSE(fs::exists(dir / out)) << out;
        for (const auto& e : fs::directory_iterator(dir))
            EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
    }
    void expectFailure(const std::string& input, const std::string& extra, int status,
                       const std::string& words) {
        Result r =
            cli("bake '" + input + "' -o '" + (dir / "atlas").string() + "' --resolution 32 " + extra);
        EXPECT_EQ(r.status, status) << r.output;
        EXPECT_NE(r.output.find(words), std::string::npos)
            << "message should say '" << words << "': " << r.output;
        EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
        EXPECT_LT(std::count(r.output.begin(), r.output.end(), '\n'), 3)
            << "one line, not a flood: " << r.output;
        expectNoOutput("atlas");
    }

    fs::path dir;
};

inline std::string base64(const std::string& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 | uint8_t(in[i + 2]);
        for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
    }
    if (i < in.size()) {
        uint32_t v =
            uint32_t(uint8_t(in[i])) << 16 | (i + 1 < in.size() ? uint32_t(uint8_t(in[i + 1])) << 8 : 0);
        out += t[(v >> 18) & 63];
        out += t[(v >> 12) & 63];
        out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

// A one-triangle glTF with an embedded buffer; `tamper` edits the JSON before it is written.
inline std::string triangleGltf(const float (&xyz)[9], const std::function<void(nlohmann::json&)>& tamper = {}) {
    std::string bytes(reinterpret_cast<const char*>(xyz), sizeof xyz);
    const uint16_t idx[3] = {0, 1, 2};
    bytes.append(reinterpret_cast<const char*>(idx), sizeof idx);
    nlohmann::json j = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
        {"buffers",
         {{{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
          {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 6}}}},
        {"accessors",
         {{{"bufferView", 0},
           {"componentType", 5126},
           {"count", 3},
           {"type", "VEC3"},
           {"min", {0, 0, 0}},
           {"max", {1, 1, 0}}},
          {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}}}};
    if (tamper) tamper(j);
    return j.dump();
}

inline const float kTriangle[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};

// Bakes the one-triangle glTF into dir/atlas and returns the mesh path.
inline std::string bakeTriangle(const fs::path& dir, const std::string& extra = "") {
    std::string in = (dir / "tri.gltf").string();
    std::ofstream(in) << triangleGltf(kTriangle);
    Result r = cli("bake '" + in + "' -o '" + (dir / "atlas").string() + "' --resolution 32 --quiet " + extra);
    EXPECT_EQ(r.status, 0) << r.output;
    return in;
}



