// The bake option table (libbake/bake_options.h): one row per option. To add an option, add a row.
#include "libbake/bake_options.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "libbake/error.h"
#include "libbake/frames.h"

namespace libbake {

namespace {

using nlohmann::json;

[[noreturn]] void usage(const std::string& who, const std::string& why) {
    throw Error(ErrorCode::Usage, "", who + " " + why);
}

std::string number(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

std::string join(const std::vector<std::string>& words, const std::string& sep) {
    std::string out;
    for (const std::string& w : words) out += (out.empty() ? "" : sep) + w;
    return out;
}

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, sep);) out.push_back(item);
    if (!text.empty() && text.back() == sep) out.push_back("");
    return out;
}

BakeOption row(std::string name, OptionKind kind, std::string value_name, std::string help) {
    BakeOption o;
    static const std::vector<std::string> frame_rows = {"animation", "frames", "fps", "time-range", "loop", "sequence-fps"};
    static const std::vector<std::string> budget_rows = {"screen-size", "target", "max-bytes"};
    if (std::find(frame_rows.begin(), frame_rows.end(), name) != frame_rows.end()) o.group = BakeOption::Group::Frames;
    if (std::find(budget_rows.begin(), budget_rows.end(), name) != budget_rows.end()) o.group = BakeOption::Group::Budget;
    o.name = std::move(name);
    o.kind = kind;
    o.value_name = std::move(value_name);
    o.help = std::move(help);
    return o;
}

BakeOption ranged(BakeOption o, double lo, double hi) {
    o.lo = lo;
    o.hi = hi;
    return o;
}

BakeOption choices(BakeOption o, std::vector<std::string> words) {
    o.choices = std::move(words);
    return o;
}

// The rows whose value a --screen-size search keeps as given instead of searching it.
const std::set<std::string> kSearched = {"resolution", "layers", "axes", "depth-format", "normal-format"};

