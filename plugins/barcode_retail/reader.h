#ifndef CHECKOUT_BARCODE_RETAIL_READER_H_
#define CHECKOUT_BARCODE_RETAIL_READER_H_

#include <opencv2/core.hpp>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "acceptance.h"
#include "worker_pool.h"

namespace checkout::barcode_retail {

/// How views of an image are chosen.
enum class Mode {
  kFast,   ///< localised, aligned crops (+ the full frame when small), re-crops to confirm
  kSweep,  ///< the paper's baseline: full frame at 0, 45, ..., 315 deg
};

/// The rows of an upright view that zbar scans (README "zbar's scan lines").
enum class ZbarRows {
  kPhoto,  ///< one per row of the photo: every n-th where the view is n times finer
  kEvery,  ///< every row of the view
};

/// Reader settings (the plugin's config JSON maps onto this).
struct ReaderConfig {
  Mode mode = Mode::kFast;
  int threads = 2;                  ///< worker processes decoding in parallel
  std::set<std::string> catalogue;  ///< known GTIN-14s: one read of these suffices
  std::string worker_path;          ///< "" = default_worker_path()
  int timeout_ms = 5000;            ///< per decode request
  /// Plain ITF lengths (digits) accepted; ITF-14 (check digit) is not affected.
  std::set<size_t> itf_lengths = kDefaultItfLengths;
  ZbarRows zbar_rows = ZbarRows::kPhoto;
  /// Fewest bar edges (count_bar_edges) for a region to enter the enhancement
  /// round: just under the shortest whole symbol's (UPC-E, 34), so a region no
  /// scan line crosses a whole symbol in is not enhanced (README "Bar-edge gate";
  /// 12 until session 9).
  int enhance_min_bar_edges = 30;
};

/// Parses the plugin config JSON: {"mode": "fast"|"sweep", "threads": 1..16,
/// "catalogue": ["GTIN", ...] (8-14 digits, check digit verified),
/// "worker_path": "...", "timeout_ms": N, "itf_lengths": [even digit counts 2..30],
/// "zbar_rows": "photo"|"every"}.
/// @throws std::invalid_argument naming the bad key.
ReaderConfig parse_config(const std::string& json);

/// A symbol found in an image.
struct Symbol {
  Judged judged;
  std::array<Point, 4> corners{};    ///< clockwise from top-left, image pixels
  cv::RotatedRect region;            ///< the same outline as a rotated box
  std::vector<std::string> sources;  ///< "zxing@crop0", ...
};

/// One read() call's outcome.
struct ReadResult {
  std::vector<Symbol> symbols;  ///< accepted first, then the rest
  std::string report_json;      ///< timings, counts, contained crashes
  CrashCounts crashes;
  double total_ms = 0;
};

/// Reads retail barcodes from grey images using ZXing and zbar in worker
/// processes. Not thread-safe: one read() at a time per instance.
class Reader {
 public:
  /// @throws std::runtime_error if no worker can be started.
  explicit Reader(ReaderConfig config);

  /// Reads every symbol in `gray`.
  /// @pre gray is CV_8UC1, non-empty.
  /// @throws std::invalid_argument on an empty or wrongly typed image.
  ReadResult read(const cv::Mat& gray);

  const ReaderConfig& config() const { return config_; }

 private:
  ReaderConfig config_;
  WorkerPool pool_;
  CrashCounts lifetime_;
};

}  // namespace checkout::barcode_retail

#endif  // CHECKOUT_BARCODE_RETAIL_READER_H_
