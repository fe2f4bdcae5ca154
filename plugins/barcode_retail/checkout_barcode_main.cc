// checkout-barcode: reads retail barcodes from an image or a folder of images;
// on folders with <image>.txt expected results it scores per set and image.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <malloc.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "localise.h"
#include "reader.h"
#include "scoring.h"

namespace fs = std::filesystem;
using namespace checkout::barcode_retail;

namespace {

const char* kUsage =
    "usage: checkout-barcode --input FILE|DIR [--json out.json] [--mode fast|sweep] [--threads T]\n"
    "                        [--rotate DEG | --random-rotate SEED] [--crops DIR] [--worker PATH]\n"
    "                        [--scale F] [--blur SIGMA] [--noise SIGMA] [--all-sets] [--quiet]\n"
    "                        [--config JSON]\n"
    "  DIR: every .png/.jpg in DIR and its sub-folders (sets); sets named qrcode* are skipped\n"
    "  unless --all-sets. <image>.txt beside an image is its expected text.\n"
    "  --scale, --blur (Gaussian, px), --noise (Gaussian, grey levels; fixed seed) perturb each\n"
    "  image before the rotation, to check robustness beyond the photos as they are.\n"
    "  --config: the plugin's config JSON (README \"Config\"); its mode and threads are\n"
    "  those of --mode and --threads (defaults fast, 2), its worker_path --worker's if given.\n";

struct Options {
  std::string input, json, crops, worker, config;
  Mode mode = Mode::kFast;
  int threads = 2;
  double rotate = 0, scale = 1, blur = 0, noise = 0;
  bool random_rotate = false, all_sets = false, quiet = false;
  unsigned seed = 0;
};

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "checkout-barcode: %s\n", msg.c_str());
  std::exit(2);
}

Options parse_args(int argc, char** argv) {
  Options o;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) fail(std::string("missing value after ") + argv[i]);
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    try {
      if (a == "--input")
        o.input = value(i);
      else if (a == "--json")
        o.json = value(i);
      else if (a == "--crops")
        o.crops = value(i);
      else if (a == "--worker")
        o.worker = value(i);
      else if (a == "--config")
        o.config = value(i);
      else if (a == "--mode") {
        const std::string m = value(i);
        if (m != "fast" && m != "sweep") fail("--mode must be fast or sweep, got '" + m + "'");
        o.mode = m == "fast" ? Mode::kFast : Mode::kSweep;
      } else if (a == "--threads") {
        o.threads = std::stoi(value(i));
        if (o.threads < 1 || o.threads > 16) fail("--threads must be 1..16");
      } else if (a == "--rotate")
        o.rotate = std::stod(value(i));
      else if (a == "--random-rotate")
        o.random_rotate = true, o.seed = static_cast<unsigned>(std::stoul(value(i)));
      else if (a == "--scale") {
        o.scale = std::stod(value(i));
        if (!(o.scale > 0.05 && o.scale <= 8)) fail("--scale must be in (0.05, 8]");
      } else if (a == "--blur") {
        o.blur = std::stod(value(i));
        if (!(o.blur >= 0 && o.blur <= 20)) fail("--blur must be 0..20 px");
      } else if (a == "--noise") {
        o.noise = std::stod(value(i));
        if (!(o.noise >= 0 && o.noise <= 100)) fail("--noise must be 0..100 grey levels");
      } else if (a == "--all-sets")
        o.all_sets = true;
      else if (a == "--quiet")
        o.quiet = true;
      else if (a == "--help" || a == "-h")
        std::fputs(kUsage, stdout), std::exit(0);
      else
        fail("unknown argument '" + a + "'\n" + kUsage);
    } catch (const std::logic_error&) {
      fail("bad number after " + a);
    }
  }
  if (o.input.empty()) fail(std::string("--input is required\n") + kUsage);
  return o;
}

bool is_image(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".PNG" || e == ".JPG";
}

std::vector<fs::path> list_images(const Options& o) {
  std::error_code ec;
  if (!fs::exists(o.input, ec)) fail("input '" + o.input + "' does not exist");
  if (!fs::is_directory(o.input, ec)) return {o.input};
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(o.input, ec)) {
    if (!e.is_regular_file() || !is_image(e.path())) continue;
    const std::string set = e.path().parent_path().filename().string();
    if (!o.all_sets && set.rfind("qrcode", 0) == 0) continue;
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) fail("no .png/.jpg images under '" + o.input + "'");
  return out;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