std::vector<BakeOption> makeTable() {
    std::vector<BakeOption> t;
    auto add = [&t](BakeOption o, std::function<void(BakeJob&, const OptionValue&)> set,
                    std::function<json(const BakeJob&)> get) {
        o.set = std::move(set);
        o.get = std::move(get);
        t.push_back(std::move(o));
    };
    add(ranged(row("resolution", OptionKind::Int, "N", "Texels per side of each layer texture"), 1, 16384),
        [](BakeJob& j, const OptionValue& v) { j.settings.resolution = int(v.number); },
        [](const BakeJob& j) { return json(j.settings.resolution); });
    add(ranged(row("layers", OptionKind::IntOrAuto, "auto|N",
                   "Depth layers: auto (the depth complexity the asset has, in pairs, capped by --max-layers) or an "
                   "even count"),
               2, 64),
        [](BakeJob& j, const OptionValue& v) {
            if (!v.automatic && int(v.number) % 2) usage("--layers", "must be auto or an even count from 2 to 64");
            j.settings.layers = v.automatic ? std::optional<int>() : int(v.number);
        },
        [](const BakeJob& j) { return j.settings.layers ? json(*j.settings.layers) : json("auto"); });
    add(ranged(row("max-layers", OptionKind::Int, "N", "Cap for --layers auto (even)"), 2, 64),
        [](BakeJob& j, const OptionValue& v) {
            if (int(v.number) % 2) usage("--max-layers", "must be an even count from 2 to 64");
            j.settings.max_layers = int(v.number);
        },
        [](const BakeJob& j) { return json(j.settings.max_layers); });
    add(choices(row("axis", OptionKind::Choice, "AXIS",
                    "Bake axis: auto (fewest truncated texels, then lowest depth complexity), x, y or z"),
                {"auto", "x", "y", "z"}),
        [](BakeJob& j, const OptionValue& v) {
            j.settings.axis = v.text == "x" ? 0 : v.text == "y" ? 1 : v.text == "z" ? 2 : std::optional<int>();
        },
        [](const BakeJob& j) { return j.settings.axis ? json(axisName(*j.settings.axis)) : json("auto"); });
    add(row("axes", OptionKind::Text, "auto|1|2|3|LIST",
            "Bake axes (a Layered Depth Cube): auto (add axes while more than " +
                std::to_string(int(std::lround(100.0 * BakeSettings{}.low_density_limit))) +
                "% of what a view along x, y or z sees would be sampled at less than half density), 1 (one axis, "
                "--axis), 2, 3, or a list like x,z (the first primary)"),
        [](BakeJob& j, const OptionValue& v) {
            if (!parseAxes(v.text, j.settings))
                usage("--axes", "must be auto, 1, 2, 3 or a list of distinct axes like x,z, not " + quotedWord(v.text));
        },
        [](const BakeJob& j) { return json(axesName(j.settings)); });
    add(choices(row("maps", OptionKind::List, "LIST",
                    "Comma-separated maps: depth (always), normal, albedo (written only when the asset has colour)"),
                {"depth", "normal", "albedo"}),
        [](BakeJob& j, const OptionValue& v) {
            j.settings.normals = j.settings.albedo = false;
            for (const std::string& m : v.list) {
                if (m == "normal") j.settings.normals = true;
                if (m == "albedo") j.settings.albedo = true;
            }
        },
        [](const BakeJob& j) {
            json maps = json::array({"depth"});
            if (j.settings.normals) maps.push_back("normal");
            if (j.settings.albedo) maps.push_back("albedo");
            return maps;
        });
    add(choices(row("depth-format", OptionKind::Choice, "F", "Depth encoding: u8, u16 (PNG), f16, f32 (OpenEXR)"),
                depthFormatNames()),
        [](BakeJob& j, const OptionValue& v) { parseDepthFormat(v.text, j.settings.depth_format); },
        [](const BakeJob& j) { return json(depthFormatName(j.settings.depth_format)); });
    add(choices(row("normal-format", OptionKind::Choice, "F", "Normal encoding: oct16 (2 layers per RGBA16 PNG) or xyz8"),
                normalFormatNames()),
        [](BakeJob& j, const OptionValue& v) { parseNormalFormat(v.text, j.settings.normal_format); },
        [](const BakeJob& j) { return json(normalFormatName(j.settings.normal_format)); });
    add(choices(row("textures", OptionKind::Choice, "T",
                    "Normal and albedo maps: png (lossless images), bc (KTX2 arrays a desktop GPU holds as they are: "
                    "BC5 octahedral normals with mips, BC1/BC3 albedo) or astc (the same for mobile GPUs: ASTC 4x4 "
                    "normals with mips and albedo); normals are oct16 with bc and astc"),
                textureEncodingNames()),
        [](BakeJob& j, const OptionValue& v) { parseTextureEncoding(v.text, j.settings.textures); },
        [](const BakeJob& j) { return json(textureEncodingNames()[size_t(j.settings.textures)]); });
    add(ranged(row("shell-thickness", OptionKind::Real, "T",
                   "Thickness in texels given to open surfaces and paper-thin parts (above 0)"),
               0, 64),
        [](BakeJob& j, const OptionValue& v) {
            if (!(v.number > 0.0)) usage("--shell-thickness", "must be above 0 and at most 64 texels");
            j.settings.shell_thickness = float(v.number);
        },
        [](const BakeJob& j) { return json(j.settings.shell_thickness); });
    add(choices(row("open-surfaces", OptionKind::Choice, "R",
                    "Which crossings become shells: topology (every crossing of a piece with a boundary edge, "
                    "and those the winding counter cannot pair) or rays (only the latter)"),
                {"topology", "rays"}),
        [](BakeJob& j, const OptionValue& v) {
            j.settings.open_surfaces = v.text == "rays" ? OpenSurfaces::Rays : OpenSurfaces::Topology;
        },
        [](const BakeJob& j) { return json(j.settings.open_surfaces == OpenSurfaces::Rays ? "rays" : "topology"); });
    add(ranged(row("padding", OptionKind::Int, "P", "Empty texels between the bounding sphere and the cube faces"), 1, 8192),
        [](BakeJob& j, const OptionValue& v) { j.settings.padding_texels = int(v.number); },
        [](const BakeJob& j) { return json(j.settings.padding_texels); });
    add(row("animation", OptionKind::Text, "NAME|INDEX",
            "Bake an animation: the glTF clip by name or index (frames then default to 30 fps)"),
        [](BakeJob& j, const OptionValue& v) {
            j.frames.animation = v.text;
            j.animated = true;
        },
        [](const BakeJob& j) { return json(j.frames.animation); });
    add(ranged(row("frames", OptionKind::Int, "N", "Frames over the clip"), 1, 4096),
        [](BakeJob& j, const OptionValue& v) {
            j.frames.frames = int(v.number);
            j.animated = true;
        },
        [](const BakeJob& j) { return json(j.frames.frames); });
    add(ranged(row("fps", OptionKind::Real, "F", "Frames per second over the clip, instead of --frames"), kMinFps, kMaxFps),
        [](BakeJob& j, const OptionValue& v) {
            j.frames.fps = v.number;
            j.animated = true;
        },
        [](const BakeJob& j) { return json(j.frames.fps); });
    add(row("time-range", OptionKind::Pair, "START,END", "Seconds to sample (default: the clip's keyframes)"),
        [](BakeJob& j, const OptionValue& v) {
            j.frames.start = v.number;
            j.frames.end = v.second;
            j.frames.has_range = true;
        },
        [](const BakeJob& j) { return j.frames.has_range ? json{j.frames.start, j.frames.end} : json(); });
    BakeOption loop = row("loop", OptionKind::Flag, "", "Sample [start, end] with both ends (default: a loop, [start, end))");
    loop.cli = "--no-loop";
    add(loop, [](BakeJob& j, const OptionValue& v) { j.frames.loop = v.flag; },
        [](const BakeJob& j) { return json(j.frames.loop); });
    add(ranged(row("sequence-fps", OptionKind::Real, "F",
                   "Time between the files of a mesh sequence (INPUT with %d, or a .txt list of files)"),
               kMinFps, kMaxFps),
        [](BakeJob& j, const OptionValue& v) { j.frames.sequence_fps = v.number; },
        [](const BakeJob& j) { return json(j.frames.sequence_fps); });
    add(ranged(row("gutter", OptionKind::Int, "G", "Empty texels around each frame's tile"), 0, 64),
        [](BakeJob& j, const OptionValue& v) { j.settings.gutter = int(v.number); },
        [](const BakeJob& j) { return json(j.settings.gutter); });
    add(row("rebuild-bvh", OptionKind::Flag, "", "Rebuild the BVH for every frame instead of refitting it"),
        [](BakeJob& j, const OptionValue& v) { j.settings.refit = !v.flag; },
        [](const BakeJob& j) { return json(!j.settings.refit); });
    add(choices(row("compression", OptionKind::Choice, "LEVEL",
                    "PNG compression: fast (zlib level 1), default (zlib's default, level 6) or small (level 9); "
                    "fast writes in 0.62x the time of level 6 for 1.14x the bytes (docs/benchmarks.md)"),
                {"fast", "default", "small"}),
        [](BakeJob& j, const OptionValue& v) { parseCompression(v.text, j.settings.png_compression); },
        [](const BakeJob& j) {
            const char* name = compressionName(j.settings.png_compression);
            return name ? json(name) : json(j.settings.png_compression);  // a level only the library sets
        });
    BakeOption reproducible =
        row("reproducible", OptionKind::Flag, "", "Leave times and dates out of the manifest: the same input and options give the same bytes");
    reproducible.batch = false;  // a batch is always reproducible
    add(reproducible, [](BakeJob& j, const OptionValue& v) { j.settings.reproducible = v.flag; },
        [](const BakeJob& j) { return json(j.settings.reproducible); });
    // --screen-size and its companions: the job then asks for the smallest atlas that meets the targets.
    auto budget = [](BakeJob& j) -> BudgetRequest& {
        if (!j.budget) j.budget = BudgetRequest{};
        return *j.budget;
    };
    add(ranged(row("screen-size", OptionKind::Int, "PX",
                   "Bake only what the scene needs: PX, the largest height in pixels the impostor is drawn at. Searches "
                   "resolution, axes, layers and encodings (those not given) for the smallest atlas that meets --target, "
                   "by trial bakes verified from the default views at PX x PX"),
               kMinScreenSize, kMaxScreenSize),
        [budget](BakeJob& j, const OptionValue& v) { budget(j).screen_size = int(v.number); },
        [](const BakeJob& j) { return j.budget ? json(j.budget->screen_size) : json(); });
    add(row("target", OptionKind::Text, "LIST",
            "With --screen-size: error targets in verify's terms, every view meeting each, e.g. "
            "iou=0.99,depth_p95=0.01,normal=3,albedo=30 (defaults: iou 1 - 4/PX, about a pixel of outline error, at "
            "most 0.995; depth_p95=" + number(BudgetTarget{}.depth_p95) + ", normal=" + number(BudgetTarget{}.normal_deg) +
            "; albedo unchecked)"),
        [budget](BakeJob& j, const OptionValue& v) {
            std::string why;
            if (!parseTarget(v.text, budget(j).target, why)) usage("--target:", why);
        },
        [](const BakeJob& j) { return j.budget ? targetJson(j.budget->target) : json(); });
    add(row("max-bytes", OptionKind::Text, "B",
            "With --screen-size: the most texture bytes the atlas may take (as the manifest's bytes.texture; K, M, G: "
            "powers of 1024); exit 1 when nothing within it meets the target"),
        [budget](BakeJob& j, const OptionValue& v) {
            if (!parseByteCount(v.text, budget(j).max_bytes))
                usage("--max-bytes", "must be a byte count (1 or more, K, M or G for 1024, 1024^2, 1024^3), not " +
                                         quotedWord(v.text));
        },
        [](const BakeJob& j) { return j.budget && j.budget->max_bytes ? json(j.budget->max_bytes) : json(); });
    return t;
}

