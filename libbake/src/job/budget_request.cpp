// The request side of `bake --screen-size` (libbake/budget_request.h); the search is libpreview's.
#include "libbake/budget_request.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "libbake/error.h"

namespace libbake {

namespace {

Error usage(const std::string& why) {
    return Error(ErrorCode::Usage, "", why);
}

std::string number(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}

}  // namespace

bool parseTarget(const std::string& text, BudgetTarget& target, std::string& why) {
    BudgetTarget t = target;
    std::stringstream list(text);
    for (std::string item; std::getline(list, item, ',');) {
        const size_t eq = item.find('=');
        const std::string key = item.substr(0, eq);
        double v = 0.0;
        bool ok = eq != std::string::npos;
        if (ok) {
            try {
                size_t used = 0;
                const std::string value = item.substr(eq + 1);
                v = std::stod(value, &used);
                ok = used == value.size() && std::isfinite(v);
            } catch (const std::exception&) {
                ok = false;
            }
        }
        struct Key {
            const char* name;
            double lo, hi;
        };
        static const Key keys[] = {{"iou", 0, 1}, {"depth_p95", 0, 1}, {"normal", 0, 180}, {"albedo", 0, 100}};
        const Key* k = nullptr;
        for (const Key& c : keys)
            if (key == c.name) k = &c;
        if (!k) {
            why = "unknown target " + quotedWord(key) + " (choose from iou, depth_p95, normal, albedo)";
            return false;
        }
        if (!ok || v < k->lo || v > k->hi) {
            why = "target " + key + " must be a number from " + number(k->lo) + " to " + number(k->hi) + ", not '" +
                  (eq == std::string::npos ? std::string() : item.substr(eq + 1)) + "'";
            return false;
        }
        if (key == "iou") t.iou = v;
        if (key == "depth_p95") t.depth_p95 = v;
        if (key == "normal") t.normal_deg = v;
        if (key == "albedo") t.albedo_psnr = v;
    }
    target = t;
    return true;
}

nlohmann::json targetJson(const BudgetTarget& t) {
    return {{"iou", t.iou ? nlohmann::json(*t.iou) : nlohmann::json()},
            {"depth_p95", t.depth_p95},
            {"normal", t.normal_deg},
            {"albedo", t.albedo_psnr ? nlohmann::json(*t.albedo_psnr) : nlohmann::json()}};
}

double defaultBudgetIou(int screen_size) {
    return std::min(0.995, 1.0 - 4.0 / double(std::max(1, screen_size)));
}

std::vector<int> budgetResolutions(int screen_size) {
    const int top = std::min(16384, std::max(16, 2 * screen_size));
    std::vector<int> out;
    for (int p = 16; p <= 16384; p *= 2) {
        for (int r : {p, p + p / 2}) {
            if (r > 16384) break;
            out.push_back(r);
            if (r >= top) return out;
        }
    }
    return out;
}

void checkBudgetRequest(const BudgetRequest& request) {
    if (request.screen_size < kMinScreenSize || request.screen_size > kMaxScreenSize)
        throw usage("--screen-size must be " + std::to_string(kMinScreenSize) + " to " +
                    std::to_string(kMaxScreenSize) + " pixels");
    if (request.max_frames < 1) throw usage("the budget's frame count must be 1 or more");
}

bool parseByteCount(const std::string& text, uint64_t& bytes) {
    size_t used = 0;
    double v = -1.0;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    double unit = 1.0;
    if (used > 0 && used + 1 == text.size()) {
        const char c = char(std::toupper(static_cast<unsigned char>(text[used])));
        unit = c == 'K' ? 1024.0 : c == 'M' ? 1048576.0 : c == 'G' ? 1073741824.0 : 0.0;
        if (unit > 0.0) ++used;
    }
    if (used == 0 || used != text.size() || !(v * unit >= 1.0) || v * unit > 1e15) return false;
    bytes = uint64_t(std::llround(v * unit));
    return true;
}

}  // namespace libbake
