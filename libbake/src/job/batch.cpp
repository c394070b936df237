#include "libbake/batch.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <cmath>

#include "libbake/bake_options.h"
#include "libbake/error.h"
#include "libbake/input_file.h"
#include "libbake/load_mesh.h"
#include "libbake/system.h"

namespace libbake {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::set<std::string> kMeshExtensions = {"gltf", "glb", "obj", "ply", "off", "stl"};

// An output name as the atlas folder it names below the output root, normalised ("a//b/" -> "a/b"), or
// empty when it names no folder strictly inside the root: absolute, empty, "." or ".." anywhere (an input
// "...obj" has the stem "..": its atlas replaced the folder above the root and the root with it), NUL.
std::string normalisedOutput(const std::string& name) {
    const fs::path p(name);
    if (name.empty() || p.is_absolute() || name.find('\0') != std::string::npos) return "";
    std::string out;
    for (const auto& part : p) {
        const std::string s = part.string();
        if (s == ".." || s == ".") return "";
        if (s.empty()) continue;  // the empty name after a trailing '/'
        out += (out.empty() ? "" : "/") + s;
    }
    return out;
}

// The default output of an input: its stem, or where that names no folder ("...obj", ".obj": "..", ".")
// the file name with its extension's dot made '_' (".._obj"), as a second file of one stem is named.
std::string defaultOutput(const fs::path& input) {
    const std::string stem = normalisedOutput(input.stem().string());
    if (!stem.empty() && stem.find('/') == std::string::npos) return stem;
    std::string name = input.filename().string();
    const size_t dot = name.rfind('.');
    if (dot != std::string::npos) name[dot] = '_';
    return normalisedOutput(name);
}

// Two outputs that would write over each other: the same folder, or one inside the other (the outer
// atlas replaces its folder whole, the inner one with it). Marks the later entry failed, naming the first.
void refuseCollisions(std::vector<BatchEntry>& entries) {
    std::map<std::string, std::string> outputs;    // output -> where it was first named
    std::map<std::string, std::string> ancestors;  // every folder above an output -> where
    for (BatchEntry& e : entries) {
        if (!e.error.empty()) continue;
        if (auto it = outputs.find(e.output); it != outputs.end()) {
            e.error = "output \"" + e.output + "\" is already written by " + it->second;
            continue;
        }
        if (auto it = ancestors.find(e.output); it != ancestors.end()) {
            e.error = "output \"" + e.output + "\" holds the atlas folder of " + it->second;
            continue;
        }
        std::vector<std::string> above;
        for (size_t slash = e.output.find('/'); slash != std::string::npos; slash = e.output.find('/', slash + 1))
            above.push_back(e.output.substr(0, slash));
        bool inside = false;
        for (const std::string& a : above)
            if (auto it = outputs.find(a); it != outputs.end()) {
                e.error = "output \"" + e.output + "\" lies inside the atlas folder \"" + a + "\" of " + it->second;
                inside = true;
                break;
            }
        if (inside) continue;
        outputs.emplace(e.output, e.where);
        for (const std::string& a : above) ancestors.emplace(a, e.where);
    }
}

std::vector<BatchEntry> readFolder(const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && kMeshExtensions.count(fileExtension(e.path().string())))
            files.push_back(e.path());
    std::sort(files.begin(), files.end());
    std::vector<BatchEntry> out;
    std::set<std::string> taken;
    for (const fs::path& f : files) {
        BatchEntry e;
        e.input = f.string();
        e.output = defaultOutput(f);
        if (taken.count(e.output)) e.output += "_" + fileExtension(f.string());  // duck.obj beside duck.glb
        taken.insert(e.output);
        e.where = (dir / f.filename()).string();
        e.options = json::object();
        out.push_back(e);
    }
    refuseCollisions(out);
    return out;
}