// What the row takes, for an error message: "a whole number from 1 to 16384", "one of u8, u16, f16, f32".
std::string takes(const BakeOption& o) {
    switch (o.kind) {
        case OptionKind::Int:
            return "a whole number from " + number(o.lo) + " to " + number(o.hi);
        case OptionKind::IntOrAuto:
            return "auto or a whole number from " + number(o.lo) + " to " + number(o.hi);
        case OptionKind::Real:
            return "a number from " + number(o.lo) + " to " + number(o.hi);
        case OptionKind::Choice:
            return "one of " + join(o.choices, ", ");
        case OptionKind::List:
            return "a list of " + join(o.choices, ", ");
        case OptionKind::Pair:
            return "two finite numbers START,END";
        case OptionKind::Flag:
            return "true or false";
        case OptionKind::Text:
            return "text";
    }
    return "";
}

// A number of the row's kind from text, checked against its range (whole where it must be).
double parseNumber(const BakeOption& o, const std::string& who, const std::string& text) {
    size_t used = 0;
    double v = 0.0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    const bool whole = o.kind == OptionKind::Int || o.kind == OptionKind::IntOrAuto;
    if (used == 0 || used != text.size() || !std::isfinite(v) || v < o.lo || v > o.hi || (whole && v != std::floor(v)))
        usage(who, "must be " + takes(o) + ", not " + quotedWord(text));
    return v;
}

