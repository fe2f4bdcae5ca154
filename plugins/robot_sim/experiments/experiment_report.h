#ifndef CHECKOUT_ROBOT_SIM_EXPERIMENT_REPORT_H_
#define CHECKOUT_ROBOT_SIM_EXPERIMENT_REPORT_H_

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "checkout/plugin.h"

namespace checkout::robot_sim {

/// Wilson score interval for k successes in n trials at 95 % (z = 1.96).
struct Interval {
  double lo = 0, hi = 0;
};
Interval wilson95(int k, int n);

/// A one-line progress bar on stderr ("[#####.....] 45/200 label").
class ProgressBar {
 public:
  explicit ProgressBar(int total) : total_(total) {}
  void update(int done, const std::string& label);
  void finish();

 private:
  int total_;
};

/// Per-row tallies of one experiment table (rows = items or scenarios).
struct Tally {
  int trials = 0, successes = 0;
  std::map<std::string, int> failures;  ///< failure class -> count
};

/// Prints a table like the paper's: row, successes/trials, rate, 95 % interval, failure
/// classes; then the total and the mean/std of the per-row rates.
void print_table(std::FILE* out, const std::string& title, const std::vector<std::string>& rows,
                 const std::map<std::string, Tally>& tallies);

/// Which trials each failure class occurred in, to say why an experiment fell
/// short and where to look.
class FailureIndex {
 public:
  /// One trial: its id (e.g. "cluttered #3"), the ledger's failure kinds (one
  /// entry per failure), how it ended, and the folder of its pictures ("" = none).
  void add(const std::string& trial, const std::vector<std::string>& kinds, const std::string& end,
           bool fully_right, const std::string& folder);
  /// Per failure class: count, trials with it, the first `first_n` trial ids;
  /// then the trials that were not fully right, grouped by how they ended.
  void print(std::FILE* out, int first_n = 5) const;
  /// Under `dir`: failures/<class>/<trial> links to each trial's picture folder,
  /// failures/ended-<end>/<trial> for the trials not fully right, and
  /// failures/index.tsv (trial, end, classes, folder). @throws std::runtime_error
  /// when the folder cannot be written.
  void write_links(const std::string& dir) const;

 private:
  struct Trial {
    std::string id, end, folder;
    std::map<std::string, int> kinds;
    bool fully_right = true;
  };
  std::vector<Trial> trials_;
};

/// Why scans ended unread, by the simulator's truth of the label (robot_sim's
/// status_json "label_scans", label_truth.h): a label the camera saw whole in
/// some view and the reader missed, against one the hand or the item's pose
/// kept out of every view.
class LabelScanIndex {
 public:
  /// One scan of a held item: its trial id and the driver's label_scans entry
  /// ({"labelled", "best_row", "px_per_module", "hidden_by", "ended", "item", ...}).
  void add(const std::string& trial, const nlohmann::json& scan);
  /// Scans placed back (the runner found no code): per kind of sight, the count,
  /// the items and the first `first_n` trials; then the bagged scans' share for
  /// comparison.
  void print(std::FILE* out, int first_n = 5) const;

  /// A scan's kind of sight: "whole" (a row across every bar in view in some
  /// view), "part" (some of the bars), "none", or "unlabelled".
  static std::string sight(const nlohmann::json& scan);

 private:
  struct Scan {
    std::string trial, item, ended, sight, hidden_by;
    double px_per_module = 0;
  };
  std::vector<Scan> scans_;
};

/// Writes the depth frame as a colour-mapped PNG with the grasp's contacts and
/// closing line drawn and a caption. @throws std::runtime_error when writing fails.
void write_grasp_png(const std::string& path, const checkout_depth_frame& frame,
                     const checkout_grasp* grasp, const std::string& caption);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_EXPERIMENT_REPORT_H_
