// checkout-sim: experiments on the simulated cell with the real plugins, loaded
// through the server's plugin host.
//   checkout-sim grasp --item NAME|all --trials N --seed S [--json F] [--png-dir D]
//   checkout-sim checkout --scenario single|cluttered|very-cluttered --trials N --seed S
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "catalogue.h"
#include "experiment_report.h"
#include "grasp_experiment.h"
#include "plugin_host/plugin_host.h"
#ifdef CHECKOUT_SIM_HAS_RUNNER
#include <unistd.h>

#include "app/config.h"
#include "checkout/checkout_runner.h"
#include "checkout/journal.h"
#include "checkout_experiment.h"
#include "ledger/ledger.h"
#endif

namespace {

// The evaluation seed: every reported table runs on it (--eval), nobody tunes on
// it, and --seed refuses it. Chosen before any result was seen on it (issue 10).
// Its scene seeds are kEvalSeed * 100003 + item * 1000 + trial (grasp) and
// kEvalSeed * 100003 + trial (checkout), disjoint from any other base seed's.
constexpr uint64_t kEvalSeed = 9001;

void usage() {
  std::fprintf(stderr,
               "usage: checkout-sim grasp --item NAME|all [--trials N] [--seed S | --eval] [--attempts K]\n"
               "                          [--json FILE] [--png-dir DIR]\n"
               "       checkout-sim checkout --scenario single|cluttered|very-cluttered [--trials N]\n"
               "                          [--seed S | --eval] [--json FILE] [--png-dir DIR] [--ledger FILE]\n"
               "                          [--reader NAME] [--reader-config JSON] [--runner-config JSON] [--lanes N]\n"
               "       checkout-sim snapshot --item NAME [--seed S] --png-dir DIR   (depth + colour views)\n"
               "       common: [--plugins DIR] [--planner NAME] [--planner-config JSON]\n"
               "               [--driver-config JSON] [--catalogue main|novel] [--contact-scale X] [--realtime]\n"
               "  --seed S   work/tuning seed (default 1); --eval runs on the evaluation seed %llu\n"
               "  --catalogue novel: the objects never used while tuning (Table I's novel row)\n"
               "  --contact-scale X: torsional/rolling friction times X (sensitivity: 0.5, 2)\n"
               "  --realtime: pace the simulated robot to the wall clock (demos); results are the same\n"
               "  --runner-config JSON: over the runner's defaults as checkoutd's config \"runner\" section\n"
               "             (e.g. '{\"signals\":{\"hold_safety\":2}}'; the same fields and errors)\n"
               "  --lanes N: simulated cells running trials side by side (default: the cores, at most 4);\n"
               "             every trial ends the same on any lane\n",
               static_cast<unsigned long long>(kEvalSeed));
}

struct Args {
  std::string command;
  std::map<std::string, std::string> opt;
};

// Options without a value.
const std::vector<std::string> kFlags = {"eval", "realtime"};

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw std::invalid_argument("missing subcommand");
  a.command = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    if (k.rfind("--", 0) == 0 && std::find(kFlags.begin(), kFlags.end(), k.substr(2)) != kFlags.end()) {
      a.opt[k.substr(2)] = "1";
      continue;
    }
    if (k.rfind("--", 0) != 0 || i + 1 >= argc) throw std::invalid_argument("bad argument '" + k + "'");
    a.opt[k.substr(2)] = argv[++i];
  }
  return a;
}

double to_double(const std::map<std::string, std::string>& o, const std::string& k, double def) {
  const auto it = o.find(k);
  if (it == o.end()) return def;
  try {
    size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used != it->second.size()) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw std::invalid_argument("--" + k + " needs a number, got '" + it->second + "'");
  }
}

int to_int(const std::map<std::string, std::string>& o, const std::string& k, int def) {
  const auto it = o.find(k);
  if (it == o.end()) return def;
  try {
    size_t used = 0;
    const int v = std::stoi(it->second, &used);
    if (used != it->second.size() || v < 0) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw std::invalid_argument("--" + k + " needs a non-negative integer, got '" + it->second + "'");
  }
}

std::string get(const std::map<std::string, std::string>& o, const std::string& k, const std::string& def) {
  const auto it = o.find(k);
  return it == o.end() ? def : it->second;
}

void write_rgb(const std::string& path, const checkout_color_image& img) {
  const cv::Mat rgb(static_cast<int>(img.height), static_cast<int>(img.width), CV_8UC3,
                    const_cast<uint8_t*>(img.data), img.stride);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(path, bgr)) throw std::runtime_error("cannot write " + path);
}