const char* verdict_name(int v) {
  switch (v) {
    case CHECKOUT_READ_ACCEPTED:
      return "accepted";
    case CHECKOUT_READ_UNCONFIRMED:
      return "unconfirmed";
    case CHECKOUT_READ_CONFLICT:
      return "conflict";
    case CHECKOUT_READ_BAD_CHECK:
      return "bad-check";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  // Keep freed image buffers in the heap: by default glibc maps and unmaps each
  // multi-MB view and filter result, and the page faults and unmapping of a
  // fresh mapping per view were a fifth of this tool's CPU on the simulated
  // scans (README "Measured after session 9"). The reads are the same.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  const Options opt = parse_args(argc, argv);
  const std::vector<fs::path> images = list_images(opt);
  const bool single = images.size() == 1 && !fs::is_directory(opt.input);
  std::unique_ptr<Reader> reader;
  try {
    ReaderConfig cfg = parse_config(opt.config);
    cfg.mode = opt.mode;
    cfg.threads = opt.threads;
    if (!opt.worker.empty()) cfg.worker_path = opt.worker;
    reader = std::make_unique<Reader>(cfg);
  } catch (const std::exception& e) {
    fail(e.what());
  }
  if (!opt.crops.empty()) fs::create_directories(opt.crops);
  std::mt19937 rng(opt.seed);
  std::uniform_real_distribution<double> angle_dist(0.0, 360.0);
  cv::RNG noise_rng(1);  // --noise: the same noise on every run
  std::map<std::string, Tally> tallies;
  nlohmann::json report = nlohmann::json::array();
  int errors = 0;
  bool scored = false;
  for (const fs::path& path : images) {
    const std::string set = single ? "" : path.parent_path().filename().string();
    const double angle = opt.random_rotate ? angle_dist(rng) : opt.rotate;
    cv::Mat gray = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    Tally& tally = tallies[set.empty() ? "(input)" : set];
    if (gray.empty()) {
      std::fprintf(stderr, "checkout-barcode: cannot read image '%s' (not an image or empty)\n",
                   path.c_str());
      ++errors, ++tally.errors;
      continue;
    }
    if (opt.scale != 1)
      cv::resize(gray, gray, cv::Size(), opt.scale, opt.scale,
                 opt.scale < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
    if (opt.blur > 0) cv::GaussianBlur(gray, gray, {0, 0}, opt.blur);
    if (opt.noise > 0) {
      cv::Mat n(gray.size(), CV_16S), wide;
      noise_rng.fill(n, cv::RNG::NORMAL, 0, opt.noise);
      gray.convertTo(wide, CV_16S);
      wide += n;
      wide.convertTo(gray, CV_8U);
    }
    if (angle != 0) {
      cv::Matx23d unused;
      gray = rotate_expand(gray, angle, unused);
    }
    ReadResult r;
    try {
      r = reader->read(gray);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "checkout-barcode: %s: %s\n", path.c_str(), e.what());
      ++errors, ++tally.errors;
      continue;
    }
    std::vector<std::string> accepted;
    nlohmann::json syms = nlohmann::json::array();
    int k = 0;
    for (const Symbol& s : r.symbols) {
      const auto& j = s.judged;
      if (j.verdict == CHECKOUT_READ_ACCEPTED) accepted.push_back(j.read.text);
      if (j.verdict == CHECKOUT_READ_CONFLICT) ++tally.conflicts;
      nlohmann::json corners = nlohmann::json::array();
      for (const Point& p : s.corners) corners.push_back({p.u, p.v});
      syms.push_back({{"text", j.read.text},
                      {"symbology", j.read.symbology},
                      {"gtin14", j.read.gtin14},
                      {"verdict", verdict_name(j.verdict)},
                      {"confirmations", j.confirmations},
                      {"sources", s.sources},
                      {"corners", corners}});
      if (!opt.crops.empty() && j.verdict == CHECKOUT_READ_ACCEPTED) {
        cv::Matx23d unused;
        const cv::Mat crop = aligned_crop(gray, s.region, 0.3, 32, 0, unused);
        const std::string name = (set.empty() ? "" : set + "_") + path.stem().string() + "_" +
                                 std::to_string(k++) + ".png";
        cv::imwrite((fs::path(opt.crops) / name).string(), crop);
      }
    }
    tally.crashes_contained += r.crashes.crashes;
    tally.timeouts += r.crashes.timeouts;
    tally.total_ms += r.total_ms;
    nlohmann::json entry = {
        {"image", path.string()}, {"set", set},
        {"angle_deg", angle},     {"ms", r.total_ms},
        {"symbols", syms},        {"report", nlohmann::json::parse(r.report_json)}};
    fs::path expected_path = path;
    expected_path.replace_extension(".txt");
    std::string status;
    if (fs::exists(expected_path)) {
      scored = true;
      const std::string expected = read_text(expected_path);
      const Outcome o = score_image(expected, accepted);
      tally.add(o);
      entry["expected"] = expected;
      entry["outcome"] = outcome_name(o);
      status = outcome_name(o);
    } else {
      ++tally.images;
    }
    report.push_back(entry);
    if (!opt.quiet || (status != "correct" && !status.empty())) {
      std::printf("%-22s %-24s %6.1f deg %7.1f ms %-13s", set.c_str(), path.filename().c_str(),
                  angle, r.total_ms, status.c_str());
      for (const Symbol& s : r.symbols)
        std::printf(" [%s %s %s x%d]", verdict_name(s.judged.verdict),
                    s.judged.read.symbology.c_str(), s.judged.read.text.c_str(),
                    s.judged.confirmations);
      if (r.crashes.crashes) std::printf(" {crashes contained: %d}", r.crashes.crashes);
      std::printf("\n");
    }
  }
  if (scored) std::printf("\n%s", format_tallies(tallies).c_str());
  if (!opt.json.empty()) {
    nlohmann::json sets = nlohmann::json::object();
    for (const auto& [name, t] : tallies)
      sets[name] = {{"images", t.images},
                    {"correct", t.correct},
                    {"wrong", t.wrong},
                    {"addon_missing", t.addon_missing},
                    {"missed", t.missed},
                    {"conflicts", t.conflicts},
                    {"crashes_contained", t.crashes_contained},
                    {"timeouts", t.timeouts},
                    {"errors", t.errors},
                    {"ms_per_image", t.images ? t.total_ms / t.images : 0}};
    std::ofstream(opt.json) << nlohmann::json{
        {"mode", opt.mode == Mode::kFast ? "fast" : "sweep"},
        {"threads", opt.threads},
        {"rotate_deg", opt.rotate},
        {"scale", opt.scale},
        {"blur", opt.blur},
        {"noise", opt.noise},
        {"random_rotate_seed", opt.random_rotate ? nlohmann::json(opt.seed) : nlohmann::json()},
        {"sets", sets},
        {"images", report}}.dump(1);
  }
  return errors ? 1 : 0;
}
