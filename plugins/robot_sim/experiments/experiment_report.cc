#include "experiment_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace checkout::robot_sim {

Interval wilson95(int k, int n) {
  if (n <= 0) return {0, 1};
  const double z = 1.96, p = double(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / (1 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

void ProgressBar::update(int done, const std::string& label) {
  const int width = 30, filled = total_ > 0 ? width * done / total_ : width;
  std::fprintf(stderr, "\r[%s%s] %d/%d %-40.40s", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total_, label.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() { std::fprintf(stderr, "\n"); }

void print_table(std::FILE* out, const std::string& title, const std::vector<std::string>& rows,
                 const std::map<std::string, Tally>& tallies) {
  std::fprintf(out, "\n%s\n", title.c_str());
  std::fprintf(out, "%-22s %9s %7s %15s  %s\n", "", "success", "rate", "95% (Wilson)", "failures");
  int k = 0, n = 0;
  std::vector<double> rates;
  std::map<std::string, int> all_fail;
  for (const auto& r : rows) {
    const Tally& t = tallies.at(r);
    const Interval ci = wilson95(t.successes, t.trials);
    std::string fails;
    for (const auto& [cls, c] : t.failures) {
      fails += cls + " " + std::to_string(c) + "  ";
      all_fail[cls] += c;
    }
    std::fprintf(out, "%-22s %4d/%-4d %6.1f%% %6.1f-%5.1f%%  %s\n", r.c_str(), t.successes, t.trials,
                 100.0 * t.successes / std::max(1, t.trials), 100 * ci.lo, 100 * ci.hi, fails.c_str());
    k += t.successes;
    n += t.trials;
    if (t.trials > 0) rates.push_back(double(t.successes) / t.trials);
  }
  double mean = 0, var = 0;
  for (double r : rates) mean += r / rates.size();
  for (double r : rates) var += (r - mean) * (r - mean) / std::max<size_t>(1, rates.size() - 1);
  const Interval ci = wilson95(k, n);
  std::string fails;
  for (const auto& [cls, c] : all_fail) fails += cls + " " + std::to_string(c) + "  ";
  std::fprintf(out, "%-22s %4d/%-4d %6.1f%% %6.1f-%5.1f%%  %s\n", "total", k, n, 100.0 * k / std::max(1, n),
               100 * ci.lo, 100 * ci.hi, fails.c_str());
  std::fprintf(out, "%-22s %.1f +- %.1f %% (per-row rates, as the paper's Mean/Std)\n", "mean/std", 100 * mean,
               100 * std::sqrt(var));
}

void FailureIndex::add(const std::string& trial, const std::vector<std::string>& kinds, const std::string& end,
                       bool fully_right, const std::string& folder) {
  Trial t{trial, end, folder, {}, fully_right};
  for (const auto& k : kinds) ++t.kinds[k];
  trials_.push_back(std::move(t));
}

namespace {

std::string first_ids(const std::vector<std::string>& ids, int n) {
  std::string s;
  for (int i = 0; i < static_cast<int>(ids.size()) && i < n; ++i) s += (i ? ", " : "") + ids[i];
  if (static_cast<int>(ids.size()) > n) s += ", ...";
  return s;
}

// A file name from a trial id or class ("cluttered #3" -> "cluttered-3").
std::string file_name(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') out += c;
    else if (!out.empty() && out.back() != '-') out += '-';
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "trial" : out;
}

}  // namespace

void FailureIndex::print(std::FILE* out, int first_n) const {
  std::map<std::string, std::pair<int, std::vector<std::string>>> by_class;
  std::map<std::string, std::vector<std::string>> by_end;
  for (const Trial& t : trials_) {
    for (const auto& [k, c] : t.kinds) {
      by_class[k].first += c;
      by_class[k].second.push_back(t.id);
    }
    if (!t.fully_right) by_end[t.end].push_back(t.id);
  }
  std::fprintf(out, "failure classes (ledger failures, all trials): count, trials with it, first trials\n");
  if (by_class.empty()) std::fprintf(out, "  none\n");
  for (const auto& [k, v] : by_class)
    std::fprintf(out, "  %-22s %5d  in %3zu trials: %s\n", k.c_str(), v.first, v.second.size(),
                 first_ids(v.second, first_n).c_str());
  std::fprintf(out, "trials not fully right, by how they ended:\n");
  if (by_end.empty()) std::fprintf(out, "  none\n");
  for (const auto& [end, ids] : by_end)
    std::fprintf(out, "  %-40.40s %3zu: %s\n", end.c_str(), ids.size(), first_ids(ids, first_n).c_str());
}

std::string LabelScanIndex::sight(const nlohmann::json& scan) {
  if (!scan.value("labelled", false)) return "unlabelled";
  const double row = scan.value("best_row", 0.0);
  return row >= 1.0 ? "whole" : row > 0 ? "part" : "none";
}

void LabelScanIndex::add(const std::string& trial, const nlohmann::json& scan) {
  scans_.push_back({trial, scan.value("item", "?"), scan.value("ended", "?"), sight(scan),
                    scan.value("hidden_by", ""), scan.value("px_per_module", 0.0)});
}

void LabelScanIndex::print(std::FILE* out, int first_n) const {
  struct Group {
    int count = 0;
    std::map<std::string, int> items, hidden_by;
    std::vector<std::string> trials;
    std::vector<double> px;
  };
  std::map<std::string, Group> unread;
  int placed_back = 0, bagged = 0, bagged_whole = 0;
  for (const Scan& s : scans_) {
    if (s.ended == "drop_in_bag") {
      ++bagged;
      bagged_whole += s.sight == "whole";
    }
    if (s.ended != "place_back") continue;
    ++placed_back;
    Group& g = unread[s.sight];
    ++g.count;
    ++g.items[s.item];
    if (!s.hidden_by.empty()) ++g.hidden_by[s.hidden_by];
    if (g.trials.empty() || g.trials.back() != s.trial) g.trials.push_back(s.trial);
    if (s.sight == "whole") g.px.push_back(s.px_per_module);
  }
  if (scans_.empty()) return;
  std::fprintf(out,
               "scans placed back (no code read), by what the colour camera could see of the label "
               "in its best view (simulator truth): %d\n",
               placed_back);
  for (const char* kind : {"whole", "part", "none", "unlabelled"}) {
    const auto it = unread.find(kind);
    if (it == unread.end()) continue;
    const Group& g = it->second;
    std::string items;
    for (const auto& [name, n] : g.items)
      items += (items.empty() ? "" : ", ") + name + " " + std::to_string(n);
    std::string px;
    if (!g.px.empty()) {
      std::vector<double> v = g.px;
      std::sort(v.begin(), v.end());
      char buf[64];
      std::snprintf(buf, sizeof buf, ", median %.1f px/module", v[v.size() / 2]);
      px = buf;
    }
    const char* what = std::string(kind) == "whole"
                           ? "a row across every bar in view (the reader missed)"
                       : std::string(kind) == "part" ? "part of the bars in view"
                       : std::string(kind) == "none" ? "never in view (the hand or the pose hid it)"
                                                     : "no label on the item";
    std::string by;
    if (std::string(kind) != "whole")
      for (const auto& [cause, n] : g.hidden_by)
        by += (by.empty() ? " (hidden by " : ", ") + cause + " " + std::to_string(n);
    if (!by.empty()) by += ")";
    std::fprintf(out, "  %-52s %4d%s%s: %s; %s\n", what, g.count, px.c_str(), by.c_str(),
                 items.c_str(), first_ids(g.trials, first_n).c_str());
  }
  std::fprintf(out, "  (scans bagged: %d, the label whole in view in %d of them)\n", bagged,
               bagged_whole);
}

void FailureIndex::write_links(const std::string& dir) const {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(dir) / "failures";
  std::error_code ec;
  fs::remove_all(root, ec);
  fs::create_directories(root);
  std::ofstream index(root / "index.tsv");
  if (!index) throw std::runtime_error("cannot write " + (root / "index.tsv").string());
  index << "trial\tfully_right\tended\tclasses\tfolder\n";
  auto link = [&](const fs::path& sub, const Trial& t) {
    if (t.folder.empty() || !fs::exists(t.folder)) return;
    fs::create_directories(root / sub);
    fs::create_symlink(fs::relative(fs::absolute(t.folder), fs::absolute(root / sub)), root / sub / file_name(t.id), ec);
  };
  for (const Trial& t : trials_) {
    std::string classes;
    for (const auto& [k, c] : t.kinds) {
      classes += (classes.empty() ? "" : " ") + k + "x" + std::to_string(c);
      link(file_name(k), t);
    }
    if (!t.fully_right) link("ended-" + file_name(t.end), t);
    index << t.id << '\t' << (t.fully_right ? "yes" : "no") << '\t' << t.end << '\t' << classes << '\t'
          << t.folder << '\n';
  }
}

void write_grasp_png(const std::string& path, const checkout_depth_frame& f, const checkout_grasp* g,
                     const std::string& caption) {
  const int w = static_cast<int>(f.width), h = static_cast<int>(f.height);
  std::vector<float> zs;
  for (int i = 0; i < w * h; ++i)
    if (!std::isnan(f.xyz[3 * i + 2])) zs.push_back(f.xyz[3 * i + 2]);
  float lo = 0.5f, hi = 1.5f;
  if (!zs.empty()) {
    std::sort(zs.begin(), zs.end());
    lo = zs[zs.size() / 50];
    hi = zs[zs.size() - 1 - zs.size() / 50];
  }
  cv::Mat grey(h, w, CV_8UC1), colour;
  cv::Mat holes(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float z = f.xyz[3 * (v * w + u) + 2];
      if (std::isnan(z)) {
        holes.at<uint8_t>(v, u) = 255;
        grey.at<uint8_t>(v, u) = 0;
      } else {
        grey.at<uint8_t>(v, u) = static_cast<uint8_t>(std::clamp(255.0 * (hi - z) / std::max(hi - lo, 1e-3f), 0.0, 255.0));
      }
    }
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), holes);
  if (g) {
    const cv::Point a(cvRound(g->contact_px[0][0]), cvRound(g->contact_px[0][1]));
    const cv::Point b(cvRound(g->contact_px[1][0]), cvRound(g->contact_px[1][1]));
    cv::line(colour, a, b, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
    cv::circle(colour, a, 5, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    cv::circle(colour, b, 5, cv::Scalar(255, 0, 0), 2, cv::LINE_AA);
  }
  cv::putText(colour, caption, cv::Point(8, h - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  if (!cv::imwrite(path, colour)) throw std::runtime_error("cannot write " + path);
}

}  // namespace checkout::robot_sim
