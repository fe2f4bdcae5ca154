#include "reader.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "databar_limited.h"
#include "enhance.h"
#include "gtin.h"
#include "localise.h"
#include "partial.h"
#include "worker_protocol.h"

namespace checkout::barcode_retail {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Decoders need a few parallel scan lines; thinner inputs are scan-line strips.
constexpr int kMinRows = 32;
// Frames above this are only decoded through localised crops in fast mode:
// a full 2 MP decode costs 25-60 ms per decoder.
constexpr double kFullFrameMaxPixels = 1.0e6;

struct View {
  cv::Mat image;
  cv::Matx23d to_image;  // view pixels -> original pixels
  std::string name;
  bool aligned = false;           // turned so the bars stand upright
  int candidate = -1;             // localiser region it was cut from, or -1
  Filter filter = Filter::kNone;  // enhancement filter applied after sampling
  bool fine = false;              // sampled finer than usual (enhancement round)
  // zbar decodes only this part of `image` (nullopt: all of it; an empty
  // rectangle: none of it). See whole_view().
  std::optional<cv::Rect> zbar_part;
};

// How many rows apart zbar's scan lines are in `v`. An upright view sampled n
// times finer than the photo across the scan has n rows per photo row, all
// interpolations between the same two photo rows: with kPhoto zbar scans one of
// them (README "zbar's scan lines"). A view not turned upright is also scanned
// along its columns, whose spacing this would change: every row.
int zbar_line_step(const View& v, ZbarRows rows) {
  if (rows == ZbarRows::kEvery || !v.aligned) return 1;
  const double photo_per_row = std::hypot(v.to_image(0, 1), v.to_image(1, 1));
  const int n = static_cast<int>(std::floor(1.0 / std::max(photo_per_row, 1e-6) + 1e-6));
  // Leave zbar at least kMinRows scan lines.
  return std::clamp(n, 1, std::clamp(v.image.rows / kMinRows, 1, static_cast<int>(kMaxDensity)));
}

// `m` followed by the axis scaling `f` of a full view (which has no rotation):
// rotated pixels -> stretched full view -> original.
cv::Matx23d then_scale(const cv::Matx23d& m, const cv::Matx23d& f) {
  return cv::Matx23d(f(0, 0) * m(0, 0), f(0, 0) * m(0, 1), f(0, 0) * m(0, 2) + f(0, 2),
                     f(1, 1) * m(1, 0), f(1, 1) * m(1, 1), f(1, 1) * m(1, 2) + f(1, 2));
}

Point map_point(const cv::Matx23d& m, Point p) {
  return {static_cast<float>(m(0, 0) * p.u + m(0, 1) * p.v + m(0, 2)),
          static_cast<float>(m(1, 0) * p.u + m(1, 1) * p.v + m(1, 2))};
}

// The image itself, stretched across its thin side if it is a strip.
View full_view(const cv::Mat& gray) {
  View v;
  v.image = gray;
  v.to_image = cv::Matx23d(1, 0, 0, 0, 1, 0);
  v.name = "full";
  const double sy = gray.rows < kMinRows ? static_cast<double>(kMinRows) / gray.rows : 1.0;
  const double sx = gray.cols < kMinRows ? static_cast<double>(kMinRows) / gray.cols : 1.0;
  if (sx > 1 || sy > 1) {
    cv::resize(gray, v.image, cv::Size(), sx, sy, cv::INTER_LINEAR);
    v.to_image = cv::Matx23d(1 / sx, 0, 0, 0, 1 / sy, 0);
  }
  return v;
}

// The whole frame. In a large frame zbar scans only its textured part: a frame
// of the simulated cell is two thirds flat backdrop, and zbar's scan of every
// row and column of it was a fifth of a simulated checkout's CPU. ZXing still
// gets the whole frame (on its textured part alone it lost a read: it picks its
// scan rows by the image's height).
View whole_view(const cv::Mat& gray) {
  View v = full_view(gray);
  if (gray.total() <= kFullFrameMaxPixels) return v;
  const cv::Rect r = textured_bounds(gray);
  if (r.area() < 0.8 * static_cast<double>(gray.total())) v.zbar_part = r;
  return v;
}

// `v` through `f`, named after both. For kDeblur, `v` must have been sampled
// from the deconvolved photo.
View filtered(const View& v, Filter f) {
  if (f == Filter::kNone) return v;
  View out = v;
  // View pixels per photo pixel along the view's rows.
  const double scale = 1.0 / std::max(1e-6, std::hypot(v.to_image(0, 0), v.to_image(1, 0)));
  out.image = apply_filter(f, v.image, scale);
  out.filter = f;
  out.name = v.name + filter_name(f);
  return out;
}

// Deconvolves `gray` around `c` into `out` (the photo deconvolved where
// enhanced views are cut from it; deconvolution is the expensive filter, and at
// photo resolution its kernel is a few pixels wide). Overlaps are taken from
// `gray` again, so the order of regions does not matter.
void deblur_region(const cv::Mat& gray, const Candidate& c, cv::Mat& out) {
  cv::RotatedRect grown = c.box;
  grown.size.width *= 1.8f, grown.size.height = grown.size.height * 1.8f + 16;
  const cv::Rect roi = grown.boundingRect() & cv::Rect(0, 0, gray.cols, gray.rows);
  if (roi.area() > 0)
    deconvolve_gaussian(gray(roi), kDeblurSigma, kDeblurIterations).copyTo(out(roi));
}

View padded_view(const View& full) {
  const int pad = std::max(16, std::max(full.image.cols, full.image.rows) / 10);
  View v;
  cv::copyMakeBorder(full.image, v.image, pad, pad, pad, pad, cv::BORDER_CONSTANT,
                     cv::Scalar(cv::mean(full.image.row(0))[0]));
  const cv::Matx23d& f = full.to_image;
  v.to_image =
      cv::Matx23d(f(0, 0), 0, f(0, 2) - f(0, 0) * pad, 0, f(1, 1), f(1, 2) - f(1, 1) * pad);
  v.name = "padded";
  return v;
}

View crop_view(const cv::Mat& gray, const cv::RotatedRect& box, double margin, double target_len,
               std::string name) {
  View v;
  v.image = aligned_crop(gray, box, margin, kMinRows, target_len, v.to_image);
  v.name = std::move(name);
  v.aligned = true;
  return v;
}

// A box around what a decoder claimed, in original pixels, oriented along the
// scan direction of the view it was read in.
cv::RotatedRect box_along(const std::vector<Point>& pts, double t) {
  const double ct = std::cos(t), st = std::sin(t);
  double a0 = 1e18, a1 = -1e18, b0 = 1e18, b1 = -1e18, cu = 0, cv_ = 0;
  for (const Point& p : pts) cu += p.u / pts.size(), cv_ += p.v / pts.size();
  for (const Point& p : pts) {
    const double a = (p.u - cu) * ct + (p.v - cv_) * st, b = -(p.u - cu) * st + (p.v - cv_) * ct;
    a0 = std::min(a0, a), a1 = std::max(a1, a), b0 = std::min(b0, b), b1 = std::max(b1, b);
  }
  const double len = std::max(a1 - a0, 16.0);
  const double across = std::max(b1 - b0, 0.3 * len);
  return cv::RotatedRect(
      cv::Point2f(static_cast<float>(cu + 0.5 * (a0 + a1) * ct - 0.5 * (b0 + b1) * st),
                  static_cast<float>(cv_ + 0.5 * (a0 + a1) * st + 0.5 * (b0 + b1) * ct)),
      cv::Size2f(static_cast<float>(len), static_cast<float>(across)),
      static_cast<float>(t * 180 / CV_PI));
}

cv::RotatedRect box_along_scan(const std::vector<Point>& pts, const View& v) {
  return box_along(pts, std::atan2(v.to_image(1, 0), v.to_image(0, 0)));
}

// The box to re-read `o` from. A view that was not turned upright scans its rows
// whatever the bars' angle, so there the direction comes from the localiser
// region the read lies in, if any.
cv::RotatedRect box_of_read(const Observation& o, const View& v,
                            const std::vector<Candidate>& found) {
  const std::vector<Point> pts(o.corners.begin(), o.corners.end());
  if (!v.aligned) {
    cv::Point2f centre(0, 0);
    for (const Point& p : pts) centre += cv::Point2f(p.u / 4, p.v / 4);
    for (const Candidate& c : found) {
      cv::Point2f q[4];
      c.box.points(q);
      if (cv::pointPolygonTest(std::vector<cv::Point2f>(q, q + 4), centre, false) >= 0)
        return box_along(pts, c.box.angle * CV_PI / 180.0);
    }
  }
  return box_along_scan(pts, v);
}

// Normalises one job's reads; zbar reports an add-on as its own symbol, so it
// is joined to the EAN/UPC read of the same job.
void collect(const RawReads& raws, const View& view, int view_index,
             std::vector<Observation>& out) {
  std::string addon;
  for (const RawRead& r : raws)
    if (is_addon_read(r)) addon = r.text;
  for (const RawRead& r : raws) {
    auto n = normalise(r);
    if (!n) continue;
    if (!addon.empty() && n->addon.empty()) attach_addon(*n, addon);
    Observation o;
    o.read = std::move(*n);
    o.decoder = r.decoder;
    o.view = view_index;
    o.deconvolved = view.filter == Filter::kDeblur;
    for (int i = 0; i < 4; ++i) o.corners[i] = map_point(view.to_image, r.corners[i]);
    out.push_back(std::move(o));
  }
}

// zbar's scan lines in megapixels (lines x their length) per stage of read().
struct ZbarWork {
  double decode = 0, fallback = 0, confirm = 0, enhance = 0;
  double* now = &decode;  // the stage running
};

void decode_views(WorkerPool& pool, const std::vector<View>& views, size_t first,
                  std::vector<Observation>& obs, CrashCounts& counts, ZbarWork& work,
                  ZbarRows rows) {
  std::vector<DecodeJob> jobs;
  std::vector<size_t> job_view;
  std::vector<cv::Rect> job_part;  // the part of the view decoded
  for (size_t i = first; i < views.size(); ++i)
    for (Decoder d : {Decoder::kZxing, Decoder::kZbar}) {
      const View& v = views[i];
      cv::Rect part(0, 0, v.image.cols, v.image.rows);
      if (d == Decoder::kZbar && v.zbar_part) part = *v.zbar_part;
      if (part.empty()) continue;
      const cv::Mat m = v.image(part);
      const int density = d == Decoder::kZbar ? zbar_line_step(v, rows) : 1;
      jobs.push_back({GrayView{m.data, m.cols, m.rows, static_cast<int>(m.step)},
                      d,
                      v.aligned,
                      {},
                      DecodeOutcome::kOk,
                      density});
      if (d == Decoder::kZbar)
        *work.now += (static_cast<double>(m.rows / density) * m.cols +
                      (v.aligned ? 0.0 : static_cast<double>(m.cols / density) * m.rows)) /
                     1e6;
      job_view.push_back(i);
      job_part.push_back(part);
    }
  pool.run(jobs, counts);
  for (size_t j = 0; j < jobs.size(); ++j) {
    View v = views[job_view[j]];
    // Part pixels -> view pixels -> original pixels.
    const cv::Matx23d& t = v.to_image;
    const cv::Point o = job_part[j].tl();
    v.to_image(0, 2) += t(0, 0) * o.x + t(0, 1) * o.y;
    v.to_image(1, 2) += t(1, 0) * o.x + t(1, 1) * o.y;
    collect(jobs[j].reads, v, static_cast<int>(job_view[j]), obs);
  }
  // Neither library reads DataBar Limited: our own decoder, on the same views.
  for (size_t i = first; i < views.size(); ++i)
    collect(read_databar_limited(views[i].image, views[i].aligned), views[i], static_cast<int>(i),
            obs);
}

// Flags the reads from `first` on whose bars continue past their decoded
// extent. The scan direction: the view's rows when it was turned upright, else
// the localiser region the read lies in, else ZXing's own outline (it runs
// along the scan), else whichever of the view's axes the outline is longer on.
void mark_partial(const cv::Mat& gray, const std::vector<View>& views,
                  const std::vector<Candidate>& found, std::vector<Observation>& obs,
                  size_t first) {
  for (size_t i = first; i < obs.size(); ++i) {
    Observation& o = obs[i];
    // Only the short symbologies: they are what a part of a longer symbol
    // decodes as (a UPC-E in a UPC-A's bars, an EAN-8 in an EAN-13's, a short
    // ITF scan). On EAN-13/UPC-A the decoders' outlines end short of the
    // guards often enough that the test rejected right reads (ean13-1/37.png,
    // 2.png at 0 deg), and a wrongly rejected right read no longer vetoes a
    // misread beside it.
    if (!is_weak_symbology(o.read.symbology)) continue;
    // zbar's outline is where its scan lines ended, often half the symbol
    // (ean13-1/37.png): only outlines that span the symbol are measured.
    if (o.decoder == Decoder::kZbar) continue;
    const int modules = symbol_modules(o.read.symbology, o.read.main_text.size());
    if (modules == 0) continue;
    const View& v = views[o.view];
    double theta = std::atan2(v.to_image(1, 0), v.to_image(0, 0));
    Point c{0, 0};
    for (const Point& p : o.corners) c.u += p.u / 4, c.v += p.v / 4;
    bool in_region = false;
    if (!v.aligned) {
      for (const Candidate& cand : found) {
        cv::Point2f q[4];
        cand.box.points(q);
        if (cv::pointPolygonTest(std::vector<cv::Point2f>(q, q + 4), cv::Point2f(c.u, c.v),
                                 false) >= 0) {
          theta = cand.box.angle * CV_PI / 180.0;
          in_region = true;
          break;
        }
      }
      if (!in_region && o.decoder == Decoder::kZxing) {
        const auto& k = o.corners;
        theta = std::atan2(k[1].v + k[2].v - k[0].v - k[3].v, k[1].u + k[2].u - k[0].u - k[3].u);
      } else if (!in_region) {
        auto extent = [&](double t) {
          double lo = 1e18, hi = -1e18;
          for (const Point& p : o.corners) {
            const double a = p.u * std::cos(t) + p.v * std::sin(t);
            lo = std::min(lo, a), hi = std::max(hi, a);
          }
          return hi - lo;
        };
        if (extent(theta + CV_PI / 2) > extent(theta)) theta += CV_PI / 2;
      }
    }
    double a0 = 1e18, a1 = -1e18;
    for (const Point& p : o.corners) {
      const double a = (p.u - c.u) * std::cos(theta) + (p.v - c.v) * std::sin(theta);
      a0 = std::min(a0, a), a1 = std::max(a1, a);
    }
    if (a1 - a0 < 8) continue;  // no extent to speak of
    const BarRun run = measure_bar_run(gray, c, theta, a0, a1, modules);
    // A plain ITF (no check digit) whose bars resume past a finger-wide gap is
    // a short scan of the symbol behind the occluder.
    o.partial = run.partial || (o.read.symbology == "ITF" && run.resumes);
  }
}

std::array<Point, 4> corners_of(const cv::RotatedRect& r) {
  cv::Point2f p[4];
  r.points(p);  // bottom-left, top-left, top-right, bottom-right
  return {Point{p[1].x, p[1].y}, Point{p[2].x, p[2].y}, Point{p[3].x, p[3].y},
          Point{p[0].x, p[0].y}};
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
  std::vector<View> views;
  std::vector<Observation> obs;
  double localise_ms = 0, decode_ms = 0, fallback_ms = 0, confirm_ms = 0, enhance_ms = 0;
  int candidates = 0, enhance_skipped = 0;
  ZbarWork zbar;
  std::vector<int> region_edges;  // count_bar_edges of each region at the enhancement round
  std::vector<Candidate> found;
  // Reads are checked for being partial before each judgement.
  size_t marked = 0;
  auto judge_now = [&] {
    mark_partial(gray, views, found, obs, marked);
    marked = obs.size();
    return judge(obs, config_.catalogue,
                 config_.mode == Mode::kFast ? OneDecoder::kAny : OneDecoder::kZxingOnly,
                 config_.itf_lengths);
  };

  if (config_.mode == Mode::kSweep) {
    views.push_back(full_view(gray));
    for (int k = 1; k < 8; ++k) {
      View v;
      v.image = rotate_expand(views[0].image, 45.0 * k, v.to_image);
      v.to_image = then_scale(v.to_image, views[0].to_image);
      v.name = "rot" + std::to_string(45 * k);
      views.push_back(std::move(v));
    }
    const auto t1 = Clock::now();
    decode_views(pool_, views, 0, obs, result.crashes, zbar, config_.zbar_rows);
    decode_ms = ms_since(t1);
    found = localise_barcodes(gray);  // only for the scan directions of the partial-symbol test
  } else {
    const auto t1 = Clock::now();
    found = localise_barcodes(gray);
    candidates = static_cast<int>(found.size());
    const bool small_frame = gray.total() <= kFullFrameMaxPixels;
    if (small_frame || found.empty()) views.push_back(whole_view(gray));
    // A small frame is also decoded whole, turned so the strongest regions'
    // bars stand upright: context and quiet zones survive, one interpolation.
    std::vector<double> turned;
    for (size_t i = 0; small_frame && i < found.size() && i < 2; ++i) {
      const double a = found[i].box.angle;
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
      View v;
      v.image = rotate_expand(views.front().image, a, v.to_image);
      v.to_image = then_scale(v.to_image, views.front().to_image);
      v.name = "turned" + std::to_string(static_cast<int>(std::lround(a)));
      v.aligned = true;
      views.push_back(std::move(v));
    }
    for (size_t i = 0; i < found.size(); ++i) {
      views.push_back(crop_view(gray, found[i].box, 0.25, 640, "crop" + std::to_string(i)));
      views.back().candidate = static_cast<int>(i);
    }
    localise_ms = ms_since(t1);
    const auto t2 = Clock::now();
    decode_views(pool_, views, 0, obs, result.crashes, zbar, config_.zbar_rows);
    decode_ms = ms_since(t2);

    // Nothing valid from the crops of a large frame: fall back to the whole frame.
    bool any_valid = false;
    for (const Observation& o : obs) any_valid = any_valid || o.read.check_ok;
    if (!any_valid && views.front().name != "full") {
      const auto tf = Clock::now();
      zbar.now = &zbar.fallback;
      views.push_back(whole_view(gray));
      decode_views(pool_, views, views.size() - 1, obs, result.crashes, zbar, config_.zbar_rows);
      fallback_ms = ms_since(tf);
    }

    // Enhanced views of kDeblur are cut from the deconvolved photo (made on
    // entry to the enhancement round), all others from the photo itself.
    // The deconvolved photo: all of a small frame, the surroundings of the
    // regions asked for so far in a large one (the enhancement round asks for
    // those past the bar-edge gate, a lone read's deblur re-read for all).
    const bool small_deblur = gray.total() <= kFullFrameMaxPixels / 2;
    cv::Mat deblurred;
    std::vector<bool> deblurred_region;
    auto deblur = [&](const std::vector<size_t>& which) {
      if (deblurred.empty())
        deblurred = small_deblur ? deconvolve_gaussian(gray, kDeblurSigma, kDeblurIterations)
                                 : gray.clone();
      if (small_deblur) return;
      deblurred_region.resize(found.size(), false);
      for (size_t i : which)
        if (!deblurred_region[i])
          deblur_region(gray, found[i], deblurred), deblurred_region[i] = true;
    };
    auto source = [&](Filter f) -> const cv::Mat& {
      if (f != Filter::kDeblur) return gray;
      std::vector<size_t> all(found.size());
      for (size_t i = 0; i < all.size(); ++i) all[i] = i;
      deblur(all);
      return deblurred;
    };

    // Confirmation round: a read seen in one view only is re-read from a crop
    // cut around what the decoder itself reported. Only reads from views at or
    // after `from_view` ask (the second round serves the enhanced views).
    auto confirm_round = [&](size_t from_view) {
      const std::vector<Judged> judged = judge_now();
      const size_t before = views.size();
      bool padded = false;
      for (const Judged& j : judged) {
        // An add-on seen by one source only also asks for a second look.
        int addon_reads = 0;
        for (int i : j.observations) addon_reads += !obs[i].read.addon.empty();
        const bool unconfirmed = j.verdict == CHECKOUT_READ_UNCONFIRMED && !j.in_catalogue;
        if (!unconfirmed && !(j.verdict == CHECKOUT_READ_ACCEPTED && addon_reads == 1)) continue;
        int pick = j.observations.front();
        for (int i : j.observations)
          if (!obs[i].read.addon.empty()) pick = i;
        const Observation& o = obs[pick];
        // Reads from before `from_view` had their re-crops; a lone one among
        // them still gets the filtered re-reads of the enhancement round.
        const bool earlier = static_cast<size_t>(o.view) < from_view;
        const bool reread_filtered = unconfirmed && from_view > 0;
        if (earlier && !reread_filtered) continue;
        const View src = views[o.view];  // a copy: views grows below
        // A lone read is also re-read through the other filters: an
        // independent look at the same pixels.
        if (reread_filtered)
          for (Filter f :
               {Filter::kNone, Filter::kUnsharp, Filter::kLocalContrast, Filter::kDeblur})
            if (f != src.filter) {
              const View other = crop_view(source(f), box_of_read(o, src, found), 0.35, 900,
                                           "reread" + std::to_string(views.size()));
              views.push_back(filtered(other, f));
            }
        if (earlier) continue;
        // A read of the whole frame is also retried on the frame with a quiet
        // zone added (renders cut tight to the symbol trip the decoders).
        if (unconfirmed && src.name == "full" && !padded) {
          padded = true;
          views.push_back(padded_view(src));
        }
        // Wider margins when the add-on (right of the main symbol) must be inside.
        View re =
            crop_view(source(src.filter), box_of_read(o, src, found), addon_reads ? 0.6 : 0.35,
                      src.fine ? 900 : 400, "recrop" + std::to_string(views.size()));
        views.push_back(filtered(re, src.filter));
        // A read from a region crop is also retried on that region cut wider and
        // sampled finer: other pixels, same symbol.
        if (unconfirmed && src.candidate >= 0 && from_view == 0)
          views.push_back(crop_view(gray, found[src.candidate].box, 0.4, 900,
                                    "wide" + std::to_string(src.candidate)));
      }
      if (views.size() > before)
        decode_views(pool_, views, before, obs, result.crashes, zbar, config_.zbar_rows);
    };
    const auto t3 = Clock::now();
    zbar.now = &zbar.confirm;
    confirm_round(0);
    confirm_ms = ms_since(t3);

    // Nothing accepted yet: small, blurred or badly lit symbols. Try finer
    // sampling, each through every filter, of the whole frame (small frames)
    // and of the regions. Costs only on misses.
    const auto t4 = Clock::now();
    bool accepted = false;
    for (const Judged& j : judge_now()) accepted = accepted || j.verdict == CHECKOUT_READ_ACCEPTED;
    if (!accepted) {
      zbar.now = &zbar.enhance;
      const size_t first_enhanced = views.size();
      // A small symbol can be merged with text or edges around it into one
      // large region: look again inside each region, and take the strongest
      // part that stands out as a region of its own.
      const size_t parents = found.size();
      for (size_t i = 0; i < parents; ++i) {
        const std::vector<Candidate> inner = localise_within(gray, found[i]);
        if (!inner.empty()) found.push_back(inner.front());
      }
      // Only regions with bar edges are worth the finer, filtered looks: the
      // localiser also finds one or two coherent object edges (a gripper
      // finger, a box side) on views where no label faces the camera, and
      // their filtered views cost most of a miss (README "Bar-edge gate").
      std::vector<size_t> barred;
      for (size_t i = 0; i < found.size(); ++i) {
        region_edges.push_back(count_bar_edges(gray, found[i].box));
        if (region_edges.back() >= config_.enhance_min_bar_edges) barred.push_back(i);
      }
      enhance_skipped = static_cast<int>(found.size() - barred.size());
      const bool up2 = small_deblur;
      if (up2 || !barred.empty()) deblur(barred);
      auto fine_source = [&](Filter f) -> const cv::Mat& {
        return f == Filter::kDeblur ? deblurred : gray;
      };
      for (Filter f : {Filter::kNone, Filter::kUnsharp, Filter::kLocalContrast, Filter::kDeblur}) {
        if (up2) {
          const View whole = full_view(fine_source(f));
          View up;
          cv::resize(whole.image, up.image, cv::Size(), 2, 2, cv::INTER_CUBIC);
          const cv::Matx23d& m = whole.to_image;
          up.to_image = cv::Matx23d(m(0, 0) / 2, 0, m(0, 2), 0, m(1, 1) / 2, m(1, 2));
          up.name = "up2";
          up.fine = true;
          views.push_back(filtered(up, f));
        }
        for (size_t i : barred) {
          View fine =
              crop_view(fine_source(f), found[i].box, 0.25, 1200, "fine" + std::to_string(i));
          fine.fine = true;
          fine.candidate = static_cast<int>(i);
          views.push_back(filtered(fine, f));
        }
      }
      if (views.size() > first_enhanced)
        decode_views(pool_, views, first_enhanced, obs, result.crashes, zbar, config_.zbar_rows);
      confirm_round(first_enhanced);
    }
    enhance_ms = ms_since(t4);
  }

  for (Judged& j : judge_now()) {
    Symbol s;
    std::vector<Point> pts;
    for (int i : j.observations) {
      pts.insert(pts.end(), obs[i].corners.begin(), obs[i].corners.end());
      s.sources.push_back(std::string(decoder_name(obs[i].decoder)) + "@" +
                          views[obs[i].view].name);
    }
    // Width along the scan direction of a view that had the bars upright.
    int along = obs[j.observations.front()].view;
    for (int i : j.observations)
      if (views[obs[i].view].aligned) {
        along = obs[i].view;
        break;
      }
    s.region = box_along_scan(pts, views[along]);
    s.corners = corners_of(s.region);
    s.judged = std::move(j);
    result.symbols.push_back(std::move(s));
  }
  std::stable_sort(
      result.symbols.begin(), result.symbols.end(),
      [](const Symbol& a, const Symbol& b) { return a.judged.verdict < b.judged.verdict; });

  lifetime_.crashes += result.crashes.crashes;
  lifetime_.timeouts += result.crashes.timeouts;
  lifetime_.restarts += result.crashes.restarts;
  result.total_ms = ms_since(t0);
  nlohmann::json rep = {
      {"mode", config_.mode == Mode::kFast ? "fast" : "sweep"},
      {"threads", config_.threads},
      {"views", views.size()},
      {"decodes", 2 * views.size()},
      {"candidates", candidates},
      {"enhance_regions_skipped", enhance_skipped},
      {"enhance_region_edges", region_edges},
      {"zbar_mpx",
       {{"decode", zbar.decode},
        {"fallback", zbar.fallback},
        {"confirm", zbar.confirm},
        {"enhance", zbar.enhance}}},
      {"timing_ms",
       {{"localise", localise_ms},
        {"decode", decode_ms},
        {"fallback", fallback_ms},
        {"confirm", confirm_ms},
        {"enhance", enhance_ms},
        {"total", result.total_ms}}},
      {"crashes_contained", result.crashes.crashes},
      {"timeouts", result.crashes.timeouts},
      {"worker_restarts", result.crashes.restarts},
      {"crash_details", result.crashes.details},
      {"lifetime",
       {{"crashes_contained", lifetime_.crashes},
        {"timeouts", lifetime_.timeouts},
        {"worker_restarts", lifetime_.restarts}}},
  };
  result.report_json = rep.dump();
  return result;
}

}  // namespace checkout::barcode_retail
