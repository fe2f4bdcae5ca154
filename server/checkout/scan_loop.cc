#include "checkout/scan_loop.h"

#include <cassert>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "checkout/artifacts.h"

namespace checkout::runner {

namespace {

// Where a view was taken, as events and charged lines record it: "tilted" only
// for a tilted view, so that upright and flipped ones read as before ABI 1.3.
nlohmann::json view_pose(const ViewPlace& p) {
  nlohmann::json j{{"wrist_deg", p.wrist_deg},
                   {"flipped", p.presentation == CHECKOUT_PRESENT_FLIPPED}};
  if (p.presentation == CHECKOUT_PRESENT_TILTED) j["tilted"] = true;
  return j;
}

}  // namespace

OwnedImage::OwnedImage(const checkout_color_image& image) {
  if (image.format != CHECKOUT_PIXEL_GRAY8 && image.format != CHECKOUT_PIXEL_RGB8)
    throw std::invalid_argument("colour image: pixel format " + std::to_string(image.format) +
                                " is neither GRAY8 nor RGB8");
  const size_t row = static_cast<size_t>(image.width) * image.format;
  if (row > 0 && image.height > 0 && (!image.data || image.stride < row))
    throw std::invalid_argument("colour image: no data, or a stride shorter than a row");
  pixels_.resize(row * image.height);
  for (uint32_t v = 0; v < image.height && row > 0; ++v)
    std::memcpy(pixels_.data() + row * v, image.data + static_cast<size_t>(image.stride) * v, row);
  view_ = image;
  view_.stride = static_cast<uint32_t>(row);
  view_.data = pixels_.data();
}

OwnedImage& OwnedImage::operator=(OwnedImage&& o) noexcept {
  pixels_ = std::move(o.pixels_);
  view_ = o.view_;
  view_.data = pixels_.data();
  o.view_ = {};
  return *this;
}

ReadAhead::ReadAhead(host::BarcodeReaderInterface& reader)
    : reader_(reader), thread_([this] { loop(); }) {}

ReadAhead::~ReadAhead() {
  {
    std::unique_lock l(mu_);
    // A read in flight finishes first: the reader is never left mid-call.
    cv_.wait(l, [&] { return !has_job_ || finished_; });
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void ReadAhead::start(const checkout_color_image& image, const ViewPlace& place) {
  assert(!pending_ && "ReadAhead::start with a read in flight");
  if (pending_) throw std::logic_error("ReadAhead::start with a read in flight");
  OwnedImage copy(image);
  {
    std::lock_guard l(mu_);
    job_ = Done{place, std::move(copy), {}, {}};
    error_ = nullptr;
    has_job_ = true;
    finished_ = false;
  }
  pending_ = true;
  cv_.notify_all();
}

ReadAhead::Done ReadAhead::wait() {
  if (!pending_) throw std::logic_error("ReadAhead::wait with nothing in flight");
  std::unique_lock l(mu_);
  cv_.wait(l, [&] { return finished_; });
  has_job_ = finished_ = false;
  pending_ = false;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  return std::move(job_);
}

void ReadAhead::loop() {
  std::unique_lock l(mu_);
  while (true) {
    cv_.wait(l, [&] { return quit_ || (has_job_ && !finished_); });
    if (quit_) return;
    // The job is this thread's until finished_ is set: the caller only waits.
    l.unlock();
    std::exception_ptr error;
    try {
      job_.reads = reader_.read(job_.image.image());
      job_.report = reader_.last_report();
    } catch (...) {
      error = std::current_exception();
    }
    l.lock();
    error_ = error;
    finished_ = true;
    cv_.notify_all();
  }
}

std::optional<ViewPlace> ScanRecord::lone_sighting() const {
  const int f = evidence_.lone_sighting();
  if (f < 0 || f >= static_cast<int>(places_.size())) return std::nullopt;
  return places_[static_cast<size_t>(f)];
}

nlohmann::json ScanRecord::add(const ReadAhead::Done& d) {
  using nlohmann::json;
  const checkout_color_image& img = d.image.image();
  // Kept until the scan decides: the views of an unread item are pictures a
  // person looks at to see why.
  if (scale_ > 0) views_.emplace_back(d.place.view, render_view(img, scale_));
  json seen = json::array();
  std::vector<ViewRead> frame;
  for (const auto& b : d.reads) {
    seen.push_back({{"text", b.text},
                    {"symbology", b.symbology},
                    {"gtin14", b.gtin14},
                    {"verdict", b.verdict},
                    {"confirmations", b.confirmations}});
    if (!confirming_ || (b.verdict == CHECKOUT_READ_ACCEPTED && b.confirmations >= 2))
      frame.push_back({b.gtin14, b.symbology, b.verdict, b.confirmations});
    const auto key = std::make_pair(d.place.view, std::string(b.gtin14));
    if (!key.second.empty() &&
        (b.verdict == CHECKOUT_READ_ACCEPTED || b.verdict == CHECKOUT_READ_UNCONFIRMED) &&
        !candidates_.count(key))
      candidates_.emplace(key,
                          Found{b,
                                render_barcode_crop(img, b),
                                view_pose(d.place)});
  }
  places_.push_back(d.place);
  const ScanDecision dec = evidence_.add_view(frame);
  if (dec.action == ScanAction::kCharge || dec.action == ScanAction::kNeedsAttention)
    decided_ = dec;
  ++read_;
  json e = view_pose(d.place);
  e["view"] = d.place.view;
  if (confirming_) e["confirming"] = true;
  e["reads"] = seen;
  e["report"] = json::parse(d.report, nullptr, false);
  return e;
}

const ScanDecision& ScanRecord::finish() {
  if (!decided_) decided_ = evidence_.finish();
  return *decided_;
}

const Found& ScanRecord::charged() const {
  if (!decided_ || decided_->action != ScanAction::kCharge)
    throw std::logic_error("ScanRecord::charged: the scan did not decide to charge");
  return candidates_.at({decided_->view, decided_->gtin14});
}

}  // namespace checkout::runner
