// checkout-barcode-torture: the wrong-read torture set. Makes cut, occluded,
// stretched, mirrored, low-contrast, blurred and rotated copies of the DEV
// photos (torture.h), writes them with their labels to a folder (not the repo),
// and with --run reads every one and counts what was accepted.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>

#include "reader.h"
#include "torture.h"

namespace fs = std::filesystem;
using namespace checkout::barcode_retail;

namespace {

const char* kUsage =
    "usage: checkout-barcode-torture --data DIR --out DIR [--seed S] [--photos N] [--run]\n"
    "                                [--mode fast|sweep] [--threads T] [--worker PATH] [--json F]\n"
    "  DIR: the DEV photos (sets of <image> + <image>.txt); qrcode* sets are skipped.\n"
    "  Each photo whose symbol the reader accepts correctly at 0 deg (one symbol) gives 18\n"
    "  cases, written as <out>/<name>.png with <out>/labels.tsv (name, kind, expected or '-'\n"
    "  for must-not-accept). --photos N: a seeded sample of N photos. --run: read every case.\n";

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "checkout-barcode-torture: %s\n", msg.c_str());
  std::exit(2);
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct KindTally {
  int images = 0, correct = 0, addon_missing = 0, wrong = 0, hidden_right = 0, nothing = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string data, out, worker, json_path;
  unsigned seed = 1;
  int photos = 0, threads = 2;
  bool run = false;
  Mode mode = Mode::kFast;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail("missing value after " + a);
      return argv[++i];
    };
    try {
      if (a == "--data")
        data = value();
      else if (a == "--out")
        out = value();
      else if (a == "--seed")
        seed = static_cast<unsigned>(std::stoul(value()));
      else if (a == "--photos")
        photos = std::stoi(value());
      else if (a == "--threads")
        threads = std::stoi(value());
      else if (a == "--worker")
        worker = value();
      else if (a == "--json")
        json_path = value();
      else if (a == "--run")
        run = true;
      else if (a == "--mode") {
        const std::string m = value();
        if (m != "fast" && m != "sweep") fail("--mode must be fast or sweep");
        mode = m == "fast" ? Mode::kFast : Mode::kSweep;
      } else if (a == "--help" || a == "-h")
        std::fputs(kUsage, stdout), std::exit(0);
      else
        fail("unknown argument '" + a + "'\n" + kUsage);
    } catch (const std::logic_error&) {
      fail("bad number after " + a);
    }
  }
  if (data.empty() || out.empty()) fail(std::string("--data and --out are required\n") + kUsage);
  if (threads < 1 || threads > 16) fail("--threads must be 1..16");
  std::error_code ec;
  if (!fs::is_directory(data, ec)) fail("--data '" + data + "' is not a folder");
  fs::create_directories(out, ec);
  if (ec) fail("cannot create --out '" + out + "': " + ec.message());

  std::vector<fs::path> images;
  for (const auto& e : fs::recursive_directory_iterator(data)) {
    const auto ext = e.path().extension();
    fs::path txt = e.path();
    txt.replace_extension(".txt");
    if ((ext == ".png" || ext == ".jpg") && fs::exists(txt) &&
        e.path().parent_path().filename().string().rfind("qrcode", 0) != 0)
      images.push_back(e.path());
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) fail("no labelled images under '" + data + "'");
  std::mt19937 rng(seed);
  if (photos > 0 && photos < static_cast<int>(images.size())) {
    std::shuffle(images.begin(), images.end(), rng);
    images.resize(photos);
    std::sort(images.begin(), images.end());
  }

  ReaderConfig cfg;
  cfg.mode = mode;
  cfg.threads = threads;
  cfg.worker_path = worker;
  Reader source_reader(ReaderConfig{Mode::kFast, threads, {}, worker, 5000});
  Reader reader(cfg);

  std::ofstream labels(fs::path(out) / "labels.tsv");
  labels << "name\tkind\texpected\n";
  std::map<std::string, KindTally> tally;
  nlohmann::json report = nlohmann::json::array();
  int sources = 0, skipped = 0, cases = 0;
  for (const fs::path& p : images) {
    TortureSource src;
    src.name = p.parent_path().filename().string() + "_" + p.stem().string();
    src.expected = slurp(fs::path(p).replace_extension(".txt"));
    src.gray = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
    if (src.gray.empty()) {
      std::fprintf(stderr, "checkout-barcode-torture: cannot read image '%s'\n", p.c_str());
      ++skipped;
      continue;
    }
    // Only photos with one symbol that the reader gets right: their outline
    // says where the bars are.
    const ReadResult base = source_reader.read(src.gray);
    int accepted = 0;
    const Symbol* sym = nullptr;
    for (const Symbol& s : base.symbols)
      if (s.judged.verdict == CHECKOUT_READ_ACCEPTED) ++accepted, sym = &s;
    if (accepted != 1 || sym->judged.read.text != src.expected) {
      ++skipped;
      continue;
    }
    src.symbol = sym->region;
    ++sources;
    std::mt19937 case_rng(torture_case_seed(seed, src.name));
    for (TortureCase& c : make_torture_cases(src, case_rng)) {
      ++cases;
      const std::string file = c.name + ".png";
      cv::imwrite((fs::path(out) / file).string(), c.image);
      labels << c.name << '\t' << c.kind << '\t' << (c.expect.empty() ? "-" : c.expect) << '\n';
      if (!run) continue;
      const ReadResult r = reader.read(c.image);
      std::vector<std::string> acc;
      for (const Symbol& s : r.symbols)
        if (s.judged.verdict == CHECKOUT_READ_ACCEPTED) acc.push_back(s.judged.read.text);
      // The kind without its drawn level: "cut-left", "finger-full", ...
      std::string kind = c.kind;
      while (!kind.empty() &&
             (std::isdigit(static_cast<unsigned char>(kind.back())) || kind.back() == '.'))
        kind.pop_back();
      if (!kind.empty() && kind.back() == '-') kind.pop_back();
      KindTally& t = tally[kind];
      ++t.images;
      const TortureOutcome o = score_torture_case(c.expect, src.expected, acc);
      const std::string outcome = torture_outcome_name(o);
      switch (o) {
        case TortureOutcome::kCorrect:
          ++t.correct;
          break;
        case TortureOutcome::kAddonMissing:
          ++t.addon_missing;
          break;
        case TortureOutcome::kHiddenRight:
          ++t.hidden_right;
          break;
        case TortureOutcome::kNothing:
          ++t.nothing;
          break;
        case TortureOutcome::kWrong: {
          ++t.wrong;
          std::string all;
          for (const std::string& a : acc) all += (all.empty() ? "" : " ") + a;
          std::printf("WRONG %s (%s): accepted %s, expected %s\n", c.name.c_str(), c.kind.c_str(),
                      all.c_str(), c.expect.empty() ? "nothing" : c.expect.c_str());
          break;
        }
      }
      report.push_back({{"name", c.name},
                        {"kind", c.kind},
                        {"expected", c.expect},
                        {"accepted", acc},
                        {"outcome", outcome},
                        {"ms", r.total_ms}});
    }
    std::fprintf(stderr, "\r%d photos, %d cases%s", sources, cases, run ? " read" : " written");
  }
  std::fprintf(stderr, "\n");
  labels.close();
  std::printf(
      "torture set: %d photos used (%d skipped: unreadable, several symbols or not correct at 0 "
      "deg), %d cases in %s (seed %u)\n",
      sources, skipped, cases, out.c_str(), seed);
  if (!run) return 0;
  KindTally all;
  std::printf("%-16s %7s %8s %7s %7s %13s %8s\n", "kind", "images", "correct", "addon-", "WRONG",
              "hidden-right", "nothing");
  for (const auto& [kind, t] : tally) {
    std::printf("%-16s %7d %8d %7d %7d %13d %8d\n", kind.c_str(), t.images, t.correct,
                t.addon_missing, t.wrong, t.hidden_right, t.nothing);
    all.images += t.images, all.correct += t.correct, all.addon_missing += t.addon_missing,
        all.wrong += t.wrong, all.hidden_right += t.hidden_right, all.nothing += t.nothing;
  }
  std::printf("%-16s %7d %8d %7d %7d %13d %8d\n", "total", all.images, all.correct,
              all.addon_missing, all.wrong, all.hidden_right, all.nothing);
  if (!json_path.empty())
    std::ofstream(json_path) << nlohmann::json{
        {"seed", seed},
        {"photos", sources},
        {"cases", cases},
        {"images", report}}.dump(1);
  return all.wrong ? 1 : 0;
}
