#include "reader_decode.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "databar_limited.h"
#include "normalise.h"
#include "partial.h"
#include "worker_protocol.h"

namespace checkout::barcode_retail {
namespace {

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

}  // namespace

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

}  // namespace checkout::barcode_retail