BatchEntry readLine(const std::string& line, const fs::path& base, const std::string& where) {
    BatchEntry e;
    e.where = where;
    try {
        checkJsonDepth(line, where, 64);
    } catch (const Error& err) {
        e.error = err.what();
        return e;
    }
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
        e.error = "not a JSON object";
        return e;
    }
    if (!j.contains("input") || !j["input"].is_string() || j["input"].get<std::string>().empty()) {
        e.error = "needs \"input\", the mesh file";
        return e;
    }
    const fs::path in(j["input"].get<std::string>());
    e.input = (in.is_absolute() ? in : base / in).string();
    e.output = defaultOutput(in);
    if (j.contains("output")) {
        e.output = j["output"].is_string() ? normalisedOutput(j["output"].get<std::string>()) : "";
        if (e.output.empty()) {
            e.error = "\"output\" must name a folder inside the output root (relative, no \".\" or \"..\")";
            return e;
        }
    } else if (e.output.empty()) {
        e.error = "the input's name gives no output folder name: give \"output\"";
        return e;
    }
    e.options = j;
    e.options.erase("input");
    e.options.erase("output");
    return e;
}

// A job line's option keys through the option table (libbake/bake_options.h): a key is a row's name with
// - as _, its value checked by the row's kind and range.
void applyOption(const std::string& key, const json& value, BakeJob& job) {
    const BakeOption* o = findBakeOption(key);
    if (!o || !o->batch || optionKey(*o) != key)
        throw Error(ErrorCode::Usage, "", "option " + quotedWord(key) + " is not a bake option");
    setBakeOption(job, *o, value);
}

}  // namespace

std::vector<BatchEntry> readBatch(const std::string& jobs) {
    std::error_code ec;
    if (!fs::exists(jobs, ec)) throw Error(ErrorCode::InputMissing, jobs, "no such file or folder");
    if (fs::is_directory(jobs, ec)) return readFolder(jobs);
    // The input rules (input_file.h): a regular file (a FIFO or a link to /dev/zero as the job file is refused,
    // not read forever), at most 1 GiB (ten million jobs).
    InputRules rules;
    rules.what = "jobs file";
    rules.max_bytes = uint64_t(1) << 30;
    std::istringstream f(readInputFile(jobs, rules));
    const fs::path base = fs::path(jobs).parent_path();
    std::vector<BatchEntry> out;
    int n = 0;
    for (std::string line; std::getline(f, line);) {
        ++n;
        const size_t first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        out.push_back(readLine(line, base, jobs + ":" + std::to_string(n)));
    }
    refuseCollisions(out);
    return out;
}

bool inShard(const BatchEntry& e, int index, int count) {
    uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bit
    for (unsigned char c : e.output) h = (h ^ c) * 1099511628211ull;
    return count <= 1 || int(h % uint64_t(count)) == index;
}

BakeJob batchJob(const BatchEntry& e, const BakeJob& defaults, const std::string& out_root,
                 const std::set<std::string>& given) {
    BakeJob job = defaults;
    job.input = e.input;
    job.output = (fs::path(out_root) / e.output).string();
    std::set<std::string> names = given;
    for (const auto& [key, value] : e.options.items()) {
        applyOption(key, value, job);
        names.insert(findBakeOption(key)->name);
    }
    noteFixed(job, names);
    checkBakeJob(job, names);
    return job;
}

bool atlasUpToDate(const BakeJob& job) {
    try {
        const json m = readManifest(job.output);
        auto text = [](const json& obj, const char* key) {
            return obj.is_object() && obj.contains(key) && obj[key].is_string() ? obj[key].get<std::string>() : std::string();
        };
        return m.contains("source") && text(m["source"], "sha1") == inputSha1(job.input) &&
               text(m, "generator") == std::string("impostor ") + version() && m.contains("request") &&
               m["request"] == requestJson(job);
    } catch (const Error&) {
        return false;  // no atlas there, or not a readable one: bake it
    }
}

