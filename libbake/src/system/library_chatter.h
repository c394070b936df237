// Internal: libraries that print to standard error themselves. Every error is one line of ours, so their
// own lines are kept off the terminal while they run.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <mutex>

namespace libbake::detail {

// libpng, under OpenImageIO's PNG reader, prints "libpng error: ..." to standard error itself, before
// OpenImageIO reports the same failure (which our one-line error carries). Runs `f` with file descriptor 2
// pointed at /dev/null (process-wide, so serialised), restored however `f` ends.
// One lock for every caller (a static inside the template would be one per instantiation).
inline std::mutex& chatterLock() {
    static std::mutex lock;
    return lock;
}

template <class F>
auto withoutLibraryChatter(F&& f) {
    const std::lock_guard<std::mutex> guard(chatterLock());
    std::fflush(stderr);
    const int saved = dup(STDERR_FILENO);
    FILE* sink = std::fopen("/dev/null", "w");
    if (saved >= 0 && sink) dup2(fileno(sink), STDERR_FILENO);
    struct Restore {
        int saved;
        FILE* sink;
        ~Restore() {
            std::fflush(stderr);
            if (saved >= 0) {
                dup2(saved, STDERR_FILENO);
                close(saved);
            }
            if (sink) std::fclose(sink);
        }
    } restore{saved, sink};
    return f();
}

}  // namespace libbake::detail
