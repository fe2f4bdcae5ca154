#include "reader.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "enhance.h"
#include "localise.h"
#include "reader_decode.h"
#include "reader_views.h"

namespace checkout::barcode_retail {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// One read() of one frame: the views cut from it so far, what the decoders
// read in them, and the work and time of each phase. The public members are
// the phases, called by read() in order.
class ReadPass {
 public:
  ReadPass(const cv::Mat& gray, const ReaderConfig& config, WorkerPool& pool, CrashCounts& crashes)
      : gray_(gray), config_(config), pool_(pool), crashes_(crashes) {}

  void decode_rotations();
  void localise_and_cut();
  void decode_cut_views();
  void fall_back_to_whole_frame();
  void confirm_lone_reads();
  void enhance_if_nothing_accepted();
  std::vector<Symbol> symbols();
  std::string report(const CrashCounts& lifetime, double total_ms) const;

 private:
  void decode_from(size_t first) {
    decode_views(pool_, views_, first, obs_, crashes_, zbar_, config_.zbar_rows);
  }
  std::vector<Judged> judge_now();
  void cut_turned_views();
  void deblur(const std::vector<size_t>& which);
  const cv::Mat& source(Filter f);
  void confirm_round(size_t from_view);
  void cut_rereads(const Judged& j, size_t from_view, bool& padded);
  void add_inner_regions();
  std::vector<size_t> regions_with_bars();
  void cut_enhanced_views(const std::vector<size_t>& barred);

