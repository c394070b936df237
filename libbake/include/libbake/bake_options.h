// Every bake option in one table: its name, what it takes, its default and range, its help, how it sets a
// BakeJob and how it reads back. The table drives `impostor bake`'s and `impostor batch`'s command lines
// (--NAME), batch job keys (NAME with - as _), the manifest's `settings` and `request`, and the help text, so
// adding an option is one row (libbake/src/job/bake_options.cpp).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "libbake/bake_job.h"

namespace libbake {

// What an option's value is, and how the command line and a job file spell it.
enum class OptionKind {
    Int,        // a whole number from lo to hi: --resolution 512, "resolution": 512
    IntOrAuto,  // the same, or "auto": --layers 6, "layers": "auto"
    Real,       // a finite number from lo to hi: --fps 24, "fps": 24
    Choice,     // one of `choices`: --depth-format u8, "depth_format": "u8"
    Text,       // free text the row's setter checks: --axes x,z, "axes": "x,z" (or 2)
    List,       // a comma-separated list of `choices`: --maps depth,normal, "maps": ["depth", "normal"]
    Pair,       // two finite numbers: --time-range 0,2, "time_range": [0, 2]
    Flag,       // present or not: --rebuild-bvh, "rebuild_bvh": true
};

// A parsed value of any kind (the fields the kind uses are set).
struct OptionValue {
    double number = 0.0;      // Int, IntOrAuto, Real; Pair's first
    double second = 0.0;      // Pair's second
    bool automatic = false;   // IntOrAuto: "auto"
    bool flag = false;        // Flag
    std::string text;         // Choice, Text
    std::vector<std::string> list;  // List
};

struct BakeOption {
    std::string name;       // "max-layers": --max-layers on the command line, "max_layers" in a job file
    OptionKind kind = OptionKind::Int;
    std::string value_name;  // in the help: "N", "F", "LIST"
    std::string help;
    double lo = 0.0, hi = 0.0;         // Int, IntOrAuto, Real
    std::vector<std::string> choices;  // Choice, List
    std::string cli;         // the command line's spelling when it differs: "--no-loop" sets loop false
    bool batch = true;       // a batch job key too (--reproducible is not: a batch is always reproducible)
    // What the row sets: the bake's settings (the manifest's `settings`), the frames asked for (FrameRequest)
    // or the screen-size search (BudgetRequest); every row is in the manifest's `request`.
    enum class Group { Settings, Frames, Budget } group = Group::Settings;
    std::function<void(BakeJob&, const OptionValue&)> set;
    std::function<nlohmann::json(const BakeJob&)> get;  // the value as a job file would give it
};

// The table, in the order the help lists it.
const std::vector<BakeOption>& bakeOptions();
// The row named `name` ("max-layers" or "max_layers"), or nullptr.
const BakeOption* findBakeOption(const std::string& name);

// The job key of a row ("max_layers") and its command-line spelling ("--max-layers").
std::string optionKey(const BakeOption& option);
std::string optionFlag(const BakeOption& option);

// Sets `option` on `job` from command-line text or a job file's JSON value, checked by the row's kind and
// range. Error Usage naming the option (its flag or its key) and what it takes otherwise.
void setBakeOption(BakeJob& job, const BakeOption& option, const std::string& text);
void setBakeOption(BakeJob& job, const BakeOption& option, const nlohmann::json& value);

// The help line of a row (its text and range), and its default as the command line would spell it ("" for
// none: flags, an unset time range).
std::string optionHelp(const BakeOption& option);
std::string optionDefault(const BakeOption& option);

// The checks a whole job gets before anything is loaded (Error Usage): its settings (validateSettings), its
// frame request (checkFrameRequest), and where it asks for a screen size, that request (--target and
// --max-bytes need --screen-size). `given`: the option names the user gave.
void checkBakeJob(const BakeJob& job, const std::set<std::string>& given);
// A --screen-size job keeps the searched settings the user gave (`given`, option names) as they are.
void noteFixed(BakeJob& job, const std::set<std::string>& given);

// The manifest's `settings`: every settings row's value by its job key (what a job file would say).
nlohmann::json settingsJson(const BakeSettings& settings);
// The manifest's `request` (what a batch compares to skip an asset that is up to date): every row's value
// by its job key, and whether a clip was asked for.
nlohmann::json requestJson(const BakeJob& job);

// Names shared with the rest of the library: the axes setting ("auto", "2", "x,z") and the PNG levels by
// name ("fast" 1, "default" 6, "small" 9).
bool parseAxes(const std::string& text, BakeSettings& settings);
std::string axesName(const BakeSettings& settings);
bool parseCompression(const std::string& name, int& level);
const char* compressionName(int level);

}  // namespace libbake
