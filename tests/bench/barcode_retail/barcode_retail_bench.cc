// One 1600x1200 frame with one barcode at 30 deg: a DEV photo pasted, rotated,
// onto a textured 2 MP canvas. Fast mode (localised crops) vs the paper's sweep
// (full frame at 8 rotations), 1 and 2 worker processes. Wall time (the work
// runs in worker processes, so CPU time of this process means nothing).
// BM_ReadNoBarcode is the same canvas without the photo: the fast mode's worst
// case, every round (fallback, confirmation, enhancement) runs and finds nothing.
#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>

#include "reader.h"

namespace checkout::barcode_retail {
namespace {

constexpr const char* kPhoto = CHECKOUT_SOURCE_DIR "/../shared/data/barcodes/ean13-1/1.png";
constexpr const char* kExpected = "8413000065504";

cv::Mat make_canvas() {
  cv::Mat canvas(1200, 1600, CV_8UC1);
  cv::RNG rng(4);
  rng.fill(canvas, cv::RNG::NORMAL, 140, 25);
  cv::GaussianBlur(canvas, canvas, {0, 0}, 3);  // a cloth-like background, not flat
  return canvas;
}

cv::Mat make_frame() {
  const cv::Mat photo = cv::imread(kPhoto, cv::IMREAD_GRAYSCALE);
  if (photo.empty()) return {};
  cv::Mat canvas = make_canvas();
  const cv::Point2f at(850, 560);
  cv::Mat r = cv::getRotationMatrix2D({photo.cols / 2.0f, photo.rows / 2.0f}, 30.0, 1.0);
  r.at<double>(0, 2) += at.x - photo.cols / 2.0;
  r.at<double>(1, 2) += at.y - photo.rows / 2.0;
  cv::Mat mask(photo.size(), CV_8UC1, cv::Scalar(255)), warped, warped_mask;
  cv::warpAffine(photo, warped, r, canvas.size());
  cv::warpAffine(mask, warped_mask, r, canvas.size());
  warped.copyTo(canvas, warped_mask);
  return canvas;
}

Reader make_reader(Mode mode, int threads) {
  ReaderConfig cfg;
  cfg.mode = mode;
  cfg.threads = threads;
  cfg.worker_path = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-barcode-worker";
  return Reader(cfg);
}

// Reads `frame` once per iteration; returns accepted reads per frame (of `expected`
// text only, when given).
double accepted_per_frame(benchmark::State& state, Reader& reader, const cv::Mat& frame,
                          const char* expected) {
  int accepted = 0, runs = 0;
  for (auto _ : state) {
    const ReadResult r = reader.read(frame);
    ++runs;
    for (const Symbol& s : r.symbols)
      accepted += s.judged.verdict == CHECKOUT_READ_ACCEPTED && (!expected || s.judged.read.text == expected);
  }
  return runs ? static_cast<double>(accepted) / runs : 0;
}

void BM_Read(benchmark::State& state) {
  const cv::Mat frame = make_frame();
  if (frame.empty()) {
    state.SkipWithError("DEV photo missing: ../shared/data/barcodes");
    return;
  }
  const Mode mode = state.range(0) == 0 ? Mode::kFast : Mode::kSweep;
  const int threads = static_cast<int>(state.range(1));
  Reader reader = make_reader(mode, threads);
  state.counters["correct_reads"] = accepted_per_frame(state, reader, frame, kExpected);
  state.SetLabel(std::string(mode == Mode::kFast ? "fast" : "sweep") + ", " + std::to_string(threads) +
                 " worker(s)");
}

void BM_ReadNoBarcode(benchmark::State& state) {
  const cv::Mat frame = make_canvas();
  const int threads = static_cast<int>(state.range(0));
  Reader reader = make_reader(Mode::kFast, threads);
  state.counters["accepted_reads"] = accepted_per_frame(state, reader, frame, nullptr);
  state.SetLabel("fast, " + std::to_string(threads) + " worker(s), no barcode");
}

BENCHMARK(BM_ReadNoBarcode)
    ->ArgNames({"threads"})
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

BENCHMARK(BM_Read)
    ->ArgNames({"sweep", "threads"})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace checkout::barcode_retail

int main(int argc, char** argv) {
  if (argc > 2 && std::string(argv[1]) == "--write-frame") {
    cv::imwrite(argv[2], checkout::barcode_retail::make_frame());
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
