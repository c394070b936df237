#include "libbake/atomic_write.h"

#include <signal.h>
#include <stdio.h>  // renameat2 (glibc 2.28)
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <fcntl.h>
#include <map>
#include <mutex>
#include <set>

#include "libbake/error.h"

namespace libbake {

namespace fs = std::filesystem;

fs::path temporaryPath(const fs::path& path) {
    const fs::path name = path.filename();
    return path.parent_path() /
           (name.stem().string() + ".tmp-" + std::to_string(getpid()) + name.extension().string());
}

namespace {

// The names in a folder that look like a temporary (NAME.WORD-PID[.EXT]: ours are .tmp-, .old- and
// bake --screen-size's .trial-), read once per folder and process: a batch writes thousands of atlases into
// one root, and reading the whole root before each write made a batch quadratic in its size (with 7 000
// atlases in the root it baked 48 small assets/s; read once, 191/s over all 10 000). A temporary that
// another process leaves after that read is removed by the next process that writes beside it.
std::mutex candidates_mutex;
std::map<fs::path, std::set<std::string>> candidates;

bool looksTemporary(const std::string& name) {
    for (size_t dot = name.find('.'); dot != std::string::npos; dot = name.find('.', dot + 1)) {
        size_t i = dot + 1;
        while (i < name.size() && std::islower(static_cast<unsigned char>(name[i]))) ++i;
        if (i > dot + 1 && i + 1 < name.size() && name[i] == '-' && std::isdigit(static_cast<unsigned char>(name[i + 1])))
            return true;
    }
    return false;
}

// Temporaries beside `parent`/`prefix`PID`suffix` left by processes that no longer run (killed while
// writing): removed, so an interrupted bake, batch or preview leaves nothing behind for long.
void removeStale(const fs::path& parent, const std::string& prefix, const std::string& suffix) {
    std::error_code ec;
    const std::lock_guard<std::mutex> lock(candidates_mutex);
    auto [it, first] = candidates.try_emplace(parent);
    if (first)
        for (const auto& e : fs::directory_iterator(parent, ec)) {
            std::string name = e.path().filename().string();
            if (looksTemporary(name)) it->second.insert(std::move(name));
        }
    for (auto c = it->second.lower_bound(prefix); c != it->second.end() && c->compare(0, prefix.size(), prefix) == 0;) {
        const std::string& name = *c;
        bool stale = false;
        if (name.size() > prefix.size() + suffix.size() &&
            name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
            const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
            if (!digits.empty() && digits.size() <= 9 && digits.find_first_not_of("0123456789") == std::string::npos) {
                const pid_t pid = pid_t(std::stol(digits));
                stale = pid != getpid() && kill(pid, 0) != 0 && errno == ESRCH;
            }
        }
        if (stale) {
            fs::remove_all(parent / name, ec);
            c = it->second.erase(c);
        } else {
            ++c;
        }
    }
}

// Puts `tmp` in place of `target`. An existing target is exchanged with tmp in one step where the kernel
// can (renameat2 RENAME_EXCHANGE: at every instant `target` is the old folder or the new one), then the
// old one (now at tmp) is removed; elsewhere the old folder is moved aside first, leaving an instant
// without `target` that the next run repairs (a leftover "NAME.old-PID" of a dead process is removed).
void swapIntoPlace(const fs::path& tmp, const fs::path& target, const std::string& dir) {
    std::error_code ec;
    if (fs::exists(target, ec)) {
        if (renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
            fs::remove_all(tmp, ec);  // the earlier folder, now under the temporary name
            return;
        }
        const fs::path old = target.parent_path() / (target.filename().string() + ".old-" + std::to_string(getpid()));
        fs::remove_all(old, ec);
        fs::rename(target, old, ec);
        if (ec) throw Error(ErrorCode::OutputFailed, dir, "cannot move the earlier folder aside: " + ec.message());
        fs::rename(tmp, target, ec);
        if (ec) {
            const std::string why = ec.message();
            fs::rename(old, target, ec);
            throw Error(ErrorCode::OutputFailed, dir, "cannot rename the finished folder into place: " + why);
        }
        fs::remove_all(old, ec);
        return;
    }
    fs::rename(tmp, target, ec);
    if (ec) throw Error(ErrorCode::OutputFailed, dir, "cannot rename the finished folder into place: " + ec.message());
}

}  // namespace

void removeStaleTemporaries(const fs::path& parent, const std::string& prefix, const std::string& suffix) {
    removeStale(parent, prefix, suffix);
}

void writeFileAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
    std::error_code ec;
    const fs::path target = fs::absolute(fs::path(path), ec).lexically_normal();
    if (!fs::is_directory(target.parent_path(), ec))
        throw Error(ErrorCode::OutputFailed, path, "its folder does not exist");
    // A device, pipe or socket (`--json /dev/null`, `/dev/stdout`, a FIFO a script reads): written to as it
    // is. Renamed over, it would become a regular file -- as root, /dev/null itself (it happened here).
    const fs::file_status st = fs::status(target, ec);
    if (!ec && fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st)) {
        write(path);
        return;
    }
    const fs::path tmp = temporaryPath(target);
    removeStale(target.parent_path(), target.stem().string() + ".tmp-", target.extension().string());
    try {
        write(tmp.string());
    } catch (const Error& e) {
        fs::remove(tmp, ec);
        // The temporary name is ours, not the user's: report the path asked for.
        throw Error(e.code(), e.file() == tmp.string() ? path : e.file(), e.what());
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw Error(ErrorCode::OutputFailed, path, "cannot rename into place: " + ec.message());
    }
}


void writeFolderAtomically(const std::string& dir, const std::function<void(const fs::path& tmp)>& fill) {
    std::error_code ec;
    const fs::path abs = fs::absolute(fs::path(dir), ec).lexically_normal();
    const fs::path target = abs.filename().empty() ? abs.parent_path() : abs;
    fs::create_directories(target.parent_path(), ec);
    if (ec)
        throw Error(ErrorCode::OutputFailed, dir,
                    "cannot create folder " + target.parent_path().string() + ": " + ec.message());
    const fs::path tmp = target.parent_path() / (target.filename().string() + ".tmp-" + std::to_string(getpid()));
    removeStale(target.parent_path(), target.filename().string() + ".tmp-", "");
    removeStale(target.parent_path(), target.filename().string() + ".old-", "");
    fs::remove_all(tmp, ec);
    if (!fs::create_directory(tmp, ec)) throw Error(ErrorCode::OutputFailed, dir, "cannot create a folder beside it: " + ec.message());
    try {
        fill(tmp);
        swapIntoPlace(tmp, target, dir);
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
}

}  // namespace libbake
