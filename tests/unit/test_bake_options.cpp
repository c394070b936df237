// The option table (libbake/bake_options.h): every row reachable as a command-line flag and (but
// --reproducible) as a batch job key, the two spellings setting the same job; ranges and kinds refused with
// the option named; the manifest's settings and request made from the rows.
#include <gtest/gtest.h>

#include <set>

#include "libbake/bake_options.h"
#include "libbake/error.h"

using namespace libbake;
using nlohmann::json;

namespace {

// A value of the row's kind as the command line and a job file spell it.
std::pair<std::string, json> sample(const BakeOption& o) {
    if (o.name == "axes") return {"x,z", "x,z"};
    if (o.name == "animation") return {"walk", "walk"};
    if (o.name == "target") return {"iou=0.9,normal=3", "iou=0.9,normal=3"};
    if (o.name == "max-bytes") return {"2K", "2K"};
    switch (o.kind) {
        case OptionKind::Int:
        case OptionKind::IntOrAuto:
            return {std::to_string(int(o.hi)), json(int(o.hi))};
        case OptionKind::Real:
            return {"3.5", json(3.5)};
        case OptionKind::Choice:
            for (const std::string& c : o.choices)  // one that is not the default
                if (json(c) != o.get(BakeJob{})) return {c, json(c)};
            break;
        case OptionKind::List:
            return {"depth,albedo", json::array({"depth", "albedo"})};
        case OptionKind::Pair:
            return {"0.5,2", json::array({0.5, 2.0})};
        case OptionKind::Flag:
            return {"", json(o.cli.rfind("--no-", 0) != 0)};
        case OptionKind::Text:
            break;
    }
    return {"x", "x"};
}

}  // namespace

TEST(BakeOptions, EveryRowSetsTheSameJobFromTheCommandLineAndAJobFile) {
    std::set<std::string> names, flags;
    for (const BakeOption& o : bakeOptions()) {
        EXPECT_TRUE(names.insert(o.name).second) << o.name << " twice";
        EXPECT_TRUE(flags.insert(optionFlag(o)).second) << optionFlag(o) << " twice";
        EXPECT_EQ(findBakeOption(o.name), &o);
        EXPECT_EQ(findBakeOption(optionKey(o)), &o);
        EXPECT_FALSE(o.help.empty()) << o.name;
        const auto [text, value] = sample(o);
        BakeJob from_cli, from_json;
        setBakeOption(from_cli, o, text);
        setBakeOption(from_json, o, value);
        EXPECT_EQ(requestJson(from_cli), requestJson(from_json)) << o.name;
        EXPECT_NE(requestJson(from_cli), requestJson(BakeJob{})) << o.name << " changed nothing";
    }
    // What users type today keeps its spelling.
    for (const char* flag : {"--resolution", "--layers", "--max-layers", "--axis", "--axes", "--maps", "--depth-format",
                             "--normal-format", "--shell-thickness", "--padding", "--animation", "--frames", "--fps",
                             "--time-range", "--no-loop", "--sequence-fps", "--gutter", "--rebuild-bvh", "--compression",
                             "--reproducible", "--screen-size", "--target", "--max-bytes"})
        EXPECT_TRUE(flags.count(flag)) << flag;
    EXPECT_FALSE(findBakeOption("reproducible")->batch);
}

TEST(BakeOptions, OutOfRangeAndWrongKindsNameTheOption) {
    const auto refused = [](const std::string& name, const auto& value, const std::string& words) {
        BakeJob job;
        try {
            setBakeOption(job, *findBakeOption(name), value);
            ADD_FAILURE() << name << " accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.code(), ErrorCode::Usage) << e.what();
            EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        }
    };
    refused("resolution", std::string("0"), "--resolution must be a whole number from 1 to 16384");
    refused("resolution", std::string("64.5"), "--resolution");
    refused("resolution", json(4294967328ull), "option 'resolution' is out of range");
    refused("layers", std::string("0"), "--layers");
    refused("layers", std::string("5"), "even");
    refused("layers", json(4294967300ull), "out of range");
    refused("gutter", json(-4294967294ll), "out of range");
    refused("depth-format", std::string("u12"), "one of u8, u16, f16, f32");
    refused("maps", std::string("depth,height"), "unknown item 'height'");
    refused("time-range", std::string("inf,inf"), "--time-range");
    refused("fps", std::string("1e300"), "--fps");
    refused("sequence-fps", json(1e-320), "out of range");
    refused("max-bytes", std::string("0"), "--max-bytes");
    refused("target", std::string("iou=2"), "--target");
}

TEST(BakeOptions, TheManifestsSettingsAndRequestComeFromTheRows) {
    BakeJob job;
    setBakeOption(job, *findBakeOption("resolution"), std::string("64"));
    setBakeOption(job, *findBakeOption("compression"), std::string("small"));
    const json settings = settingsJson(job.settings);
    EXPECT_EQ(settings["resolution"], 64);
    EXPECT_EQ(settings["compression"], "small");
    EXPECT_FALSE(settings.contains("fps")) << "frame rows are the request's, not the settings'";
    const json request = requestJson(job);
    EXPECT_EQ(request["options"]["resolution"], 64);
    EXPECT_TRUE(request["options"].contains("fps"));
    EXPECT_FALSE(request.contains("budget"));
    setBakeOption(job, *findBakeOption("screen-size"), std::string("128"));
    noteFixed(job, {"resolution", "screen-size"});
    EXPECT_EQ(requestJson(job)["budget"]["screen_size"], 128);
    EXPECT_EQ(job.budget->fixed, (std::set<std::string>{"resolution"}));
    BakeJob target_only;
    setBakeOption(target_only, *findBakeOption("target"), std::string("iou=0.9"));
    EXPECT_THROW(checkBakeJob(target_only, {"target"}), Error);
}
