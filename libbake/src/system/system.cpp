#include "libbake/system.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "libbake/error.h"

namespace libbake {

namespace {

// A "Key:  value kB" line's value in bytes from a /proc file; 0 when absent.
uint64_t procValue(const char* file, const std::string& wanted) {
    std::ifstream f(file);
    std::string key, unit;
    for (std::string line; std::getline(f, line);) {
        std::istringstream ls(line);
        uint64_t value = 0;
        if (ls >> key >> value >> unit && key == wanted) return value * 1024;
    }
    return 0;
}

// A cgroup v2 file's number ("max": none).
bool cgroupValue(const char* file, uint64_t& value) {
    std::ifstream f(file);
    std::string word;
    if (!(f >> word) || word == "max") return false;
    try {
        value = std::stoull(word);
        return true;
    } catch (const std::exception&) {
        return false;
    }
}

}  // namespace

uint64_t availableMemoryBytes() {
    uint64_t avail = procValue("/proc/meminfo", "MemAvailable:");
    if (avail == 0) avail = uint64_t(8) << 30;
    // What is left of an address-space limit (ulimit -v): a process run under a 4 GB cap must refuse a
    // request it cannot map, by name, not be killed making it.
    struct rlimit rl {};
    if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) {
        const uint64_t used = procValue("/proc/self/status", "VmSize:");
        avail = std::min<uint64_t>(avail, uint64_t(rl.rlim_cur) > used ? uint64_t(rl.rlim_cur) - used : 0);
    }
    // And of a container's memory limit (cgroup v2).
    uint64_t max = 0, current = 0;
    if (cgroupValue("/sys/fs/cgroup/memory.max", max) && cgroupValue("/sys/fs/cgroup/memory.current", current))
        avail = std::min<uint64_t>(avail, max > current ? max - current : 0);
    // And of the user's own cap (a farm job's share of its node).
    if (const char* cap = std::getenv("IMPOSTOR_MEMORY_LIMIT")) {
        char* end = nullptr;
        const unsigned long long v = std::strtoull(cap, &end, 10);
        if (end && end != cap && *end == '\0') avail = std::min<uint64_t>(avail, uint64_t(v));
    }
    return avail;
}

uint64_t memoryBudgetBytes() {
    return availableMemoryBytes() / 10 * 8;
}

void checkMemory(uint64_t bytes, const std::string& file, const std::string& what) {
    const uint64_t have = memoryBudgetBytes();
    if (bytes > have)
        throw Error(ErrorCode::TooLarge, file,
                    what + " needs " + std::to_string(bytes >> 20) + " MiB; " + std::to_string(have >> 20) +
                        " MiB may be taken (80 % of what is available, address-space and container limits included)");
}

}  // namespace libbake