void check(const BakeOption& o, const std::string& who, OptionValue& v) {
    if (o.kind == OptionKind::Choice && std::find(o.choices.begin(), o.choices.end(), v.text) == o.choices.end())
        usage(who, "must be " + takes(o) + ", not " + quotedWord(v.text));
    if (o.kind == OptionKind::List)
        for (const std::string& item : v.list)
            if (std::find(o.choices.begin(), o.choices.end(), item) == o.choices.end())
                usage(who, "names an unknown item " + quotedWord(item) + " (" + join(o.choices, ", ") + ")");
    if (o.kind == OptionKind::Pair && !(std::isfinite(v.number) && std::isfinite(v.second)))
        usage(who, "must be " + takes(o));
}

}  // namespace

const std::vector<BakeOption>& bakeOptions() {
    static const std::vector<BakeOption> table = makeTable();
    return table;
}

std::string optionKey(const BakeOption& o) {
    std::string k = o.name;
    for (char& c : k)
        if (c == '-') c = '_';
    return k;
}

std::string optionFlag(const BakeOption& o) {
    return o.cli.empty() ? "--" + o.name : o.cli;
}

const BakeOption* findBakeOption(const std::string& name) {
    for (const BakeOption& o : bakeOptions())
        if (o.name == name || optionKey(o) == name) return &o;
    return nullptr;
}

