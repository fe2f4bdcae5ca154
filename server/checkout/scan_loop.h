// Reading a colour view while the wrist moves on to the next one. A robot's
// wrist turns while the last picture is decoded; on a two-core machine the
// simulator's present and the barcode reader then cost the longer of the two per
// view instead of their sum.
#ifndef CHECKOUT_SERVER_CHECKOUT_SCAN_LOOP_H_
#define CHECKOUT_SERVER_CHECKOUT_SCAN_LOOP_H_

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "checkout/scan_evidence.h"
#include "plugin_host/plugin_interfaces.h"

namespace checkout::runner {

/// A colour image that owns its pixels: the driver's buffer dies with its next call.
class OwnedImage {
 public:
  OwnedImage() = default;
  /// Copies `image`'s rows (stride dropped: rows packed).
  /// @throws std::invalid_argument when its format is not GRAY8 or RGB8, or data is NULL
  ///   for a non-empty image.
  explicit OwnedImage(const checkout_color_image& image);
  OwnedImage(OwnedImage&& o) noexcept { *this = std::move(o); }
  OwnedImage& operator=(OwnedImage&& o) noexcept;
  OwnedImage(const OwnedImage&) = delete;
  OwnedImage& operator=(const OwnedImage&) = delete;
  /// The copy as the SDK's image; valid while this object lives.
  const checkout_color_image& image() const { return view_; }

 private:
  std::vector<uint8_t> pixels_;
  checkout_color_image view_{};
};

/// Where a view was taken: its number in the scan and the wrist's pose.
struct ViewPlace {
  int view = 0;
  int wrist_deg = 0;
  int32_t presentation = CHECKOUT_PRESENT_UPRIGHT;  ///< a checkout_presentation
};

/// One read at a time on a thread of its own, so that the caller's thread can move
/// the robot meanwhile. The reader plugin is used only from that thread while a read
/// is in flight, and only after wait() from the caller's; the destructor waits for a
/// read in flight (nothing outlives the scan that started it).
class ReadAhead {
 public:
  explicit ReadAhead(host::BarcodeReaderInterface& reader);
  ~ReadAhead();
  ReadAhead(const ReadAhead&) = delete;
  ReadAhead& operator=(const ReadAhead&) = delete;

  /// Copies `image` and starts reading the copy.
  /// @pre nothing is in flight (pending() is false).
  void start(const checkout_color_image& image, const ViewPlace& place);
  bool pending() const { return pending_; }

  /// A finished read: the view's copy (for crops and pictures), what the reader
  /// returned and its last_report().
  struct Done {
    ViewPlace place;
    OwnedImage image;
    std::vector<checkout_barcode> reads;
    std::string report;
  };
  /// Waits for the read in flight.
  /// @pre pending() is true.
  /// @throws whatever the reader threw (host::PluginError), after which nothing is pending.
  Done wait();

 private:
  void loop();

  host::BarcodeReaderInterface& reader_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool pending_ = false;  // caller's side: a job was started and not yet waited for
  bool has_job_ = false, finished_ = false, quit_ = false;
  Done job_;
  std::exception_ptr error_;
  std::thread thread_;  // last: started after everything it uses
};

/// A read worth charging: the read, its crop as PNG, and where it was seen.
struct Found {
  checkout_barcode read;
  std::string crop_png;
  nlohmann::json view;
};

/// What one item's scan has seen so far: the evidence across views
/// (scan_evidence.h), the candidates to charge and the pictures of the views.
class ScanRecord {
 public:
  /// `unread_view_scale` > 0: keep every view as a PNG at that scale (artifacts).
  ScanRecord(std::function<bool(const std::string&)> in_catalogue, double unread_view_scale)
      : evidence_(std::move(in_catalogue)), scale_(unread_view_scale) {}
  /// Adds a read view, in the order of the views; sets decided() when the evidence
  /// decides (charge or needs_attention). @returns the payload of its scan.view event.
  nlohmann::json add(const ReadAhead::Done& view);
  const std::optional<ScanDecision>& decided() const { return decided_; }
  /// When the views run out undecided: the evidence's last word (ScanEvidence::finish).
  const ScanDecision& finish();
  int views_read() const { return read_; }
  /// The candidate of the decision. @pre decided() charges.
  const Found& charged() const;
  const std::vector<std::pair<int, std::string>>& view_pngs() const { return views_; }
  /// Where the one sighting of a GTIN no other view confirmed was taken
  /// (ScanEvidence::lone_sighting), if that is what the views have seen.
  std::optional<ViewPlace> lone_sighting() const;
  /// From now on the views are beside an earlier one (confirming it): a read
  /// counts only when both decoders accepted it (confirmations >= 2). A look a
  /// few degrees from a misread may misread the same way; two decoders agreeing
  /// do not share one decoder's mistake.
  void begin_confirming() { confirming_ = true; }
  bool confirming() const { return confirming_; }

 private:
  ScanEvidence evidence_;
  double scale_;
  std::map<std::pair<int, std::string>, Found> candidates_;  // (view, gtin14) -> what to record
  std::vector<std::pair<int, std::string>> views_;           // (view, PNG)
  std::optional<ScanDecision> decided_;
  std::vector<ViewPlace> places_;  // by frame, in the order added
  bool confirming_ = false;
  int read_ = 0;
};

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_SCAN_LOOP_H_