// One item: the depth frame with the planner's best grasp, then the colour camera's
// views of one scan (wrist 0..330 deg in 30 deg steps, then flipped), as PNGs.
void snapshot(const std::string& item, uint64_t seed, const std::string& dir, checkout::host::RobotDriver& driver,
              checkout::host::GraspPlanner& planner) {
  std::filesystem::create_directories(dir);
  driver.reset_scene(nlohmann::json{{"scenario", "single"}, {"seed", seed}, {"items", {item}}}.dump());
  const checkout_depth_frame frame = driver.capture_scene();
  const auto grasps = planner.plan(frame, 4);
  if (grasps.empty()) throw std::runtime_error("snapshot: the planner found no grasp");
  const checkout_grasp_outcome o = driver.execute_grasp(grasps[0]);
  const checkout_grasp_outcome l = o.result == CHECKOUT_GRASP_HELD ? driver.lift() : o;
  checkout::robot_sim::write_grasp_png(dir + "/" + item + "_depth.png", frame, &grasps[0], item + ": " + l.message);
  std::printf("grasp: %s / %s\n", o.message, l.message);
  if (l.result != CHECKOUT_GRASP_HELD) return;
  for (int step = 0; step < 24; ++step) {
    const double angle = (step % 12) * 30 * M_PI / 180;
    const bool flip = step >= 12;
    checkout_grasp_outcome held{};
    const checkout_color_image img = driver.present(angle, flip, &held);
    char name[64];
    std::snprintf(name, sizeof(name), "_wrist%03d%s.png", static_cast<int>(std::lround(angle * 57.2958)), flip ? "_flipped" : "");
    write_rgb(dir + "/" + item + name, img);
    std::printf("%s: %s\n", name + 1, held.message);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace checkout;
  try {
    const Args a = parse(argc, argv);
    static const std::vector<std::string> known = {"item", "trials", "seed", "attempts", "json", "png-dir",
                                                   "plugins", "planner", "planner-config", "driver-config",
                                                   "scenario", "ledger", "reader", "reader-config", "eval",
                                                   "catalogue", "contact-scale", "realtime", "lanes",
                                                   "runner-config"};
    for (const auto& [k, v] : a.opt)
      if (std::find(known.begin(), known.end(), k) == known.end()) throw std::invalid_argument("unknown option --" + k);
    if (a.command != "grasp" && a.command != "checkout" && a.command != "snapshot")
      throw std::invalid_argument("unknown subcommand '" + a.command + "'");
    host::PluginHost host({get(a.opt, "plugins", CHECKOUT_PLUGIN_DIR)});
    const bool eval = a.opt.count("eval") > 0;
    if (eval && a.opt.count("seed")) throw std::invalid_argument("--eval and --seed exclude each other");
    const uint64_t seed = eval ? kEvalSeed : static_cast<uint64_t>(to_int(a.opt, "seed", 1));
    if (!eval && seed == kEvalSeed)
      throw std::invalid_argument("seed " + std::to_string(kEvalSeed) +
                                  " is the evaluation seed: run it with --eval, never tune on it");
    const std::string catalogue = get(a.opt, "catalogue", "main");
    if (catalogue != "main" && catalogue != "novel")
      throw std::invalid_argument("--catalogue must be main or novel, got '" + catalogue + "'");
    const std::string items_path = catalogue == "main" ? robot_sim::Catalogue::default_path() : CHECKOUT_ROBOT_SIM_NOVEL_ITEMS;
    const double contact_scale = to_double(a.opt, "contact-scale", 1.0);
    nlohmann::json driver_json;
    try {
      driver_json = nlohmann::json::parse(get(a.opt, "driver-config", "{}"));
    } catch (const std::exception& ex) {
      throw std::invalid_argument(std::string("--driver-config is not JSON: ") + ex.what());
    }
    if (!driver_json.is_object()) throw std::invalid_argument("--driver-config must be a JSON object");
    if (!driver_json.contains("noise_seed")) driver_json["noise_seed"] = seed;
    if (!driver_json.contains("items")) driver_json["items"] = items_path;
    if (a.opt.count("contact-scale")) driver_json["contact_scale"] = contact_scale;
    if (a.opt.count("realtime")) driver_json["realtime"] = true;
    const std::string driver_cfg = driver_json.dump();
    const std::string title = std::string(eval ? "EVALUATION seed " : "work seed ") + std::to_string(seed) +
                              ", catalogue " + catalogue + ", contact scale " +
                              std::to_string(driver_json.value("contact_scale", 1.0)).substr(0, 4) +
                              ", planner-config " + get(a.opt, "planner-config", "{}");
    std::fprintf(stderr, "checkout-sim: %s\n", title.c_str());
    host::RobotDriver driver(host.load("robot_sim", CHECKOUT_KIND_ROBOT_DRIVER), driver_cfg);
    host::GraspPlanner planner(host.load(get(a.opt, "planner", "grasp_klingbeil"), CHECKOUT_KIND_GRASP_PLANNER),
                               get(a.opt, "planner-config", "{}"));
    if (a.command == "snapshot") {
      if (!a.opt.count("item") || !a.opt.count("png-dir")) throw std::invalid_argument("snapshot needs --item and --png-dir");
      snapshot(a.opt.at("item"), seed, a.opt.at("png-dir"), driver, planner);
      return 0;
    }
    if (a.command == "checkout") {
#ifdef CHECKOUT_SIM_HAS_RUNNER
      robot_sim::CheckoutExperiment ce;
      ce.scenario = get(a.opt, "scenario", "single");
      ce.trials = to_int(a.opt, "trials", 50);
      ce.seed = seed;
      ce.title = title;
      ce.json_path = get(a.opt, "json", "");
      ce.png_dir = get(a.opt, "png-dir", "");
      ce.ledger_path = get(a.opt, "ledger", (std::filesystem::temp_directory_path() /
                                             ("checkout-sim-" + std::to_string(getpid()) + ".sqlite")).string());
      const int lanes = to_int(a.opt, "lanes", static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u)));
      if (lanes < 1 || lanes > 16) throw std::invalid_argument("--lanes must be 1..16");
      ledger::Ledger ledger(ce.ledger_path);
      const robot_sim::Catalogue cat = robot_sim::Catalogue::load(driver_json["items"].get<std::string>());
      for (const auto& it : cat.items()) {
        ledger::Product p{it.gtin14, it.display_name, it.price_cents, "USD", std::nullopt};
        if (it.pack_mm[0] > 0) p.pack_mm = {it.pack_mm[0], it.pack_mm[1], it.pack_mm[2]};
        ledger.upsert_product(p);
      }
      runner::Journal journal(ledger, nullptr);
      runner::RunnerConfig rc;
      rc.wait_on_needs_attention = false;
      rc.currency = "USD";
      rc.artifacts_root = ce.png_dir;
      if (a.opt.count("runner-config")) {
        // checkoutd's own reader of its config's "runner" section, so that a setting
        // tried here is spelled, bounded and refused exactly as in a deployment.
        nlohmann::json rj;
        try {
          rj = nlohmann::json::parse(a.opt.at("runner-config"));
        } catch (const std::exception& ex) {
          throw std::invalid_argument(std::string("--runner-config is not JSON: ") + ex.what());
        }
        app::Config server;
        server.runner = rc;
        try {
          app::apply_config_json(server, nlohmann::json{{"runner", rj}}, "--runner-config");
        } catch (const app::ConfigError& ex) {
          throw std::invalid_argument(ex.what());
        }
        rc = server.runner;
        ce.title += ", runner-config " + rj.dump();
      }
      // One simulated cell per lane: its own driver, planner, reader and runner.
      std::vector<std::unique_ptr<host::RobotDriver>> drivers;
      std::vector<std::unique_ptr<host::GraspPlanner>> planners;
      std::vector<std::unique_ptr<host::BarcodeReader>> readers;
      std::vector<std::unique_ptr<runner::CheckoutRunner>> runners;
      std::vector<robot_sim::CheckoutLane> cells;
      for (int l = 0; l < lanes; ++l) {
        host::RobotDriver* d = &driver;
        host::GraspPlanner* p = &planner;
        if (l > 0) {
          d = drivers.emplace_back(std::make_unique<host::RobotDriver>(host.load("robot_sim", CHECKOUT_KIND_ROBOT_DRIVER),
                                                                       driver_cfg)).get();
          p = planners.emplace_back(std::make_unique<host::GraspPlanner>(
                                        host.load(get(a.opt, "planner", "grasp_klingbeil"), CHECKOUT_KIND_GRASP_PLANNER),
                                        get(a.opt, "planner-config", "{}"))).get();
        }
        host::BarcodeReader* r = readers.emplace_back(std::make_unique<host::BarcodeReader>(
                                     host.load(get(a.opt, "reader", "barcode_retail"), CHECKOUT_KIND_BARCODE_READER),
                                     get(a.opt, "reader-config", "{}"))).get();
        runner::CheckoutRunner* run =
            runners.emplace_back(std::make_unique<runner::CheckoutRunner>(journal, runner::RunnerPlugins{*d, *p, *r}, rc))
                .get();
        cells.push_back({run, d});
      }
      robot_sim::run_checkout_experiment(ce, ledger, cells);
      std::fprintf(stderr, "ledger: %s\n", ce.ledger_path.c_str());
      return 0;
#else
      throw std::invalid_argument("checkout: built without the server's checkout runner");
#endif
    }
    robot_sim::GraspExperiment e;
    const std::string item = get(a.opt, "item", "all");
    const robot_sim::Catalogue cat = robot_sim::Catalogue::load(driver_json["items"].get<std::string>());
    if (item == "all") {
      for (const auto& it : cat.items()) e.items.push_back(it.name);
    } else {
      cat.find(item);
      e.items.push_back(item);
    }
    e.trials = to_int(a.opt, "trials", 20);
    e.seed = seed;
    e.title = title;
    e.attempts = std::max(1, to_int(a.opt, "attempts", 1));
    e.json_path = get(a.opt, "json", "");
    e.png_dir = get(a.opt, "png-dir", "");
    robot_sim::run_grasp_experiment(e, driver, planner);
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "checkout-sim: %s\n", e.what());
    usage();
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "checkout-sim: %s\n", e.what());
    return 1;
  }
}
