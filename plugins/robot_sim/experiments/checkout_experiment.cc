#include "checkout_experiment.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "experiment_report.h"

namespace checkout::robot_sim {

int run_checkout_experiment(const CheckoutExperiment& e, ledger::Ledger& ledger, runner::CheckoutRunner& runner,
                            host::RobotDriver& driver) {
  std::map<std::string, Tally> tallies;
  std::vector<std::string> rows;
  nlohmann::json records = nlohmann::json::array();
  ProgressBar bar(e.trials);
  int good_items = 0, total_items = 0, good_trials = 0, believed_ok = 0, disagreements = 0, false_clear = 0;
  std::vector<std::string> disagreement_list;
  FailureIndex why;
  const auto wall0 = std::chrono::steady_clock::now();
  // Per stage, wall ms and calls: the driver's own operations (its status_json's
  // op_wall_ms), the planner and the reader from the runner's events.
  std::map<std::string, std::pair<double, int>> stages;
  for (int trial = 0; trial < e.trials; ++trial) {
    bar.update(trial, e.scenario + " #" + std::to_string(trial));
    const uint64_t scene_seed = e.seed * 100003 + trial;
    const nlohmann::json scene{{"scenario", e.scenario}, {"seed", scene_seed}};
    driver.reset_scene(scene.dump());
    const nlohmann::json before = nlohmann::json::parse(driver.status_json());
    const std::string id = ledger.create_checkout("sim", scene, "USD", std::nullopt, "");
    runner::RunControl control;
    const runner::RunResult rr = runner.run(id, control);
    const nlohmann::json after = nlohmann::json::parse(driver.status_json());
    std::multiset<std::string> scanned;
    std::map<int64_t, std::string> line_gtin;
    std::set<int64_t> voided;
    for (const auto& l : ledger.line_items(id)) {
      if (l.voids_line) voided.insert(*l.voids_line);
      else line_gtin[l.line_no] = l.gtin14;
    }
    for (const auto& [line, gtin] : line_gtin)
      if (!voided.count(line)) scanned.insert(gtin);
    // Believed: the runner's own record, lines it sold and "item.bagged" events.
    std::multiset<std::string> believed_bagged;
    for (const auto& ev : ledger.events(id, 0, 100000)) {
      if (ev.type == "grasp.planned" && ev.payload.contains("timing")) {
        const nlohmann::json t = ev.payload["timing"].value("timings_ms", nlohmann::json::object());
        stages["planner"].first += t.value("total", 0.0);
        ++stages["planner"].second;
      }
      if (ev.type == "scan.view" && ev.payload.contains("report") &&
          ev.payload["report"].is_object()) {
        const nlohmann::json t = ev.payload["report"].value("timing_ms", nlohmann::json::object());
        stages["reader"].first += t.value("total", 0.0);
        ++stages["reader"].second;
      }
      if (ev.type == "item.bagged" && ev.payload.contains("line_no")) {
        const int64_t line = ev.payload["line_no"].get<int64_t>();
        if (line_gtin.count(line) && !voided.count(line)) believed_bagged.insert(line_gtin[line]);
      }
    }
    std::multiset<std::string> bagged(after["bagged_items"].begin(), after["bagged_items"].end());
    nlohmann::json items = nlohmann::json::array();
    int ok = 0;
    std::set<std::string> scene_gtins;
    for (const auto& it : before["on_table"]) {
      const std::string name = it["name"], gtin = it["gtin"];
      scene_gtins.insert(gtin);
      const bool in_bag = bagged.count(name) > 0, read = scanned.count(gtin) > 0;
      if (in_bag) bagged.erase(bagged.find(name));
      if (read) scanned.erase(scanned.find(gtin));
      const bool success = in_bag && read;
      const bool believed = believed_bagged.count(gtin) > 0;
      if (believed) believed_bagged.erase(believed_bagged.find(gtin));
      ok += success;
      believed_ok += believed;
      if (believed != success) {
        ++disagreements;
        disagreement_list.push_back(e.scenario + " #" + std::to_string(trial) + " " + name + ": believed " +
                                    (believed ? "bagged" : "not bagged") + ", true " +
                                    (success ? "bagged and charged" : in_bag ? "bagged, not charged" : "not bagged"));
      }
      items.push_back({{"name", name}, {"gtin", gtin}, {"bagged", in_bag}, {"scanned", read}, {"success", success},
                       {"believed", believed}});
      if (e.scenario == "single") {
        Tally& t = tallies[name];
        if (t.trials == 0) rows.push_back(name);
        ++t.trials;
        t.successes += success;
        if (!success) ++t.failures[!in_bag ? (rr.state == "completed" ? "NOT_BAGGED" : rr.state) : "NOT_SCANNED"];
      }
    }
    nlohmann::json failures = nlohmann::json::array();
    for (const auto& f : ledger.failures(id)) failures.push_back({{"kind", f.kind}, {"message", f.message}});
    const int n_items = static_cast<int>(before["on_table"].size());
    if (e.scenario != "single") {
      const std::string row = "scene " + std::to_string(trial + 1) + " (" + std::to_string(n_items) + ")";
      rows.push_back(row);
      Tally& t = tallies[row];
      t.trials = n_items;
      t.successes = ok;
      for (const auto& f : failures) ++t.failures[f["kind"].get<std::string>()];
    }
    // The runner ended "completed" (table clear) while an item was still on the table.
    const bool left = !after["on_table"].empty();
    if (rr.state == "completed" && left) {
      ++false_clear;
      disagreement_list.push_back(e.scenario + " #" + std::to_string(trial) + ": believed table clear, true " +
                                  std::to_string(after["on_table"].size()) + " item(s) left");
    }
    good_items += ok;
    total_items += n_items;
    good_trials += ok == n_items && scanned.empty();
    {
      std::vector<std::string> kinds;
      std::string end = rr.state;
      for (const auto& f : ledger.failures(id)) {
        kinds.push_back(f.kind);
        if (f.needs_attention) end = rr.state + " (" + f.kind + ")";
      }
      if (rr.state == "completed" && ok < n_items) end = "completed, items missing";
      why.add(e.scenario + " #" + std::to_string(trial), kinds, end, ok == n_items && scanned.empty(),
              e.png_dir.empty() ? "" : (std::filesystem::path(e.png_dir) / id).string());
    }
    records.push_back({{"trial", trial},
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
                       {"sim_time_s", after["sim_time_s"]},
                       {"believed_table_clear", rr.state == "completed"},
                       {"true_left_on_table", after["on_table"]},
                       {"physics_use", after.value("physics_use", nlohmann::json())}});
  }
  bar.update(e.trials, "done");
  bar.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  print_table(stdout,
              "Checkout success (" + e.scenario + "): grasped, barcode read, in the bag (true outcome)" +
                  (e.title.empty() ? std::string() : "\n" + e.title),
              rows, tallies);
  std::printf("items %d/%d, trials fully right %d/%d\n", good_items, total_items, good_trials, e.trials);
  std::printf("believed bagged (runner) %d, true bagged and charged (simulator) %d, item disagreements %d, "
              "believed-clear-but-not %d\n",
              believed_ok, good_items, disagreements, false_clear);
  for (const std::string& d : disagreement_list) std::printf("  disagree: %s\n", d.c_str());
  why.print(stdout);
  if (!e.png_dir.empty()) {
    try {
      why.write_links(e.png_dir);
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "warning: the failure index was not written: %s\n", ex.what());
    }
    std::printf("pictures per failure class and per end (grasp overlays, unread colour views): %s/failures/, "
                "index.tsv\n",
                e.png_dir.c_str());
  }
  std::printf("paper: 49/50 single-item checkouts (Table II), 46/50 items in cluttered scenes (Table III)\n");
  std::printf("wall time %.1f s\n", wall);
  const nlohmann::json ops =
      nlohmann::json::parse(driver.status_json()).value("op_wall_ms", nlohmann::json::object());
  for (const auto& [op, t] : ops.items())
    stages["driver " + op] = {t.value("ms", 0.0), t.value("calls", 0)};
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
