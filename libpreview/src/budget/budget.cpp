#include "libpreview/budget.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "libbake/atomic_write.h"
#include "libbake/bake_options.h"
#include "libbake/error.h"
#include "libpreview/verify_atlas.h"

namespace fs = std::filesystem;

namespace libpreview {

namespace {

libbake::Error usage(const std::string& why) {
    return libbake::Error(libbake::ErrorCode::Usage, "", why);
}


}  // namespace

namespace {

// The trial folder beside the output (same file system), removed when the search ends however it ends.
struct TrialFolder {
    fs::path path;
    explicit TrialFolder(const std::string& output) {
        fs::path target = fs::absolute(fs::path(output)).lexically_normal();
        if (target.filename().empty()) target = target.parent_path();
        const std::string prefix = target.filename().string() + ".trial-";
        libbake::removeStaleTemporaries(target.parent_path(), prefix, "");
        path = target.parent_path() / (prefix + std::to_string(getpid()));
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    ~TrialFolder() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    TrialFolder(const TrialFolder&) = delete;
    TrialFolder& operator=(const TrialFolder&) = delete;
};

std::string axesListOf(const libbake::BakeResult& r) {
    std::string s = libbake::axisName(int(r.volume.axis));
    for (size_t k = 1; k < r.axes.size(); ++k) s += std::string(",") + libbake::axisName(int(r.axes[k].axis));
    return s;
}

// The frames trials are verified on: every frame of a short clip, else `count` spread over it.
std::vector<int> spreadFrames(int frame_count, int count) {
    std::vector<int> out;
    if (frame_count <= count) {
        for (int k = 0; k < frame_count; ++k) out.push_back(k);
        return out;
    }
    for (int i = 0; i < count; ++i) out.push_back(int(std::lround(double(i) * (frame_count - 1) / (count - 1))));
    return out;
}

class Search {
  public:
    Search(const libbake::BakeJob& job, const BudgetRequest& request)
        : job_(job), rq_(request), folder_(job.output) {
        iou_default_ = !rq_.target.iou;
        if (iou_default_) rq_.target.iou = defaultBudgetIou(rq_.screen_size);
        frames_ = libbake::loadJobFrames(job);
        source_ = libbake::jobSource(job, frames_);
        verify_.views = libbake::defaultViews();
        verify_.rig.width = verify_.rig.height = rq_.screen_size;
        verify_.frames = spreadFrames(int(frames_.times.size()), std::max(1, rq_.max_frames));
        verify_.references = &references_;
    }

    BudgetResult run();

  private:
    std::optional<size_t> trial(libbake::BakeSettings s);
    bool better(uint64_t bytes) const { return !best_ || bytes < trials_[*best_].texture_bytes; }
    uint64_t lowerBoundBytes(const libbake::BakeSettings& s, int axes) const;
    void smallestResolution(const libbake::BakeSettings& base, int axes);
    void cheaperEncodings();
    nlohmann::json trialJson(const BudgetTrial& t) const;
    nlohmann::json budgetJson(double seconds) const;
    [[noreturn]] void unmet() const;
    bool progress(const std::string& what) const {
        if (!rq_.progress) return true;
        return rq_.progress(what, std::min(0.99, double(trials_.size()) / double(expected_)));
    }

