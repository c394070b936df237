// Facts about the machine every stage asks in one place: how much memory the process may still take, and
// the guard that turns an allocation it cannot make into an error naming the file and the request.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace libbake {

// Memory this process may still take now, in bytes: physical memory available (MemAvailable; 8 GiB where
// it cannot be read), capped by what is left of an address-space limit (ulimit -v) and of a cgroup v2
// memory limit, and by IMPOSTOR_MEMORY_LIMIT (bytes) where the environment sets it.
uint64_t availableMemoryBytes();

// The share of the available memory one request may take: 80 %.
uint64_t memoryBudgetBytes();

// Error TooLarge naming `file` when `bytes` exceed memoryBudgetBytes(): "`what` needs N MiB; M MiB are
// available". Every allocation sized by a file's numbers is checked here before it is made.
void checkMemory(uint64_t bytes, const std::string& file, const std::string& what);

// Seconds from t0 to now (the timings the bake, batch and verify reports carry).
inline double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace libbake
