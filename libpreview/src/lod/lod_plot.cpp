#include "lod_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>
#include <vector>

#include "libbake/budget_request.h"

namespace libpreview {

using nlohmann::json;

namespace {

constexpr double kPanelW = 380, kPanelH = 260, kLeft = 70, kTop = 40, kGap = 110;

struct Axis {
    double lo, hi;  // log10 of the range shown
    double at(double v, double length) const { return (std::log10(v) - lo) / (hi - lo) * length; }
};

Axis logAxis(double lo, double hi) {
    lo = std::floor(std::log10(lo));
    hi = std::ceil(std::log10(hi));
    if (hi <= lo) hi = lo + 1;
    return {lo, hi};
}

std::string number(double v) {
    char b[32];
    if (v >= 1.0 && v == std::floor(v)) std::snprintf(b, sizeof b, "%.0f", v);
    else std::snprintf(b, sizeof b, "%g", v);
    return b;
}

// Text as SVG holds it: a file name may carry & < > or quotes.
std::string escaped(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '\'': out += "&apos;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

const char* colour(const std::string& kind, size_t k) {
    static const char* blues[] = {"#1f5fbf", "#4a90d9", "#7fb3e6", "#0b3d91", "#5a7fa8"};
    if (kind == "impostor") return "#c0392b";
    if (kind == "mesh") return "#222222";
    return blues[k % 5];
}

struct Panel {
    double x0;
    Axis x, y;
    std::string ylabel;
};

void frame(std::ostringstream& s, const Panel& p, const std::vector<int>& sizes) {
    s << "<rect x='" << p.x0 << "' y='" << kTop << "' width='" << kPanelW << "' height='" << kPanelH
      << "' fill='none' stroke='#888'/>\n";
    for (int size : sizes) {
        const double x = p.x0 + p.x.at(size, kPanelW);
        s << "<line x1='" << x << "' y1='" << kTop << "' x2='" << x << "' y2='" << kTop + kPanelH << "' stroke='#eee'/>"
          << "<text x='" << x << "' y='" << kTop + kPanelH + 16 << "' text-anchor='middle'>" << size << "</text>\n";
    }
    for (double e = p.y.lo; e <= p.y.hi + 1e-9; e += 1.0) {
        const double y = kTop + kPanelH - (e - p.y.lo) / (p.y.hi - p.y.lo) * kPanelH;
        s << "<line x1='" << p.x0 << "' y1='" << y << "' x2='" << p.x0 + kPanelW << "' y2='" << y << "' stroke='#eee'/>"
          << "<text x='" << p.x0 - 6 << "' y='" << y + 4 << "' text-anchor='end'>" << number(std::pow(10.0, e)) << "</text>\n";
    }
    s << "<text x='" << p.x0 + kPanelW / 2 << "' y='" << kTop + kPanelH + 34
      << "' text-anchor='middle'>screen size (pixels of the bounding sphere's height)</text>\n"
      << "<text transform='translate(" << p.x0 - 52 << "," << kTop + kPanelH / 2 << ") rotate(-90)' text-anchor='middle'>"
      << p.ylabel << "</text>\n";
}

// One candidate's series in a panel: a line through its points, filled where it meets the target.
void series(std::ostringstream& s, const Panel& p, const std::vector<int>& sizes, const json& c, const char* col,
            const std::function<double(const std::string& key)>& value) {
    std::ostringstream line;
    for (int size : sizes) {
        const std::string key = std::to_string(size);
        const double v = value(key);
        if (!(v > 0)) continue;
        const double x = p.x0 + p.x.at(size, kPanelW);
        const double y = kTop + kPanelH - std::clamp(p.y.at(v, kPanelH), 0.0, kPanelH);
        line << (line.tellp() > 0 ? " " : "") << x << "," << y;
        const bool meets = c["figures"][key].value("meets_target", false);
        s << "<circle cx='" << x << "' cy='" << y << "' r='4' stroke='" << col << "' fill='" << (meets ? col : "white")
          << "'/>\n";
    }
    s << "<polyline points='" << line.str() << "' fill='none' stroke='" << col << "'/>\n";
}

}  // namespace

std::string lodPlotSvg(const json& report) {
    std::vector<int> sizes = report.at("screen_sizes").get<std::vector<int>>();
    std::sort(sizes.begin(), sizes.end());
    const json& cands = report.at("candidates");
    const auto crowd = [](const json& c, const std::string& key) { return c["crowd_ms"].value(key, 0.0); };
    const auto error = [](const json& c, const std::string& key) {
        return std::max(1e-4, 1.0 - c["figures"][key].value("iou_min", 1.0));
    };
    double ms_lo = 1e30, ms_hi = 0;
    for (const json& c : cands)
        for (int size : sizes) {
            const double v = crowd(c, std::to_string(size));
            if (v > 0) ms_lo = std::min(ms_lo, v), ms_hi = std::max(ms_hi, v);
        }
    if (ms_hi <= 0) ms_lo = 1, ms_hi = 10;
    // Screen sizes: their own range, a fifth of it spare on each side.
    const double span = std::max(0.3, std::log10(double(sizes.back()) / double(sizes.front())));
    const Axis x{std::log10(double(sizes.front())) - 0.2 * span, std::log10(double(sizes.back())) + 0.2 * span};
    const Panel cost{kLeft, x, logAxis(ms_lo, ms_hi), "the crowd's frame time, ms (llvmpipe)"};
    const Panel err{kLeft + kPanelW + kGap, x, logAxis(1e-4, 1.0), "1 - worst IoU over the views"};
    std::ostringstream s;
    const double width = kLeft + 2 * kPanelW + kGap + 30, height = kTop + kPanelH + 70 + 18 * double(cands.size());
    s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height
      << "' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='" << kLeft << "' y='20' font-size='13'>"
      << escaped(std::filesystem::path(report["source"].value("file", std::string())).filename().string()) << " ("
      << report["source"].value("triangles", 0) << " triangles): cost and error against screen size</text>\n";
    frame(s, cost, sizes);
    frame(s, err, sizes);
    // The target's IoU at each size (defaultBudgetIou where the request left it unset).
    std::ostringstream target;
    for (int size : sizes) {
        const double iou = report["target"]["iou"].is_number() ? report["target"]["iou"].get<double>()
                                                             : libbake::defaultBudgetIou(size);
        target << (target.tellp() > 0 ? " " : "") << err.x0 + x.at(size, kPanelW) << ","
               << kTop + kPanelH - std::clamp(err.y.at(std::max(1e-4, 1.0 - iou), kPanelH), 0.0, kPanelH);
    }
    s << "<polyline points='" << target.str() << "' fill='none' stroke='#27ae60' stroke-dasharray='5,3'/>\n";
    for (size_t k = 0; k < cands.size(); ++k) {
        const json& c = cands[k];
        const char* col = colour(c.value("kind", std::string()), k);
        series(s, cost, sizes, c, col, [&](const std::string& key) { return crowd(c, key); });
        if (c.value("kind", std::string()) != "mesh")  // the mesh is the reference: no error to show
            series(s, err, sizes, c, col, [&](const std::string& key) { return error(c, key); });
        const double ly = kTop + kPanelH + 56 + 18 * double(k);
        s << "<circle cx='" << kLeft + 5 << "' cy='" << ly - 4 << "' r='4' fill='" << col << "'/><text x='" << kLeft + 16
          << "' y='" << ly << "'>" << c.value("kind", std::string()) << " " << escaped(c.value("file", std::string())) << " ("
          << c.value("triangles", 0) << " triangles, " << c.value("gpu_bytes", 0) << " GPU bytes)</text>\n";
    }
    // The level drawn at each size, ringed in both panels.
    for (int size : sizes) {
        const std::string key = std::to_string(size), file = report["choice"].value(key, std::string());
        for (const json& c : cands)
            if (c.value("file", std::string()) == file)
                for (const Panel* p : {&cost, &err}) {
                    if (p == &err && c.value("kind", std::string()) == "mesh") continue;
                    const double v = p == &cost ? crowd(c, key) : error(c, key);
                    if (!(v > 0)) continue;
                    s << "<circle cx='" << p->x0 + x.at(size, kPanelW) << "' cy='"
                      << kTop + kPanelH - std::clamp(p->y.at(v, kPanelH), 0.0, kPanelH)
                      << "' r='8' fill='none' stroke='#27ae60' stroke-width='2'/>\n";
                }
    }
    s << "<text x='" << kLeft << "' y='" << kTop + kPanelH + 56 + 18 * double(cands.size())
      << "' fill='#27ae60'>dashed: the IoU the target asks; ringed: the level chosen; filled: meets the whole target</text>\n"
      << "</svg>\n";
    return s.str();
}

}  // namespace libpreview