void noteFixed(BakeJob& job, const std::set<std::string>& given) {
    if (!job.budget) return;
    for (const std::string& name : given)
        if (kSearched.count(name)) job.budget->fixed.insert(name);
}

void setBakeOption(BakeJob& job, const BakeOption& o, const std::string& text) {
    const std::string who = optionFlag(o);
    OptionValue v;
    switch (o.kind) {
        case OptionKind::Int:
        case OptionKind::Real:
            v.number = parseNumber(o, who, text);
            break;
        case OptionKind::IntOrAuto:
            v.automatic = text == "auto";
            if (!v.automatic) v.number = parseNumber(o, who, text);
            break;
        case OptionKind::Choice:
        case OptionKind::Text:
            v.text = text;
            break;
        case OptionKind::List:
            v.list = split(text, ',');
            break;
        case OptionKind::Pair: {
            const std::vector<std::string> two = split(text, ',');
            BakeOption real = o;
            real.kind = OptionKind::Real;
            real.lo = -HUGE_VAL;
            real.hi = HUGE_VAL;
            if (two.size() != 2) usage(who, "must be START,END in seconds, not " + quotedWord(text));
            v.number = parseNumber(real, who, two[0]);
            v.second = parseNumber(real, who, two[1]);
            break;
        }
        case OptionKind::Flag:
            // A flag on the command line: present. "--no-X" sets X false.
            v.flag = o.cli.rfind("--no-", 0) != 0;
            break;
    }
    check(o, who, v);
    o.set(job, v);
}

void setBakeOption(BakeJob& job, const BakeOption& o, const json& value) {
    const std::string who = "option " + quotedWord(optionKey(o));
    OptionValue v;
    auto whole = [&](const json& j) {
        if (!j.is_number_integer()) usage(who, "must be " + takes(o));
        const bool big = j.is_number_unsigned() && j.get<uint64_t>() > uint64_t(INT64_MAX);
        const double d = big ? HUGE_VAL : double(j.get<int64_t>());
        if (d < o.lo || d > o.hi) usage(who, "is out of range: it must be " + takes(o));
        return d;
    };
    switch (o.kind) {
        case OptionKind::Int:
            v.number = whole(value);
            break;
        case OptionKind::IntOrAuto:
            v.automatic = value.is_string() && value.get<std::string>() == "auto";
            if (!v.automatic) v.number = whole(value);
            break;
        case OptionKind::Real:
            if (!value.is_number() || !std::isfinite(value.get<double>())) usage(who, "must be a finite number");
            v.number = value.get<double>();
            if (v.number < o.lo || v.number > o.hi) usage(who, "is out of range: it must be " + takes(o));
            break;
        case OptionKind::Choice:
            if (!value.is_string()) usage(who, "must be " + takes(o));
            v.text = value.get<std::string>();
            break;
        case OptionKind::Text:
            if (value.is_number_integer()) v.text = std::to_string(value.get<int64_t>());  // "axes": 2, "animation": 0
            else if (value.is_string()) v.text = value.get<std::string>();
            else usage(who, "must be a string");
            break;
        case OptionKind::List:
            if (value.is_array()) {
                for (const json& m : value) {
                    if (!m.is_string()) usage(who, "must be a list of strings");
                    v.list.push_back(m.get<std::string>());
                }
            } else if (value.is_string()) {
                v.list = split(value.get<std::string>(), ',');
            } else {
                usage(who, "must be a list");
            }
            break;
        case OptionKind::Pair:
            if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number())
                usage(who, "must be [start, end] in seconds");
            v.number = value[0].get<double>();
            v.second = value[1].get<double>();
            break;
        case OptionKind::Flag:
            if (!value.is_boolean()) usage(who, "must be true or false");
            v.flag = value.get<bool>();
            break;
    }
    check(o, who, v);
    o.set(job, v);
}

