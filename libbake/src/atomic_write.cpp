#include "libbake/atomic_write.h"

#include <unistd.h>

#include "libbake/error.h"

namespace libbake {

namespace fs = std::filesystem;

fs::path temporaryPath(const fs::path& path) {
    const fs::path name = path.filename();
    return path.parent_path() /
           (name.stem().string() + ".tmp-" + std::to_string(getpid()) + name.extension().string());
}

void writeFileAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
    std::error_code ec;
    const fs::path target = fs::absolute(fs::path(path), ec).lexically_normal();
    if (!fs::is_directory(target.parent_path(), ec))
        throw Error(ErrorCode::OutputFailed, path, "its folder does not exist");
    const fs::path tmp = temporaryPath(target);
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
    fs::remove_all(tmp, ec);
    if (!fs::create_directory(tmp, ec)) throw Error(ErrorCode::OutputFailed, dir, "cannot create a folder beside it: " + ec.message());
    try {
        fill(tmp);
        // Swap into place: an earlier folder is moved aside first and removed after the rename.
        fs::path old;
        if (fs::exists(target, ec)) {
            old = target.parent_path() / (target.filename().string() + ".old-" + std::to_string(getpid()));
            fs::remove_all(old, ec);
            fs::rename(target, old, ec);
            if (ec) throw Error(ErrorCode::OutputFailed, dir, "cannot move the earlier folder aside: " + ec.message());
        }
        fs::rename(tmp, target, ec);
        if (ec) {
            const std::string why = ec.message();
            if (!old.empty()) fs::rename(old, target, ec);
            throw Error(ErrorCode::OutputFailed, dir, "cannot rename the finished folder into place: " + why);
        }
        if (!old.empty()) fs::remove_all(old, ec);
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
}

}  // namespace libbake