  const cv::Mat& gray_;
  const ReaderConfig& config_;
  WorkerPool& pool_;
  CrashCounts& crashes_;
  std::vector<View> views_;
  std::vector<Observation> obs_;
  std::vector<Candidate> found_;
  size_t marked_ = 0;  // obs_[marked_..] are not yet checked for being partial (judge_now)
  double localise_ms_ = 0, decode_ms_ = 0, fallback_ms_ = 0, confirm_ms_ = 0, enhance_ms_ = 0;
  int candidates_ = 0, enhance_skipped_ = 0;
  ZbarWork zbar_;
  std::vector<int> region_edges_;  // count_bar_edges of each region at the enhancement round
  // Enhanced views of kDeblur are cut from the deconvolved photo (made on
  // entry to the enhancement round), all others from the photo itself.
  // The deconvolved photo: all of a small frame, the surroundings of the
  // regions asked for so far in a large one (the enhancement round asks for
  // those past the bar-edge gate, a lone read's deblur re-read for all).
  const bool small_deblur_ = gray_.total() <= kFullFrameMaxPixels / 2;
  cv::Mat deblurred_;
  std::vector<bool> deblurred_region_;
};

std::vector<Judged> ReadPass::judge_now() {
  mark_partial(gray_, views_, found_, obs_, marked_);
  marked_ = obs_.size();
  return judge(obs_, config_.catalogue,
               config_.mode == Mode::kFast ? OneDecoder::kAny : OneDecoder::kZxingOnly,
               config_.itf_lengths);
}

// Sweep mode (the paper's baseline): the full frame at 0, 45, ..., 315 deg.
void ReadPass::decode_rotations() {
  views_.push_back(full_view(gray_));
  for (int k = 1; k < 8; ++k)
    views_.push_back(rotated_view(views_[0], 45.0 * k, "rot" + std::to_string(45 * k)));
  const auto t1 = Clock::now();
  decode_from(0);
  decode_ms_ = ms_since(t1);
  found_ = localise_barcodes(gray_);  // only for the scan directions of the partial-symbol test
}

// Fast mode's first views: the whole frame (a small one, or any when the
// localiser finds no region), turned copies of a small one, and an upright
// crop of each region.
void ReadPass::localise_and_cut() {
  const auto t1 = Clock::now();
  found_ = localise_barcodes(gray_);
  candidates_ = static_cast<int>(found_.size());
  const bool small_frame = gray_.total() <= kFullFrameMaxPixels;
  if (small_frame || found_.empty()) views_.push_back(whole_view(gray_));
  if (small_frame) cut_turned_views();
  for (size_t i = 0; i < found_.size(); ++i) {
    views_.push_back(crop_view(gray_, found_[i].box, 0.25, 640, "crop" + std::to_string(i)));
    views_.back().candidate = static_cast<int>(i);
  }
  localise_ms_ = ms_since(t1);
}

// A small frame is also decoded whole, turned so the strongest regions'
// bars stand upright: context and quiet zones survive, one interpolation.
void ReadPass::cut_turned_views() {
  std::vector<double> turned;
  for (size_t i = 0; i < found_.size() && i < 2; ++i) {
    const double a = found_[i].box.angle;
    auto off_axis = [](double x, double y) {
      const double d = std::fmod(std::fabs(x - y), 180.0);
      return std::min(d, 180.0 - d);
    };
    // Near 0 or 90 deg a turned copy is the same pixels transposed: not a new view.
    if (off_axis(a, 0) < 5 || off_axis(a, 90) < 5) continue;
    bool seen = false;
    for (double t : turned) seen = seen || off_axis(a, t) < 10;
    if (seen) continue;
    turned.push_back(a);
    View v = rotated_view(views_.front(), a,
                          "turned" + std::to_string(static_cast<int>(std::lround(a))));
    v.aligned = true;
    views_.push_back(std::move(v));
  }
}

void ReadPass::decode_cut_views() {
  const auto t2 = Clock::now();
  decode_from(0);
  decode_ms_ = ms_since(t2);
}

// Nothing valid from the crops of a large frame: fall back to the whole frame.
void ReadPass::fall_back_to_whole_frame() {
  bool any_valid = false;
  for (const Observation& o : obs_) any_valid = any_valid || o.read.check_ok;
  if (any_valid || views_.front().name == "full") return;
  const auto tf = Clock::now();
  zbar_.now = &zbar_.fallback;
  views_.push_back(whole_view(gray_));
  decode_from(views_.size() - 1);
  fallback_ms_ = ms_since(tf);
}

void ReadPass::deblur(const std::vector<size_t>& which) {
  if (deblurred_.empty())
    deblurred_ =
        small_deblur_ ? deconvolve_gaussian(gray_, kDeblurSigma, kDeblurIterations) : gray_.clone();
  if (small_deblur_) return;
  deblurred_region_.resize(found_.size(), false);
  for (size_t i : which)
    if (!deblurred_region_[i])
      deblur_region(gray_, found_[i], deblurred_), deblurred_region_[i] = true;
}

// What views through `f` are cut from: for kDeblur, the photo deconvolved around every region.
const cv::Mat& ReadPass::source(Filter f) {
  if (f != Filter::kDeblur) return gray_;
  std::vector<size_t> all(found_.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  deblur(all);
  return deblurred_;
}

void ReadPass::confirm_lone_reads() {
  const auto t3 = Clock::now();
  zbar_.now = &zbar_.confirm;
  confirm_round(0);
  confirm_ms_ = ms_since(t3);
}

// Confirmation round: a read seen in one view only is re-read from a crop
// cut around what the decoder itself reported. Only reads from views at or
// after `from_view` ask (the second round serves the enhanced views).
void ReadPass::confirm_round(size_t from_view) {
  const std::vector<Judged> judged = judge_now();
  const size_t before = views_.size();
  bool padded = false;
  for (const Judged& j : judged) cut_rereads(j, from_view, padded);
  if (views_.size() > before) decode_from(before);
}

// The confirmation round's views for `j`, if it asks for any. `padded`: the
// whole frame with a quiet zone is already among them.
void ReadPass::cut_rereads(const Judged& j, size_t from_view, bool& padded) {
  // An add-on seen by one source only also asks for a second look.
  int addon_reads = 0;
  for (int i : j.observations) addon_reads += !obs_[i].read.addon.empty();
  const bool unconfirmed = j.verdict == CHECKOUT_READ_UNCONFIRMED && !j.in_catalogue;
  if (!unconfirmed && !(j.verdict == CHECKOUT_READ_ACCEPTED && addon_reads == 1)) return;
  int pick = j.observations.front();
  for (int i : j.observations)
    if (!obs_[i].read.addon.empty()) pick = i;
  const Observation& o = obs_[pick];
  // Reads from before `from_view` had their re-crops; a lone one among
  // them still gets the filtered re-reads of the enhancement round.
  const bool earlier = static_cast<size_t>(o.view) < from_view;
  const bool reread_filtered = unconfirmed && from_view > 0;
  if (earlier && !reread_filtered) return;
  const View src = views_[o.view];  // a copy: views_ grows below
  // A lone read is also re-read through the other filters: an
  // independent look at the same pixels.
  if (reread_filtered)
    for (Filter f : {Filter::kNone, Filter::kUnsharp, Filter::kLocalContrast, Filter::kDeblur})
      if (f != src.filter) {
        const View other = crop_view(source(f), box_of_read(o, src, found_), 0.35, 900,
                                     "reread" + std::to_string(views_.size()));
        views_.push_back(filtered(other, f));
      }
  if (earlier) return;
  // A read of the whole frame is also retried on the frame with a quiet
  // zone added (renders cut tight to the symbol trip the decoders).
  if (unconfirmed && src.name == "full" && !padded) {
    padded = true;
    views_.push_back(padded_view(src));
  }
  // Wider margins when the add-on (right of the main symbol) must be inside.
  View re = crop_view(source(src.filter), box_of_read(o, src, found_), addon_reads ? 0.6 : 0.35,
                      src.fine ? 900 : 400, "recrop" + std::to_string(views_.size()));
  views_.push_back(filtered(re, src.filter));
  // A read from a region crop is also retried on that region cut wider and
  // sampled finer: other pixels, same symbol.
  if (unconfirmed && src.candidate >= 0 && from_view == 0)
    views_.push_back(crop_view(gray_, found_[src.candidate].box, 0.4, 900,
                               "wide" + std::to_string(src.candidate)));
}

// Nothing accepted yet: small, blurred or badly lit symbols. Try finer
// sampling, each through every filter, of the whole frame (small frames)
// and of the regions. Costs only on misses.
void ReadPass::enhance_if_nothing_accepted() {
  const auto t4 = Clock::now();
  bool accepted = false;
  for (const Judged& j : judge_now()) accepted = accepted || j.verdict == CHECKOUT_READ_ACCEPTED;
  if (!accepted) {
    zbar_.now = &zbar_.enhance;
    const size_t first_enhanced = views_.size();
    add_inner_regions();
    cut_enhanced_views(regions_with_bars());
    if (views_.size() > first_enhanced) decode_from(first_enhanced);
    confirm_round(first_enhanced);
  }
  enhance_ms_ = ms_since(t4);
}

// A small symbol can be merged with text or edges around it into one
// large region: look again inside each region, and take the strongest
// part that stands out as a region of its own.
void ReadPass::add_inner_regions() {
  const size_t parents = found_.size();
  for (size_t i = 0; i < parents; ++i) {
    const std::vector<Candidate> inner = localise_within(gray_, found_[i]);
    if (!inner.empty()) found_.push_back(inner.front());
  }
}

// Only regions with bar edges are worth the finer, filtered looks: the
// localiser also finds one or two coherent object edges (a gripper
// finger, a box side) on views where no label faces the camera, and
// their filtered views cost most of a miss (README "Bar-edge gate").
std::vector<size_t> ReadPass::regions_with_bars() {
  std::vector<size_t> barred;
  for (size_t i = 0; i < found_.size(); ++i) {
    region_edges_.push_back(count_bar_edges(gray_, found_[i].box));
    if (region_edges_.back() >= config_.enhance_min_bar_edges) barred.push_back(i);
  }
  enhance_skipped_ = static_cast<int>(found_.size() - barred.size());
  return barred;
}

// The enhancement round's views: the frame at 2x (small frames) and the
// `barred` regions sampled finer, each through every filter.
void ReadPass::cut_enhanced_views(const std::vector<size_t>& barred) {
  const bool up2 = small_deblur_;
  if (up2 || !barred.empty()) deblur(barred);
  auto fine_source = [&](Filter f) -> const cv::Mat& {
    return f == Filter::kDeblur ? deblurred_ : gray_;
  };
  for (Filter f : {Filter::kNone, Filter::kUnsharp, Filter::kLocalContrast, Filter::kDeblur}) {
    if (up2) views_.push_back(filtered(doubled_view(full_view(fine_source(f))), f));
    for (size_t i : barred) {
      View fine = crop_view(fine_source(f), found_[i].box, 0.25, 1200, "fine" + std::to_string(i));
      fine.fine = true;
      fine.candidate = static_cast<int>(i);
      views_.push_back(filtered(fine, f));
    }
  }
}

// What was judged, accepted first, each outlined in the frame.
std::vector<Symbol> ReadPass::symbols() {
  std::vector<Symbol> symbols;
  for (Judged& j : judge_now()) {
    Symbol s;
    std::vector<Point> pts;
    for (int i : j.observations) {
      pts.insert(pts.end(), obs_[i].corners.begin(), obs_[i].corners.end());
      s.sources.push_back(std::string(decoder_name(obs_[i].decoder)) + "@" +
                          views_[obs_[i].view].name);
    }
    // Width along the scan direction of a view that had the bars upright.
    int along = obs_[j.observations.front()].view;
    for (int i : j.observations)
      if (views_[obs_[i].view].aligned) {
        along = obs_[i].view;
        break;
      }
    s.region = box_along_scan(pts, views_[along]);
    s.corners = corners_of(s.region);
    s.judged = std::move(j);
    symbols.push_back(std::move(s));
  }
  std::stable_sort(symbols.begin(), symbols.end(), [](const Symbol& a, const Symbol& b) {
    return a.judged.verdict < b.judged.verdict;
  });
  return symbols;
}

// The `last_report` JSON: counts, zbar's work and the time of each phase.
std::string ReadPass::report(const CrashCounts& lifetime, double total_ms) const {
  nlohmann::json rep = {
      {"mode", config_.mode == Mode::kFast ? "fast" : "sweep"},
      {"threads", config_.threads},
      {"views", views_.size()},
      {"decodes", 2 * views_.size()},
      {"candidates", candidates_},
      {"enhance_regions_skipped", enhance_skipped_},
      {"enhance_region_edges", region_edges_},
      {"zbar_mpx",
       {{"decode", zbar_.decode},
        {"fallback", zbar_.fallback},
        {"confirm", zbar_.confirm},
        {"enhance", zbar_.enhance}}},
      {"timing_ms",
       {{"localise", localise_ms_},
        {"decode", decode_ms_},
        {"fallback", fallback_ms_},
        {"confirm", confirm_ms_},
        {"enhance", enhance_ms_},
        {"total", total_ms}}},
      {"crashes_contained", crashes_.crashes},
      {"timeouts", crashes_.timeouts},
      {"worker_restarts", crashes_.restarts},
      {"crash_details", crashes_.details},
      {"lifetime",
       {{"crashes_contained", lifetime.crashes},
        {"timeouts", lifetime.timeouts},
        {"worker_restarts", lifetime.restarts}}},
  };
  return rep.dump();
}

}  // namespace

Reader::Reader(ReaderConfig config)
    : config_([&] {
        if (config.worker_path.empty()) config.worker_path = default_worker_path();
        if (config.worker_path.empty())
          throw std::runtime_error(
              "barcode_retail: checkout-barcode-worker not found beside the plugin; set "
              "\"worker_path\"");
        return config;
      }()),
      pool_(config_.worker_path, config_.threads, config_.timeout_ms) {}

ReadResult Reader::read(const cv::Mat& gray) {
  if (gray.empty() || gray.type() != CV_8UC1)
    throw std::invalid_argument("barcode_retail: image must be non-empty 8-bit grey");
  const auto t0 = Clock::now();
  ReadResult result;
  ReadPass pass(gray, config_, pool_, result.crashes);
  if (config_.mode == Mode::kSweep) {
    pass.decode_rotations();
  } else {
    pass.localise_and_cut();
    pass.decode_cut_views();
    pass.fall_back_to_whole_frame();
    pass.confirm_lone_reads();
    pass.enhance_if_nothing_accepted();
  }
  result.symbols = pass.symbols();
  lifetime_.crashes += result.crashes.crashes;
  lifetime_.timeouts += result.crashes.timeouts;
  lifetime_.restarts += result.crashes.restarts;
  result.total_ms = ms_since(t0);
  result.report_json = pass.report(lifetime_, result.total_ms);
  return result;
}

}  // namespace checkout::barcode_retail
