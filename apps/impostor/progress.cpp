#include <unistd.h>

#include <cstdio>

#include "commands.h"

namespace impostor {

ProgressBar::ProgressBar(bool quiet) : active_(!quiet && isatty(STDERR_FILENO)) {}

ProgressBar::~ProgressBar() {
    finish();
}

void ProgressBar::update(const std::string& stage, double fraction, const std::string& detail) {
    if (!active_) return;
    int percent = int(fraction * 100.0 + 0.5);
    if (stage == stage_ && percent == last_percent_ && detail == last_detail_) return;
    last_detail_ = detail;
    if (stage != stage_ && !stage_.empty()) std::fputs("\n", stderr);
    stage_ = stage;
    last_percent_ = percent;
    const int width = 40, filled = percent * width / 100;
    std::fprintf(stderr, "\r%-16s [%.*s%*s] %3d%% %s\033[K", stage.c_str(), filled,
                 "########################################", width - filled, "", percent, detail.c_str());
    std::fflush(stderr);
}

void ProgressBar::finish() {
    if (active_ && !stage_.empty()) std::fputs("\n", stderr);
    stage_.clear();
}

}  // namespace impostor
