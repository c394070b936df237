#include <unistd.h>

#include <cstdio>

#include "commands.h"

namespace impostor {

ProgressBar::ProgressBar(bool quiet) : active_(!quiet && isatty(STDERR_FILENO)) {}

ProgressBar::~ProgressBar() {
    finish();
}

void ProgressBar::update(const std::string& stage, double fraction) {
    if (!active_) return;
    int percent = int(fraction * 100.0 + 0.5);
    if (stage == stage_ && percent == last_percent_) return;
    if (stage != stage_ && !stage_.empty()) std::fputs("\n", stderr);
    stage_ = stage;
    last_percent_ = percent;
    const int width = 40, filled = percent * width / 100;
    std::fprintf(stderr, "\r%-16s [%.*s%*s] %3d%%", stage.c_str(), filled,
                 "########################################", width - filled, "", percent);
    std::fflush(stderr);
}

void ProgressBar::finish() {
    if (active_ && !stage_.empty()) std::fputs("\n", stderr);
    stage_.clear();
}

}  // namespace impostor
