#include "checkout_experiment.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "experiment_report.h"

namespace checkout::robot_sim {

namespace {

// One trial's outcome, made on its lane's thread and folded into the tables in
// trial order afterwards (so the tables do not depend on which lane ran what).
struct Trial {
  nlohmann::json record;
  int ok = 0, n_items = 0, believed_ok = 0, item_disagreements = 0;
  bool fully_right = false, false_clear = false;
  std::vector<std::string> disagreements;
  std::vector<std::string> kinds;  ///< ledger failure kinds, in order
  std::string end;                 ///< how it ended, for the failure index
  std::string folder;              ///< its pictures, "" = none
  /// Single-item scenes: per item its name, success and failure class.
  std::vector<std::tuple<std::string, bool, std::string>> item_rows;
  std::map<std::string, std::pair<double, int>> stages;  ///< planner, reader: wall ms, calls
  /// Items that left the table (truth), as "op (held)" or "op (not held)".
  std::vector<std::string> gone;
};

Trial run_trial(const CheckoutExperiment& e, int trial, ledger::Ledger& ledger,
                const CheckoutLane& lane, std::mutex& reset_mu) {
  Trial out;
  host::RobotDriver& driver = *lane.driver;
  const uint64_t scene_seed = e.seed * 100003 + trial;
  const nlohmann::json scene{{"scenario", e.scenario}, {"seed", scene_seed}};
  {
    // MuJoCo 2.2's XML loader keeps the last model in a global: one scene built at a time.
    std::lock_guard lock(reset_mu);
    driver.reset_scene(scene.dump());
  }
  const nlohmann::json before = nlohmann::json::parse(driver.status_json());
  const std::string id = ledger.create_checkout("sim", scene, "USD", std::nullopt, "");
  runner::RunControl control;
  const runner::RunResult rr = lane.runner->run(id, control);
  const nlohmann::json after = nlohmann::json::parse(driver.status_json());
  std::multiset<std::string> scanned;
  std::map<int64_t, std::string> line_gtin;
  std::set<int64_t> voided;
  for (const auto& l : ledger.line_items(id)) {
    if (l.voids_line)
      voided.insert(*l.voids_line);
    else
      line_gtin[l.line_no] = l.gtin14;
  }
  for (const auto& [line, gtin] : line_gtin)
    if (!voided.count(line)) scanned.insert(gtin);
  // Believed: the runner's own record, lines it sold and "item.bagged" events.
  std::multiset<std::string> believed_bagged;
  for (const auto& ev : ledger.events(id, 0, 100000)) {
    if (ev.type == "grasp.planned" && ev.payload.contains("timing")) {
      const nlohmann::json t = ev.payload["timing"].value("timings_ms", nlohmann::json::object());
      out.stages["planner"].first += t.value("total", 0.0);
      ++out.stages["planner"].second;
    }
    if (ev.type == "scan.view" && ev.payload.contains("report") &&
        ev.payload["report"].is_object()) {
      const nlohmann::json t = ev.payload["report"].value("timing_ms", nlohmann::json::object());
      out.stages["reader"].first += t.value("total", 0.0);
      ++out.stages["reader"].second;
    }
    if (ev.type == "item.bagged" && ev.payload.contains("line_no")) {
      const int64_t line = ev.payload["line_no"].get<int64_t>();
      if (line_gtin.count(line) && !voided.count(line)) believed_bagged.insert(line_gtin[line]);
    }
  }
  std::multiset<std::string> bagged(after["bagged_items"].begin(), after["bagged_items"].end());
  nlohmann::json items = nlohmann::json::array();
  const std::string name_of_trial = e.scenario + " #" + std::to_string(trial);
  for (const auto& it : before["on_table"]) {
    const std::string name = it["name"], gtin = it["gtin"];
    const bool in_bag = bagged.count(name) > 0, read = scanned.count(gtin) > 0;
    if (in_bag) bagged.erase(bagged.find(name));
    if (read) scanned.erase(scanned.find(gtin));
    const bool success = in_bag && read;
    const bool believed = believed_bagged.count(gtin) > 0;
    if (believed) believed_bagged.erase(believed_bagged.find(gtin));
    out.ok += success;
    out.believed_ok += believed;
    out.item_disagreements += believed != success;
    if (believed != success)
      out.disagreements.push_back(name_of_trial + " " + name + ": believed " +
                                  (believed ? "bagged" : "not bagged") + ", true " +
                                  (success  ? "bagged and charged"
                                   : in_bag ? "bagged, not charged"
                                            : "not bagged"));
    items.push_back({{"name", name},
                     {"gtin", gtin},
                     {"bagged", in_bag},
                     {"scanned", read},
                     {"success", success},
                     {"believed", believed}});
    out.item_rows.emplace_back(
        name, success,
        !in_bag ? (rr.state == "completed" ? "NOT_BAGGED" : rr.state) : "NOT_SCANNED");
  }
  nlohmann::json failures = nlohmann::json::array();
  out.end = rr.state;
  for (const auto& f : ledger.failures(id)) {
    failures.push_back({{"kind", f.kind}, {"message", f.message}});
    out.kinds.push_back(f.kind);
    if (f.needs_attention) out.end = rr.state + " (" + f.kind + ")";
  }
  out.n_items = static_cast<int>(before["on_table"].size());
  // The runner ended "completed" (table clear) while an item was still on the table.
  if (rr.state == "completed" && !after["on_table"].empty()) {
    out.false_clear = true;
    out.disagreements.push_back(name_of_trial + ": believed table clear, true " +
                                std::to_string(after["on_table"].size()) + " item(s) left");
  }
  out.fully_right = out.ok == out.n_items && scanned.empty();
  for (const auto& g : after.value("gone", nlohmann::json::array()))
    out.gone.push_back(g.value("op", "?") +
                       (g.value("held", false) ? " (the item grasped)" : " (another item)"));
  if (rr.state == "completed" && out.ok < out.n_items) out.end = "completed, items missing";
  out.folder = e.png_dir.empty() ? "" : (std::filesystem::path(e.png_dir) / id).string();
  out.record = {
      {"trial", trial},
      {"seed", scene_seed},
      {"scenario", e.scenario},
      {"checkout_id", id},
      {"state", rr.state},
      {"reason", rr.reason},
      {"grasp_attempts", rr.grasp_attempts},
      {"regrasps", rr.regrasps},
      {"items", items},
      {"failures", failures},
      {"extra_scans", std::vector<std::string>(scanned.begin(), scanned.end())},
      // This trial's simulated time, to the step (the driver's clock runs
      // over all the scenes its lane built).
      {"sim_time_s",
       std::round((after.value("sim_time_s", 0.0) - before.value("sim_time_s", 0.0)) * 1e3) / 1e3},
      {"believed_table_clear", rr.state == "completed"},
      {"true_left_on_table", after["on_table"]},
      {"true_gone", after.value("gone", nlohmann::json::array())},
      {"true_label_scans", after.value("label_scans", nlohmann::json::array())},
      {"physics_use", after.value("physics_use", nlohmann::json())}};
  return out;
}

}  // namespace

int run_checkout_experiment(const CheckoutExperiment& e, ledger::Ledger& ledger,
                            const std::vector<CheckoutLane>& lanes) {
  if (lanes.empty()) throw std::invalid_argument("checkout experiment: no lane");
  std::map<std::string, Tally> tallies;
  std::vector<std::string> rows;
  nlohmann::json records = nlohmann::json::array();
  ProgressBar bar(e.trials);
  int good_items = 0, total_items = 0, good_trials = 0, believed_ok = 0, disagreements = 0,
      false_clear = 0;
  std::vector<std::string> disagreement_list;
  FailureIndex why;
  LabelScanIndex label_scans;
  // Items off the table (truth), per operation: count and the first trials.
  std::map<std::string, std::pair<int, std::vector<std::string>>> gone;
  const auto wall0 = std::chrono::steady_clock::now();
  // Per stage, wall ms and calls: the driver's own operations (its status_json's
  // op_wall_ms), the planner and the reader from the runner's events.
  std::map<std::string, std::pair<double, int>> stages;
  // Each lane (a simulated robot cell of its own) takes the next trial; trials are
  // independent (every scene is built from its own seed), so the lanes only decide
  // which core a trial runs on.
  std::vector<Trial> done(static_cast<size_t>(std::max(e.trials, 0)));
  std::atomic<int> next{0};
  std::mutex mu, reset_mu;
  int finished = 0;
  std::exception_ptr failed;
  auto work = [&](const CheckoutLane& lane) {
    for (int trial = next++; trial < e.trials; trial = next++) {
      try {
        Trial t = run_trial(e, trial, ledger, lane, reset_mu);
        std::lock_guard lock(mu);
        done[static_cast<size_t>(trial)] = std::move(t);
        bar.update(++finished, e.scenario + " #" + std::to_string(trial));
      } catch (...) {
        std::lock_guard lock(mu);
        if (!failed) failed = std::current_exception();
        next = e.trials;  // the other lanes stop after their current trial
        return;
      }
    }
  };
  bar.update(0, e.scenario);
  {
    std::vector<std::thread> threads;
    for (size_t l = 1; l < lanes.size(); ++l) threads.emplace_back(work, std::cref(lanes[l]));
    work(lanes[0]);
    for (auto& t : threads) t.join();
  }
  if (failed) std::rethrow_exception(failed);
  for (int trial = 0; trial < e.trials; ++trial) {
    const Trial& t = done[static_cast<size_t>(trial)];
    const std::string trial_name = e.scenario + " #" + std::to_string(trial);
    if (e.scenario == "single") {
      for (const auto& [name, success, failure] : t.item_rows) {
        Tally& row = tallies[name];
        if (row.trials == 0) rows.push_back(name);
        ++row.trials;
        row.successes += success;
        if (!success) ++row.failures[failure];
      }
    } else {
      const std::string row =
          "scene " + std::to_string(trial + 1) + " (" + std::to_string(t.n_items) + ")";
      rows.push_back(row);
      Tally& tally = tallies[row];
      tally.trials = t.n_items;
      tally.successes = t.ok;
      for (const std::string& k : t.kinds) ++tally.failures[k];
    }
    good_items += t.ok;
    total_items += t.n_items;
    good_trials += t.fully_right;
    believed_ok += t.believed_ok;
    false_clear += t.false_clear;
    disagreements += t.item_disagreements;
    disagreement_list.insert(disagreement_list.end(), t.disagreements.begin(),
                             t.disagreements.end());
    why.add(trial_name, t.kinds, t.end, t.fully_right, t.folder);
    for (const auto& scan : t.record.at("true_label_scans")) label_scans.add(trial_name, scan);
    for (const std::string& g : t.gone) {
      auto& [count, where] = gone[g];
      if (++count <= 4 && (where.empty() || where.back() != trial_name))
        where.push_back(trial_name);
    }
    for (const auto& [stage, v] : t.stages) {
      stages[stage].first += v.first;
      stages[stage].second += v.second;
    }
    records.push_back(t.record);
  }
  bar.update(e.trials, "done");
  bar.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  print_table(stdout,
              "Checkout success (" + e.scenario +
                  "): grasped, barcode read, in the bag (true outcome)" +
                  (e.title.empty() ? std::string() : "\n" + e.title),
              rows, tallies);
  std::printf("items %d/%d, trials fully right %d/%d\n", good_items, total_items, good_trials,
              e.trials);
  std::printf(
      "believed bagged (runner) %d, true bagged and charged (simulator) %d, item disagreements %d, "
      "believed-clear-but-not %d\n",
      believed_ok, good_items, disagreements, false_clear);
  for (const std::string& d : disagreement_list) std::printf("  disagree: %s\n", d.c_str());
  why.print(stdout);
  if (!gone.empty()) {
    std::printf("items that left the table, not into the bag (simulator truth), by operation:\n");
    for (const auto& [op, v] : gone) {
      std::string where;
      for (const std::string& w : v.second) where += (where.empty() ? "" : ", ") + w;
      std::printf("  %-36s %3d: %s\n", op.c_str(), v.first, where.c_str());
    }
  }
  label_scans.print(stdout);
  if (!e.png_dir.empty()) {
    try {
      why.write_links(e.png_dir);
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "warning: the failure index was not written: %s\n", ex.what());
    }
    std::printf(
        "pictures per failure class and per end (grasp overlays, unread colour views): "
        "%s/failures/, "
        "index.tsv\n",
        e.png_dir.c_str());
  }
  std::printf(
      "paper: 49/50 single-item checkouts (Table II), 46/50 items in cluttered scenes (Table "
      "III)\n");
  std::printf("wall time %.1f s (%zu lane%s)\n", wall, lanes.size(), lanes.size() == 1 ? "" : "s");
  for (const CheckoutLane& lane : lanes) {
    const nlohmann::json ops = nlohmann::json::parse(lane.driver->status_json())
                                   .value("op_wall_ms", nlohmann::json::object());
    for (const auto& [op, t] : ops.items()) {
      stages["driver " + op].first += t.value("ms", 0.0);
      stages["driver " + op].second += t.value("calls", 0);
    }
  }
  std::printf("per stage (wall, all trials):       total s   calls   ms/call\n");
  for (const auto& [name, t] : stages)
    std::printf("  %-30s %9.1f %7d %9.1f\n", name.c_str(), t.first / 1000, t.second,
                t.second ? t.first / t.second : 0.0);
  if (!e.json_path.empty()) {
    std::ofstream out(e.json_path);
    if (!out) throw std::runtime_error("cannot write " + e.json_path);
    out << records.dump(1) << '\n';
  }
  return good_items;
}

}  // namespace checkout::robot_sim
