// Opening what a user hands in (libbake/input_file.h): one set of rules for every input file.
#include "libbake/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "libbake/system.h"

namespace libbake {

namespace fs = std::filesystem;

namespace {

// What a stat says a non-regular file is, for the message.
std::string kindOf(const struct stat& st) {
    if (S_ISDIR(st.st_mode)) return "a folder";
    if (S_ISFIFO(st.st_mode)) return "a FIFO (named pipe)";
    if (S_ISCHR(st.st_mode)) return "a character device";
    if (S_ISBLK(st.st_mode)) return "a block device";
    if (S_ISSOCK(st.st_mode)) return "a socket";
    return "not a regular file";
}

void checkStat(const struct stat& st, const std::string& path, const InputRules& rules) {
    if (!S_ISREG(st.st_mode))
        throw Error(rules.code, path, "is " + kindOf(st) + ", not a regular file (a " + rules.what + " must be one)");
    if (uint64_t(st.st_size) > rules.max_bytes)
        throw Error(ErrorCode::TooLarge, path,
                    "is " + std::to_string(uint64_t(st.st_size)) + " bytes; a " + rules.what + " is at most " +
                        std::to_string(rules.max_bytes));
}

}  // namespace

bool insideFolder(const std::string& path, const std::string& folder) {
    std::error_code ec;
    const fs::path f = fs::weakly_canonical(fs::absolute(fs::path(path), ec), ec);
    if (ec) return false;
    const fs::path d = fs::weakly_canonical(fs::absolute(fs::path(folder), ec), ec);
    if (ec) return false;
    const auto mismatch = std::mismatch(d.begin(), d.end(), f.begin(), f.end());
    return mismatch.first == d.end() && f != d;
}

uint64_t checkInputFile(const std::string& path, const InputRules& rules) {
    struct stat st {};
    if (path.empty()) throw Error(rules.code, path, "no file named");
    if (lstat(path.c_str(), &st) != 0) throw Error(rules.code, path, "no such file");
    const bool link = S_ISLNK(st.st_mode);
    if (stat(path.c_str(), &st) != 0) throw Error(rules.code, path, "is a link to a file that does not exist");
    if (!S_ISREG(st.st_mode))
        throw Error(rules.code, path, "is " + kindOf(st) + ", not a regular file (a " + rules.what + " must be one)");
    if (!rules.inside.empty() && !insideFolder(path, rules.inside))
        throw Error(rules.code, path,
                    std::string(link ? "is a link to a file outside " : "lies outside ") + rules.inside_name + " (" +
                        printable(rules.inside, 300) + "): not read (a " + rules.what + " is read only from there)");
    checkStat(st, path, rules);
    return uint64_t(st.st_size);
}

std::string readInputFile(const std::string& path, const InputRules& rules) {
    checkInputFile(path, rules);
    // O_NONBLOCK: opening a FIFO (swapped in after the check) returns at once instead of waiting for a writer.
    const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw Error(rules.code, path, std::string("cannot be opened: ") + std::strerror(errno));
    struct Closer {
        int fd;
        ~Closer() { close(fd); }
    } closer{fd};
    struct stat st {};
    if (fstat(fd, &st) != 0) throw Error(rules.code, path, std::string("cannot be read: ") + std::strerror(errno));
    checkStat(st, path, rules);
    checkMemory(uint64_t(st.st_size), path, "reading the " + rules.what);
    std::string bytes(size_t(st.st_size), '\0');
    size_t got = 0;
    while (got < bytes.size()) {
        const ssize_t n = read(fd, bytes.data() + got, bytes.size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw Error(rules.code, path, std::string("cannot be read: ") + std::strerror(errno));
        if (n == 0) break;  // shorter than it was a moment ago: read what is there
        got += size_t(n);
    }
    bytes.resize(got);
    return bytes;
}

void checkJsonDepth(const std::string& text, const std::string& file, int limit, ErrorCode code) {
    int depth = 0;
    bool in_string = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\') ++i;
            else if (c == '"') in_string = false;
            continue;
        }
        if (c == '"') in_string = true;
        else if (c == '[' || c == '{') {
            if (++depth > limit)
                throw Error(code, file, "nests brackets deeper than " + std::to_string(limit) + " levels (not a document this reads)");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

}  // namespace libbake
