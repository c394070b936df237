#include "libbake/winding_intervals.h"

#include <algorithm>

namespace libbake {


void windingIntervals(const std::vector<libtrace::Hit>& hits, const ShellRule& rule, std::vector<Interval>& out,
                      IntervalStats& stats) {
    const float h = rule.thickness;
    out.clear();
    size_t i = 0;
    bool open_pieces_done = false;  // every pass runs to the last crossing: the first gives their shells
    while (i < hits.size()) {
        int count = 0;
        size_t open = 0;
        bool restarted = false;
        for (; i < hits.size(); ++i) {
            const libtrace::Hit& hit = hits[i];
            if (rule.open_triangles && rule.open_triangles[hit.triangle]) {
                if (!open_pieces_done) {
                    const uint32_t k = uint32_t(i);
                    // A sheet modelled twice, back to back (both copies open): one sheet, widened below
                    // about its middle as the counter's coincident faces are.
                    if (i + 1 < hits.size() && rule.open_triangles[hits[i + 1].triangle] &&
                        hits[i + 1].front != hit.front && hits[i + 1].t - hit.t < h) {
                        out.push_back({hit.t, hits[i + 1].t, k, k + 1});
                        stats.unmatched_hits += 2;
                        stats.open_piece_hits += 2;
                        ++i;
                        continue;
                    }
                    out.push_back(hit.front ? Interval{hit.t, hit.t + h, k, k} : Interval{hit.t - h, hit.t, k, k});
                    ++stats.unmatched_hits;
                    ++stats.open_piece_hits;
                }
                continue;
            }
            const bool front = hit.front != bool(rule.inside_out_triangles && rule.inside_out_triangles[hit.triangle]);
            if (front) {
                if (count == 0) open = i;
                ++count;
            } else if (count == 0) {
                // A back face seen from outside: the solid lies just before it.
                out.push_back({hit.t - h, hit.t, uint32_t(i), uint32_t(i)});
                ++stats.unmatched_hits;
            } else if (--count == 0) {
                out.push_back({hits[open].t, hit.t, uint32_t(open), uint32_t(i)});
            }
        }
        open_pieces_done = true;
        if (count > 0) {
            // Still inside when the ray leaves: the crossing that opened the interval has no partner.
            // Make it a shell (the solid lies just behind a front face) and count again after it.
            out.push_back({hits[open].t, hits[open].t + h, uint32_t(open), uint32_t(open)});
            ++stats.unmatched_hits;
            i = open + 1;
            restarted = true;
        }
        if (!restarted) break;
    }
    for (Interval& iv : out) {
        if (iv.end - iv.start < h) {
            float mid = 0.5f * (iv.start + iv.end);
            iv.start = mid - 0.5f * h;
            iv.end = mid + 0.5f * h;
            if (iv.start_hit != iv.end_hit) ++stats.widened;
        }
    }
    std::sort(out.begin(), out.end(), [](const Interval& a, const Interval& b) { return a.start < b.start; });
    size_t kept = 0;
    for (size_t k = 0; k < out.size(); ++k) {
        if (kept > 0 && out[k].start <= out[kept - 1].end) {
            if (out[k].end > out[kept - 1].end) {
                out[kept - 1].end = out[k].end;
                out[kept - 1].end_hit = out[k].end_hit;
            }
        } else {
            out[kept++] = out[k];
        }
    }
    out.resize(kept);
}

bool fitIntervals(std::vector<Interval>& iv, size_t max_intervals) {
    if (max_intervals == 0) {
        bool any = !iv.empty();
        iv.clear();
        return any;
    }
    bool merged = false;
    while (iv.size() > max_intervals) {
        size_t best = 0;
        float gap = iv[1].start - iv[0].end;
        for (size_t k = 1; k + 1 < iv.size(); ++k) {
            float g = iv[k + 1].start - iv[k].end;
            if (g < gap) {
                gap = g;
                best = k;
            }
        }
        iv[best].end = iv[best + 1].end;
        iv[best].end_hit = iv[best + 1].end_hit;
        iv.erase(iv.begin() + long(best) + 1);
        merged = true;
    }
    return merged;
}

}  // namespace libbake