std::string optionHelp(const BakeOption& o) {
    std::string h = o.help;
    if (o.kind == OptionKind::Int || o.kind == OptionKind::IntOrAuto || o.kind == OptionKind::Real)
        h += " (" + number(o.lo) + " to " + number(o.hi) + ")";
    return h;
}

std::string optionDefault(const BakeOption& o) {
    if (o.kind == OptionKind::Flag) return "";
    const json d = o.get(BakeJob{});
    if (d.is_null()) return "";
    if (d.is_string()) return d.get<std::string>();
    if (!d.is_array()) return number(d.get<double>());
    std::vector<std::string> words;
    for (const json& w : d) words.push_back(w.is_string() ? w.get<std::string>() : w.dump());
    return join(words, ",");
}

void checkBakeJob(const BakeJob& job, const std::set<std::string>& given) {
    validateSettings(job.settings);
    checkFrameRequest(job.frames);
    if (!job.budget) return;
    if (!given.count("screen-size") && job.budget->screen_size == 0)
        throw Error(ErrorCode::Usage, "", "--target and --max-bytes need --screen-size");
    checkBudgetRequest(*job.budget);
}

json settingsJson(const BakeSettings& settings) {
    BakeJob job;
    job.settings = settings;
    json out = json::object();
    for (const BakeOption& o : bakeOptions())
        if (o.group == BakeOption::Group::Settings) out[optionKey(o)] = o.get(job);
    return out;
}

json requestJson(const BakeJob& job) {
    json options = json::object();
    for (const BakeOption& o : bakeOptions()) options[optionKey(o)] = o.get(job);
    json r = {{"options", options}, {"animated", job.animated}};
    if (job.budget)
        r["budget"] = {{"screen_size", job.budget->screen_size},
                       {"target", targetJson(job.budget->target)},
                       {"max_bytes", job.budget->max_bytes ? json(job.budget->max_bytes) : json()},
                       {"fixed", job.budget->fixed}};
    return r;
}

// ---- names the rest of the library shares ----

bool parseAxes(const std::string& text, BakeSettings& s) {
    if (text == "auto") {
        s.axes_count.reset();
        s.axes_list.clear();
        return true;
    }
    if (text == "1" || text == "2" || text == "3") {
        s.axes_count = text[0] - '0';
        s.axes_list.clear();
        return true;
    }
    std::vector<int> list;
    for (const std::string& word : split(text, ',')) {
        const int a = word == "x" ? 0 : word == "y" ? 1 : word == "z" ? 2 : -1;
        if (a < 0 || std::find(list.begin(), list.end(), a) != list.end()) return false;
        list.push_back(a);
    }
    if (list.empty() || list.size() > 3) return false;
    s.axes_list = list;
    s.axes_count = int(list.size());
    return true;
}

std::string axesName(const BakeSettings& s) {
    if (s.axes_list.empty()) return s.axes_count ? std::to_string(*s.axes_count) : std::string("auto");
    std::string out;
    for (int a : s.axes_list) out += (out.empty() ? "" : ",") + std::string(axisName(a));
    return out;
}

bool parseCompression(const std::string& name, int& level) {
    if (name == "fast") level = 1;
    else if (name == "default") level = 6;
    else if (name == "small") level = 9;
    else return false;
    return true;
}

const char* compressionName(int level) {
    return level == 1 ? "fast" : level == 6 ? "default" : level == 9 ? "small" : nullptr;
}

}  // namespace libbake