    const libbake::BakeJob& job_;
    BudgetRequest rq_;  // the target resolved (the default IoU for the screen size)
    bool iou_default_ = false;
    TrialFolder folder_;
    libbake::FrameSet frames_;
    libbake::SourceInfo source_;
    VerifyOptions verify_;
    ReferenceCache references_;
    std::vector<BudgetTrial> trials_;
    std::vector<libbake::BakeSettings> settings_;  // per trial
    std::optional<size_t> best_;                   // the smallest trial that meets the target
    std::optional<libbake::BakeResult> best_result_;
    std::vector<std::string> best_warnings_;
    std::vector<int> resolutions_;
    size_t expected_ = 1;
};

// A lower bound on a setting's texture bytes before it is baked: its resolution with 2 layers per axis.
uint64_t Search::lowerBoundBytes(const libbake::BakeSettings& s, int axes) const {
    const int frame_count = int(frames_.times.size());
    const libbake::AtlasLayout layout =
        libbake::layoutFrames(frame_count, s.resolution, frame_count > 1 ? s.gutter : 0);
    const uint64_t texels = uint64_t(layout.width()) * uint64_t(layout.height());
    const uint64_t depth = s.depth_format == libbake::DepthFormat::U8 ? 1 : s.depth_format == libbake::DepthFormat::F32 ? 4 : 2;
    const int layers = s.layers.value_or(2);
    return uint64_t(axes) * texels * uint64_t((layers + 3) / 4 * 4) * depth;
}

// Bakes, writes and verifies one setting; the trial's index, or nothing when the bake is refused (too
// large for this machine). Bakes with more bytes than the best so far or the cap are not verified.
std::optional<size_t> Search::trial(libbake::BakeSettings s) {
    const auto t0 = std::chrono::steady_clock::now();
    BudgetTrial t;
    t.resolution = s.resolution;
    t.depth_format = s.depth_format;
    t.normal_format = s.normal_format;
    std::ostringstream what;
    what << "trial " << trials_.size() + 1 << ": " << s.resolution << "^2, "
         << libbake::axesName(s) << " axes";
    if (s.layers) what << ", " << *s.layers << " layers";
    if (!progress(what.str())) throw libbake::Error(libbake::ErrorCode::Cancelled, job_.input, "cancelled");
    s.progress = nullptr;
    std::vector<std::string> warnings;
    libbake::BakeResult r;
    try {
        libbake::validateSettings(s, int(frames_.times.size()));
        libbake::validateFrameCount(s, int(frames_.times.size()));
        r = libbake::bakeJobFrames(frames_, s, &warnings, source_.topology);
    } catch (const libbake::Error& e) {
        if (e.code() != libbake::ErrorCode::TooLarge) throw;
        return std::nullopt;
    }
    t.layers = r.stack().layers;
    t.axes = int(r.axes.size());
    t.axes_list = axesListOf(r);
    t.texture_bytes = libbake::textureBytes(r, s);
    if (rq_.max_bytes && t.texture_bytes > rq_.max_bytes) t.skipped = "over --max-bytes";
    else if (!better(t.texture_bytes)) t.skipped = "not smaller than the smallest that meets the target";
    if (t.skipped.empty()) {
        libbake::SourceInfo src = source_;
        const nlohmann::json manifest = libbake::writeAtlas(folder_.path.string(), r, s, src);
        t.file_bytes = manifest["bytes"]["files"].get<uint64_t>();
        ImpostorRenderer renderer(folder_.path.string());
        VerifyOptions vo = verify_;
        vo.render.filter = defaultFilter(libtrace::ShadingMode::Opaque, t.axes);
        const VerifyResult v = verifyAtlas(renderer, frames_, vo);
        libbake::Thresholds th;
        th.min_iou = *rq_.target.iou;
        th.max_depth_error = rq_.target.depth_p95;
        if (r.has_normals) th.max_normal_error_deg = rq_.target.normal_deg;
        if (r.has_albedo && rq_.target.albedo_psnr) th.min_albedo_psnr = rq_.target.albedo_psnr;
        bool pass = false;
        const nlohmann::json report = libbake::verificationReport(v.views, th, pass);
        const nlohmann::json& sum = report["summary"];
        t.verified = true;
        t.iou_min = sum["iou_min"].get<double>();
        t.depth_error_p95_max = sum["depth_error_p95_max"].get<double>();
        t.normal_error_median_deg_max = sum["normal_error_median_deg_max"].get<double>();
        t.albedo_psnr_min = sum["albedo_psnr_min"].get<double>();
        t.meets = pass;
    }
    t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    trials_.push_back(t);
    settings_.push_back(s);
    const size_t index = trials_.size() - 1;
    if (t.meets && better(t.texture_bytes)) {
        best_ = index;
        best_result_ = std::move(r);
        best_warnings_ = warnings;
    }
    return index;
}

// The smallest resolution of the list that meets the target with these axes: the largest usable one first
// (when it fails, a smaller one would too: the error falls as the resolution grows), then a binary search
// below it. Settings whose bytes cannot beat the best so far are not baked.
void Search::smallestResolution(const libbake::BakeSettings& base, int axes) {
    auto at = [&](size_t i) {
        libbake::BakeSettings s = base;
        s.resolution = resolutions_[i];
        return s;
    };
    auto ruledOut = [&](size_t i) {
        const uint64_t bound = lowerBoundBytes(at(i), axes);
        return (rq_.max_bytes && bound > rq_.max_bytes) || !better(bound);
    };
    long hi = long(resolutions_.size()) - 1;
    while (hi >= 0 && ruledOut(size_t(hi))) --hi;
    // The top: the largest whose exact bytes are usable.
    std::optional<size_t> top;
    for (; hi >= 0; --hi) {
        top = trial(at(size_t(hi)));
        if (top && trials_[*top].skipped.empty()) break;
    }
    if (hi < 0 || !top || !trials_[*top].meets) return;
    long lo = 0, below = hi - 1;
    while (lo <= below) {
        const long mid = (lo + below) / 2;
        if (ruledOut(size_t(mid))) {
            below = mid - 1;
            continue;
        }
        const std::optional<size_t> k = trial(at(size_t(mid)));
        if (!k || trials_[*k].meets || !trials_[*k].skipped.empty())
            below = mid - 1;  // met (or too large, too many bytes: so are the larger ones): look lower
        else
            lo = mid + 1;
    }
}

// On the smallest atlas found: u8 depth, xyz8 normals, fewer layers, then a smaller resolution with what
// was kept; each change stays where the target still holds.
void Search::cheaperEncodings() {
    if (!best_) return;
    auto tryChange = [&](const std::function<void(libbake::BakeSettings&)>& change) {
        libbake::BakeSettings s = settings_[*best_];
        change(s);
        const std::optional<size_t> k = trial(s);
        return k && trials_[*k].meets && best_ == k;
    };
    const bool normals = settings_[*best_].normals;
    if (!rq_.fixes("depth-format") && settings_[*best_].depth_format != libbake::DepthFormat::U8)
        tryChange([](libbake::BakeSettings& s) { s.depth_format = libbake::DepthFormat::U8; });
    if (normals && !rq_.fixes("normal-format") && settings_[*best_].normal_format != libbake::NormalFormat::Xyz8)
        tryChange([](libbake::BakeSettings& s) { s.normal_format = libbake::NormalFormat::Xyz8; });
    if (!rq_.fixes("layers"))
        for (int l = trials_[*best_].layers - 2; l >= 2; l -= 2)
            if (!tryChange([l](libbake::BakeSettings& s) { s.layers = l; })) break;
    if (!rq_.fixes("resolution")) {
        auto it = std::find(resolutions_.begin(), resolutions_.end(), trials_[*best_].resolution);
        while (it != resolutions_.end() && it != resolutions_.begin()) {
            const int r = *--it;
            if (!tryChange([r](libbake::BakeSettings& s) { s.resolution = r; })) break;
        }
    }
}

nlohmann::json Search::trialJson(const BudgetTrial& t) const {
    nlohmann::json j = {{"resolution", t.resolution},
                        {"axes", t.axes_list},
                        {"layers", t.layers},
                        {"depth_format", libbake::depthFormatName(t.depth_format)},
                        {"normal_format", libbake::normalFormatName(t.normal_format)},
                        {"bytes", {{"texture", t.texture_bytes}, {"files", t.file_bytes}}},
                        {"verified", t.verified},
                        {"meets", t.meets}};
    if (t.verified) {
        j["iou_min"] = t.iou_min;
        j["depth_error_p95_max"] = t.depth_error_p95_max;
        j["normal_error_median_deg_max"] = t.normal_error_median_deg_max;
        j["albedo_psnr_min"] = t.albedo_psnr_min;
    } else {
        j["skipped"] = t.skipped;
    }
    if (!job_.settings.reproducible) j["seconds"] = t.seconds;
    return j;
}

nlohmann::json Search::budgetJson(double seconds) const {
    nlohmann::json searched = nlohmann::json::array();
    if (!rq_.fixes("resolution")) searched.push_back("resolution");
    if (!rq_.fixes("axes")) searched.push_back("axes");
    if (!rq_.fixes("layers")) searched.push_back("layers");
    if (!rq_.fixes("depth-format")) searched.push_back("depth_format");
    if (!rq_.fixes("normal-format") && job_.settings.normals) searched.push_back("normal_format");
    nlohmann::json trials = nlohmann::json::array();
    for (const BudgetTrial& t : trials_) trials.push_back(trialJson(t));
    nlohmann::json b = {
        {"screen_size", rq_.screen_size},
        {"target", targetJson(rq_.target)},
        {"iou_rule", iou_default_ ? "default: 1 - 4 / screen_size, at most 0.995" : "given"},
        {"max_bytes", rq_.max_bytes ? nlohmann::json(rq_.max_bytes) : nlohmann::json()},
        {"bytes_measure", "texture: the maps uncompressed as stored, what a GPU holds (the manifest's bytes.texture)"},
        {"verified_with",
         {{"views", verify_.views.size()},
          {"size", {rq_.screen_size, rq_.screen_size}},
          {"frames", verify_.frames},
          {"distance_radii", verify_.rig.distance},
          {"fov", verify_.rig.fov_deg},
          {"march", marchName(verify_.render.march)},
          {"filter", "auto"},
          {"rule", "every view meets every target, as impostor verify's thresholds"}}},
        {"searched", searched},
        {"resolutions", resolutions_},
        {"chosen", trialJson(trials_[*best_])},
        {"chosen_trial", *best_},
        {"trials", trials}};
    if (!job_.settings.reproducible) b["seconds"] = seconds;
    return b;
}

void Search::unmet() const {
    std::ostringstream o;
    o << "no setting within the limits meets iou >= " << *rq_.target.iou << ", depth_p95 <= " << rq_.target.depth_p95
      << ", normal <= " << rq_.target.normal_deg;
    if (rq_.target.albedo_psnr) o << ", albedo >= " << *rq_.target.albedo_psnr;
    o << " at " << rq_.screen_size << " px";
    if (rq_.max_bytes) o << " within " << rq_.max_bytes << " bytes";
    o << " (" << trials_.size() << (trials_.size() == 1 ? " trial" : " trials");
    const BudgetTrial* closest = nullptr;
    for (const BudgetTrial& t : trials_)
        if (t.verified && (!closest || t.texture_bytes > closest->texture_bytes)) closest = &t;
    if (closest)
        o << "; the largest verified, " << closest->resolution << "^2 along " << closest->axes_list << " with "
          << closest->layers << " layers (" << closest->texture_bytes << " bytes), reached IoU " << closest->iou_min
          << ", depth p95 " << closest->depth_error_p95_max << ", normal " << closest->normal_error_median_deg_max
          << " deg, albedo " << closest->albedo_psnr_min << " dB";
    else
        o << "; none small enough to verify";
    o << ")";
    throw libbake::Error(libbake::ErrorCode::TargetUnmet, job_.input, o.str());
}

BudgetResult Search::run() {
    const auto t0 = std::chrono::steady_clock::now();
    resolutions_ = rq_.fixes("resolution") ? std::vector<int>{job_.settings.resolution} : budgetResolutions(rq_.screen_size);
    std::vector<int> axes_counts = rq_.fixes("axes") ? std::vector<int>{0} : std::vector<int>{1, 2, 3};
    const size_t steps = size_t(std::ceil(std::log2(double(resolutions_.size()) + 1.0)));
    expected_ = axes_counts.size() * (1 + steps) + 5;
    for (int a : axes_counts) {
        libbake::BakeSettings s = job_.settings;
        if (a > 0) {
            s.axes_count = a;
            s.axes_list.clear();
        }
        const int axes = a > 0 ? a : !s.axes_list.empty() ? int(s.axes_list.size()) : s.axes_count.value_or(1);
        smallestResolution(s, axes);
    }
    cheaperEncodings();
    if (!best_) unmet();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    BudgetResult out;
    out.trials = trials_;
    out.chosen = *best_;
    out.budget = budgetJson(seconds);
    libbake::BakeJob chosen = job_;
    chosen.settings = settings_[*best_];
    chosen.settings.progress = job_.settings.progress;
    libbake::BakeOutcome o;
    o.source = source_;
    for (const std::string& w : best_warnings_) o.source.warnings.push_back(w);
    o.source.budget = out.budget;  // (the request, `budget` included, is the job's: jobSource)
    o.times = frames_.times;
    o.result = std::move(*best_result_);
    o.bake_seconds = seconds;
    out.outcome = libbake::writeOutcome(chosen, std::move(o));
    return out;
}

}  // namespace

BudgetResult bakeForBudget(const libbake::BakeJob& job) {
    if (!job.budget) throw usage("the job asks for no screen size");
    return bakeForBudget(job, *job.budget);
}

BudgetResult bakeForBudget(const libbake::BakeJob& job, const BudgetRequest& request) {
    checkBudgetRequest(request);
    libbake::validateSettings(job.settings);
    libbake::checkOutputDir(job.output, job.input);
    Search search(job, request);
    return search.run();
}

}  // namespace libpreview