json BatchRecord::toJson() const {
    return {{"input", input},
            {"output", output},
            {"status", status},
            {"shard", shard},
            {"exit_code", exit_code},
            {"message", message},
            {"seconds", {{"load", load_seconds}, {"bake", bake_seconds}, {"write", write_seconds}, {"total", seconds}}},
            {"bytes", bytes}};
}

namespace {

// The atlas folder's parent, symlinks resolved, inside the output root, resolved: a folder below the root
// that is a link to elsewhere would put the atlas (and the replacing of an earlier one) outside it.
void checkInsideRoot(const std::string& root, const BatchEntry& e) {
    std::error_code ec;
    const fs::path r = fs::weakly_canonical(fs::absolute(root, ec), ec);
    const fs::path parent = fs::weakly_canonical(fs::absolute(fs::path(root) / e.output, ec).parent_path(), ec);
    if (ec) throw Error(ErrorCode::OutputFailed, e.where, "output \"" + e.output + "\" cannot be resolved: " + ec.message());
    const auto [end, unused] = std::mismatch(r.begin(), r.end(), parent.begin(), parent.end());
    if (end != r.end())
        throw Error(ErrorCode::OutputFailed, e.where,
                    "output \"" + e.output + "\" leads outside the output root through a link (" + parent.string() + ")");
}

BatchRecord bakeEntry(const BatchEntry& e, const BatchOptions& o) {
    BatchRecord r;
    r.input = e.input;
    r.output = (fs::path(o.out_root) / e.output).string();
    const auto t0 = std::chrono::steady_clock::now();
    auto fail = [&](int code, const std::string& why) {
        r.status = "failed";
        r.exit_code = code;
        r.message = why;
    };
    try {
        if (!e.error.empty()) throw Error(ErrorCode::Usage, e.where, e.error);
        checkInsideRoot(o.out_root, e);
        const BakeJob job = batchJob(e, o.defaults, o.out_root, o.given);
        if (!o.force && atlasUpToDate(job)) {
            r.status = "skipped";
            r.message = "up to date (same input SHA-1, request and generator)";
        } else if (o.dry_run) {
            r.status = "pending";
            r.message = fs::exists(job.output) ? "to bake again (its atlas is not up to date)" : "to bake";
        } else {
            const BakeOutcome done = o.bake ? o.bake(job) : bakeToAtlas(job);
            r.load_seconds = done.load_seconds;
            r.bake_seconds = done.bake_seconds;
            r.write_seconds = done.write_seconds;
            r.bytes = done.bytes;
            for (const std::string& w : done.source.warnings) r.message += (r.message.empty() ? "" : "; ") + w;
        }
    } catch (const Error& err) {
        fail(exitStatus(err.code()), err.file().empty() ? printable(e.where, 300) + ": " + err.what() : err.describe());
    } catch (const std::bad_alloc&) {
        fail(exitStatus(ErrorCode::TooLarge), printable(e.input, 300) + ": out of memory");
    } catch (const std::exception& err) {
        fail(exitStatus(ErrorCode::Internal), printable(e.input, 300) + ": internal error: " + printable(err.what(), 2000));
    }
    r.seconds = secondsSince(t0);
    return r;
}

}  // namespace

std::vector<BatchRecord> runBatch(const std::vector<BatchEntry>& entries, const BatchOptions& o,
                                  const std::function<void(const BatchRecord&, size_t, size_t)>& done) {
    std::vector<const BatchEntry*> mine;
    for (const BatchEntry& e : entries)
        if (inShard(e, o.shard_index, o.shard_count)) mine.push_back(&e);
    std::vector<BatchRecord> out;
    for (const BatchEntry* e : mine) {
        out.push_back(bakeEntry(*e, o));
        out.back().shard = o.shard_index;
        if (done) done(out.back(), out.size(), mine.size());
    }
    return out;
}

}  // namespace libbake
