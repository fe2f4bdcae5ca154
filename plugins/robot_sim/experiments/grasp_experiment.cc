#include "grasp_experiment.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "experiment_report.h"
#include "judge.h"

namespace checkout::robot_sim {
namespace {

const char* result_name(int32_t r) {
  switch (r) {
    case CHECKOUT_GRASP_HELD: return "HELD";
    case CHECKOUT_GRASP_MISSED: return "MISSED";
    case CHECKOUT_GRASP_SLIPPED: return "SLIPPED";
    case CHECKOUT_GRASP_TWO_ITEMS: return "TWO_ITEMS";
    case CHECKOUT_GRASP_COLLISION: return "COLLISION";
  }
  return "UNKNOWN";
}

nlohmann::json grasp_json(const checkout_grasp& g) {
  auto v3 = [](const double* p) { return nlohmann::json::array({p[0], p[1], p[2]}); };
  return {{"position", v3(g.pose.position)},
          {"orientation_wxyz", {g.pose.orientation[0], g.pose.orientation[1], g.pose.orientation[2], g.pose.orientation[3]}},
          {"approach", v3(g.approach)},
          {"closing", v3(g.closing)},
          {"spread", g.spread},
          {"grasp_depth", g.grasp_depth},
          {"score", g.score},
          {"collision_free", g.collision_free}};
}

}  // namespace

int run_grasp_experiment(const GraspExperiment& e, host::RobotDriver& driver, host::GraspPlanner& planner) {
  std::map<std::string, Tally> tallies;
  nlohmann::json records = nlohmann::json::array();
  if (!e.png_dir.empty()) std::filesystem::create_directories(e.png_dir);
  ProgressBar bar(static_cast<int>(e.items.size()) * e.trials);
  int done = 0, total_success = 0, disagreements = 0, believed_held = 0;
  std::vector<std::string> disagreement_list;
  std::vector<double> rotations;  // item-in-hand rotation of every lift that raised the item
  const auto wall0 = std::chrono::steady_clock::now();
  for (size_t ii = 0; ii < e.items.size(); ++ii) {
    const std::string& item = e.items[ii];
    Tally& tally = tallies[item];
    for (int trial = 0; trial < e.trials; ++trial) {
      bar.update(done, item + " #" + std::to_string(trial));
      const uint64_t scene_seed = e.seed * 100003 + ii * 1000 + trial;
      driver.reset_scene(nlohmann::json{{"scenario", "single"}, {"seed", scene_seed}, {"items", {item}}}.dump());
      const checkout_depth_frame frame = driver.capture_scene();
      const std::vector<checkout_grasp> grasps = planner.plan(frame, e.top_n);
      nlohmann::json rec{{"item", item}, {"trial", trial}, {"seed", scene_seed}, {"grasps_planned", grasps.size()}};
      nlohmann::json attempts = nlohmann::json::array();
      std::string failure = grasps.empty() ? "NO_GRASP" : "";
      bool success = false;
      for (int a = 0; a < e.attempts && a < static_cast<int>(grasps.size()) && !success; ++a) {
        if (a > 0) {
          // A retry starts from what is on the table now, with a fresh frame.
          driver.capture_scene();
        }
        const checkout_grasp& g = grasps[a];
        nlohmann::json at{{"grasp", grasp_json(g)}};
        const checkout_grasp_outcome o = driver.execute_grasp(g);
        at["execute"] = {{"result", result_name(o.result)}, {"message", o.message}};
        // Believed: what the runner infers from the gripper signals, as in a checkout
        // (the driver's verdict only when it reports no signals).
        const bool signals = driver.has_gripper_signals();
        const checkout_gripper_signals closed =
            signals ? driver.gripper_signals() : checkout_gripper_signals{};
        const bool judged = signals && runner::can_judge(closed);
        int32_t believed_result = o.result;
        if (judged) {
          const runner::GraspVerdict v = runner::judge_closed(closed, g.spread, e.signals);
          believed_result = v.result;
          at["closed"] = {{"result", result_name(v.result)},
                          {"why", v.reason},
                          {"signals", runner::signals_json(closed)}};
        }
        std::string final_result = result_name(believed_result);
        // Lifted when the driver reports the grasp closed on the item, as before the
        // runner's inference was reported here: the true column judges the grasp
        // whatever the runner would have believed.
        if (o.result == CHECKOUT_GRASP_HELD) {
          const checkout_grasp_outcome l = driver.lift();
          at["lift"] = {{"result", result_name(l.result)}, {"message", l.message}};
          int32_t lifted = l.result;
          if (judged && believed_result != CHECKOUT_GRASP_HELD) {
            lifted = believed_result;
          } else if (judged) {
            const checkout_gripper_signals s = driver.gripper_signals();
            const runner::GraspVerdict v = runner::judge_holding(s, closed, e.signals);
            lifted = v.result;
            at["held"] = {{"result", result_name(v.result)},
                          {"why", v.reason},
                          {"signals", runner::signals_json(s)}};
          }
          final_result = result_name(lifted);
        }
        const nlohmann::json status = nlohmann::json::parse(driver.status_json());
        at["status"] = status;
        // Believed: the runner's inference. True: the simulator's judge of the lift.
        const bool believed = final_result == "HELD";
        const nlohmann::json truth = status.contains("truth") ? status["truth"].value("lift", nlohmann::json()) : nlohmann::json();
        const std::string true_result = truth.is_object() ? truth["outcome"].get<std::string>() : "NOT_LIFTED";
        success = true_result == "HELD" && truth["item"] == item;
        at["believed"] = final_result;
        at["true"] = true_result;
        if (truth.is_object() && truth["item"] == item && truth["rise_m"].get<double>() > 0.05)
          rotations.push_back(truth["rotation_deg"].get<double>());
        if (believed != success) {
          ++disagreements;
          disagreement_list.push_back(item + " #" + std::to_string(trial) + ": believed " + final_result + ", true " +
                                      true_result);
        }
        believed_held += believed;
        failure = success ? "" : (true_result == "NOT_LIFTED" ? final_result : true_result);
        if (!e.png_dir.empty() && a == 0) {
          char name[512];
          std::snprintf(name, sizeof(name), "%s/%s_%03d.png", e.png_dir.c_str(), item.c_str(), trial);
          write_grasp_png(name, frame, &g, item + " #" + std::to_string(trial) + ": " + final_result);
        }
        attempts.push_back(at);
        if (!success && a + 1 < e.attempts) {
          // Put down whatever came up before the next attempt.
          if (status.contains("held") && status["held"].is_object()) driver.place_back();
        }
      }
      if (grasps.empty() && !e.png_dir.empty()) {
        char name[512];
        std::snprintf(name, sizeof(name), "%s/%s_%03d.png", e.png_dir.c_str(), item.c_str(), trial);
        write_grasp_png(name, frame, nullptr, item + " #" + std::to_string(trial) + ": no grasp");
      }
      rec["attempts"] = attempts;
      rec["success"] = success;
      rec["failure"] = failure;
      rec["sim_time_s"] = nlohmann::json::parse(driver.status_json())["sim_time_s"];
      records.push_back(rec);
      ++tally.trials;
      if (success) {
        ++tally.successes;
        ++total_success;
      } else {
        ++tally.failures[failure];
      }
      ++done;
    }
  }
  bar.update(done, "done");
  bar.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  print_table(stdout,
              "Grasp success (Table I protocol: single item, random pose, best grasp, lift 20 cm, hold 1 s; true "
              "outcome = the simulator's judge)" +
                  (e.title.empty() ? std::string() : "\n" + e.title),
              e.items, tallies);
  std::printf(
      "believed HELD (runner's inference from gripper signals) %d, true HELD (judge) %d, "
      "disagreements %d\n",
      believed_held, total_success, disagreements);
  for (const std::string& d : disagreement_list) std::printf("  disagree: %s\n", d.c_str());
  if (!rotations.empty()) {
    std::sort(rotations.begin(), rotations.end());
    auto q = [&](double f) { return rotations[static_cast<size_t>(f * (rotations.size() - 1))]; };
    int over = 0;
    for (double r : rotations) over += r > kMaxHeldRotationDeg;
    std::printf("item-in-hand rotation over lift+hold (%zu lifts that raised the item): median %.2f, 90%% %.2f, "
                "max %.1f deg; %d over %.0f deg\n",
                rotations.size(), q(0.5), q(0.9), rotations.back(), over, kMaxHeldRotationDeg);
  }
  std::printf("paper (Klingbeil et al. 2011, Table I): 91.6 +- 4.1 %% on 6 novel objects, 20 trials each\n");
  std::printf("wall time %.1f s for %d trials\n", wall, done);
  if (!e.json_path.empty()) {
    std::ofstream out(e.json_path);
    if (!out) throw std::runtime_error("cannot write " + e.json_path);
    out << records.dump(1) << '\n';
  }
  return total_success;
}

}  // namespace checkout::robot_sim
