#include "app/config.h"

#include <fstream>
#include <set>


namespace checkout::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Typed field readers that name the field on error: "<source>: <path>: expected ...".
struct Reader {
  const std::string& source;

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw ConfigError(source + ": " + path + ": " + what);
  }
  void only_keys(const json& j, const std::string& path, std::set<std::string> allowed) const {
    if (!j.is_object()) fail(path.empty() ? "(top level)" : path, "expected an object");
    for (const auto& [k, v] : j.items())
      if (!allowed.count(k)) fail(path.empty() ? k : path + "." + k, "unknown field");
  }
  std::string str(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string, got " + std::string(v.type_name()));
    return v.get<std::string>();
  }
  int64_t integer(const json& v, const std::string& path, int64_t lo, int64_t hi) const {
    if (!v.is_number_integer()) fail(path, "expected an integer, got " + std::string(v.type_name()));
    const int64_t x = v.get<int64_t>();
    if (x < lo || x > hi) fail(path, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
    return x;
  }
  double number(const json& v, const std::string& path, double lo, double hi) const {
    if (!v.is_number()) fail(path, "expected a number, got " + std::string(v.type_name()));
    const double x = v.get<double>();
    if (!(x >= lo && x <= hi)) fail(path, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
    return x;
  }
  bool boolean(const json& v, const std::string& path) const {
    if (!v.is_boolean()) fail(path, "expected true or false, got " + std::string(v.type_name()));
    return v.get<bool>();
  }
  // A role's plugin: NAME or {"name", "config", "process", "timeout_ms"}; the
  // robot driver and grasp planner run isolated unless told otherwise.
  runner::PluginChoice plugin(const json& v, const std::string& path) const {
    const bool role_isolated = path.ends_with("robot_driver") || path.ends_with("grasp_planner");
    if (v.is_string()) return {v.get<std::string>(), json::object(), role_isolated};
    only_keys(v, path, {"name", "config", "process", "timeout_ms"});
    if (!v.contains("name")) fail(path + ".name", "missing");
    runner::PluginChoice c{str(v["name"], path + ".name"), json::object(), role_isolated};
    if (v.contains("config")) {
      if (!v["config"].is_object()) fail(path + ".config", "expected an object");
      c.config = v["config"];
    }
    if (v.contains("process")) {
      const std::string p = str(v["process"], path + ".process");
      if (p != "isolated" && p != "in_process")
        fail(path + ".process", "expected \"isolated\" or \"in_process\"");
      c.isolated = p == "isolated";
    }
    if (v.contains("timeout_ms")) {
      const json& t = v["timeout_ms"];
      const std::string tp = path + ".timeout_ms";
      if (t.is_number()) {
        c.default_timeout_ms = static_cast<int>(integer(t, tp, 1, 3600000));
      } else if (t.is_object()) {
        static const std::set<std::string> kOps = {
            "create",      "capture_scene", "execute_grasp", "lift",        "present",
            "place_back",  "drop_in_bag",   "table_empty",   "gripper_signals", "reset_scene",
            "status_json", "plan",          "read",          "default"};
        for (const auto& [op, ms] : t.items()) {
          if (!kOps.count(op))
            fail(tp + "." + op,
                 "unknown operation (known: create, capture_scene, execute_grasp, lift, present, "
                 "place_back, drop_in_bag, table_empty, gripper_signals, reset_scene, status_json, "
                 "plan, read, default)");
          const int x = static_cast<int>(integer(ms, tp + "." + op, 1, 3600000));
          (op == "default" ? c.default_timeout_ms : c.timeout_ms[op]) = x;
        }
      } else {
        fail(tp, "expected milliseconds or an object of milliseconds per operation");
      }
      if (!c.isolated)
        fail(tp, "only an isolated plugin has deadlines (set \"process\": \"isolated\")");
    }
    return c;
  }
};

void parse_listen(Config& c, const std::string& value, const std::string& where) {
  const auto colon = value.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == value.size())
    throw ConfigError(where + ": expected HOST:PORT, got '" + value + "'");
  const std::string port = value.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoi(port) > 65535)
    throw ConfigError(where + ": bad port '" + port + "' in '" + value + "'");
  c.listen_host = value.substr(0, colon);
  if (c.listen_host.size() > 2 && c.listen_host.front() == '[' && c.listen_host.back() == ']')
    c.listen_host = c.listen_host.substr(1, c.listen_host.size() - 2);
  c.listen_port = static_cast<uint16_t>(std::stoi(port));
}

http::Token parse_token(const std::string& spec, const std::string& where) {
  // NAME:ROLE:SECRET (the secret may itself contain ':')
  const auto a = spec.find(':');
  const auto b = a == std::string::npos ? a : spec.find(':', a + 1);
  if (b == std::string::npos) throw ConfigError(where + ": expected NAME:ROLE:SECRET");
  try {
    return http::Token{spec.substr(0, a), spec.substr(b + 1), http::parse_role(spec.substr(a + 1, b - a - 1))};
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where + ": " + e.what());
  }
}

std::vector<runner::LaneConfig> numbered_lanes(int n, const runner::LaneConfig& proto) {
  std::vector<runner::LaneConfig> lanes;
  for (int i = 1; i <= n; ++i) {
    auto l = proto;
    l.name = "lane-" + std::to_string(i);
    lanes.push_back(l);
  }
  return lanes;
}

}  // namespace

Config default_config(const fs::path& argv0) {
  Config c;
  std::error_code ec;
  fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (ec) exe = fs::absolute(argv0);
  const fs::path prefix = exe.parent_path().parent_path();
  // Build tree: build/bin/checkoutd + build/plugins; install tree: PREFIX/bin +
  // PREFIX/lib/checkoutd/plugins + PREFIX/share/checkoutd/web.
  for (const fs::path& d : {prefix / "plugins", prefix / "lib" / "checkoutd" / "plugins"})
    if (fs::is_directory(d, ec)) c.plugin_dirs.push_back(d);
  if (fs::is_directory(prefix / "share" / "checkoutd" / "web", ec))
    c.web_root = prefix / "share" / "checkoutd" / "web";
  else if (fs::is_directory(fs::path(CHECKOUT_SOURCE_DIR) / "web", ec))
    c.web_root = fs::path(CHECKOUT_SOURCE_DIR) / "web";
  runner::LaneConfig lane;
  lane.robot_driver.isolated = lane.grasp_planner.isolated = true;
  c.lanes = numbered_lanes(1, lane);
  return c;
}

void apply_config_json(Config& c, const json& j, const std::string& source) {
  Reader r{source};
  r.only_keys(j, "", {"listen", "ledger", "catalogue", "currency", "plugin_dirs", "plugins", "lanes", "tokens",
                      "web_root", "artifacts_dir", "limits", "runner", "log_level", "io_threads",
                      "handler_threads", "replication"});
  if (j.contains("listen")) parse_listen(c, r.str(j["listen"], "listen"), source + ": listen");
  if (j.contains("ledger")) c.ledger = r.str(j["ledger"], "ledger");
  if (j.contains("catalogue")) c.catalogue = fs::path(r.str(j["catalogue"], "catalogue"));
  if (j.contains("currency")) {
    c.currency = r.str(j["currency"], "currency");
    if (c.currency.size() != 3) r.fail("currency", "expected a 3-letter ISO 4217 code");
  }
  if (j.contains("web_root")) c.web_root = r.str(j["web_root"], "web_root");
  if (j.contains("artifacts_dir")) c.artifacts_dir = r.str(j["artifacts_dir"], "artifacts_dir");
  if (j.contains("log_level")) {
    c.log_level = r.str(j["log_level"], "log_level");
    if (c.log_level != "debug" && c.log_level != "info" && c.log_level != "warning" && c.log_level != "error")
      r.fail("log_level", "expected debug, info, warning or error");
  }
  if (j.contains("replication")) {
    try {
      c.replication = replication::parse_settings(j["replication"]);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(source + ": replication." + e.what());
    }
  }
  if (j.contains("io_threads")) c.io_threads = r.integer(j["io_threads"], "io_threads", 1, 64);
  if (j.contains("handler_threads")) c.handler_threads = r.integer(j["handler_threads"], "handler_threads", 1, 64);
  if (j.contains("plugin_dirs")) {
    if (!j["plugin_dirs"].is_array()) r.fail("plugin_dirs", "expected an array of folders");
    c.plugin_dirs.clear();
    for (size_t i = 0; i < j["plugin_dirs"].size(); ++i)
      c.plugin_dirs.push_back(r.str(j["plugin_dirs"][i], "plugin_dirs[" + std::to_string(i) + "]"));
  }
  runner::LaneConfig proto = c.lanes.empty() ? runner::LaneConfig{} : c.lanes.front();
  if (j.contains("plugins")) {
    const json& p = j["plugins"];
    r.only_keys(p, "plugins", {"robot_driver", "grasp_planner", "barcode_reader"});
    if (p.contains("robot_driver")) proto.robot_driver = r.plugin(p["robot_driver"], "plugins.robot_driver");
    if (p.contains("grasp_planner")) proto.grasp_planner = r.plugin(p["grasp_planner"], "plugins.grasp_planner");
    if (p.contains("barcode_reader")) proto.barcode_reader = r.plugin(p["barcode_reader"], "plugins.barcode_reader");
    for (auto& l : c.lanes) {
      l.robot_driver = proto.robot_driver;
      l.grasp_planner = proto.grasp_planner;
      l.barcode_reader = proto.barcode_reader;
    }
  }
  if (j.contains("lanes")) {
    const json& lanes = j["lanes"];
    if (lanes.is_number()) {
      c.lanes = numbered_lanes(static_cast<int>(r.integer(lanes, "lanes", 1, 16)), proto);
    } else if (lanes.is_array()) {
      c.lanes.clear();
      std::set<std::string> names;
      for (size_t i = 0; i < lanes.size(); ++i) {
        const std::string path = "lanes[" + std::to_string(i) + "]";
        r.only_keys(lanes[i], path, {"name", "robot_driver", "grasp_planner", "barcode_reader"});
        auto l = proto;
        if (!lanes[i].contains("name")) r.fail(path + ".name", "missing");
        l.name = r.str(lanes[i]["name"], path + ".name");
        if (l.name.empty() || l.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-_") != std::string::npos)
          r.fail(path + ".name", "use lower-case letters, digits, '-' and '_'");
        if (!names.insert(l.name).second) r.fail(path + ".name", "lane '" + l.name + "' given twice");
        if (lanes[i].contains("robot_driver")) l.robot_driver = r.plugin(lanes[i]["robot_driver"], path + ".robot_driver");
        if (lanes[i].contains("grasp_planner")) l.grasp_planner = r.plugin(lanes[i]["grasp_planner"], path + ".grasp_planner");
        if (lanes[i].contains("barcode_reader"))
          l.barcode_reader = r.plugin(lanes[i]["barcode_reader"], path + ".barcode_reader");
        c.lanes.push_back(l);
      }
      if (c.lanes.empty()) r.fail("lanes", "at least one lane");
    } else {
      r.fail("lanes", "expected a number of lanes or an array of lanes");
    }
  }
  if (j.contains("tokens")) {
    if (!j["tokens"].is_array()) r.fail("tokens", "expected an array");
    c.tokens.clear();
    for (size_t i = 0; i < j["tokens"].size(); ++i) {
      const std::string path = "tokens[" + std::to_string(i) + "]";
      const json& t = j["tokens"][i];
      r.only_keys(t, path, {"name", "role", "secret"});
      for (const char* k : {"name", "role", "secret"})
        if (!t.contains(k)) r.fail(path + "." + k, "missing");
      try {
        c.tokens.push_back({r.str(t["name"], path + ".name"), r.str(t["secret"], path + ".secret"),
                            http::parse_role(r.str(t["role"], path + ".role"))});
      } catch (const std::invalid_argument& e) {
        r.fail(path + ".role", e.what());
      }
    }
  }
  if (j.contains("limits")) {
    const json& l = j["limits"];
    r.only_keys(l, "limits", {"body_bytes", "header_bytes", "websocket_message_bytes", "websocket_queue_events",
                              "max_connections", "max_connections_per_client", "pipeline_depth", "json_depth",
                              "idle_timeout_ms", "write_timeout_ms", "websocket_idle_timeout_ms",
                              "shutdown_grace_ms", "cancel_grace_ms"});
    auto& L = c.limits;
    if (l.contains("body_bytes")) L.body_bytes = r.integer(l["body_bytes"], "limits.body_bytes", 1, 1 << 26);
    if (l.contains("header_bytes")) L.header_bytes = r.integer(l["header_bytes"], "limits.header_bytes", 256, 1 << 20);
    if (l.contains("websocket_message_bytes"))
      L.websocket_message_bytes = r.integer(l["websocket_message_bytes"], "limits.websocket_message_bytes", 16, 1 << 24);
    if (l.contains("websocket_queue_events"))
      L.websocket_queue_events = r.integer(l["websocket_queue_events"], "limits.websocket_queue_events", 1, 1 << 20);
    if (l.contains("max_connections"))
      L.max_connections = r.integer(l["max_connections"], "limits.max_connections", 1, 100000);
    if (l.contains("pipeline_depth")) L.pipeline_depth = r.integer(l["pipeline_depth"], "limits.pipeline_depth", 1, 256);
    if (l.contains("max_connections_per_client"))
      L.max_connections_per_client =
          r.integer(l["max_connections_per_client"], "limits.max_connections_per_client", 1, 100000);
    if (l.contains("json_depth")) L.json_depth = r.integer(l["json_depth"], "limits.json_depth", 1, 256);
    auto ms = [&](const char* key, std::chrono::milliseconds& out) {
      if (l.contains(key)) out = std::chrono::milliseconds(r.integer(l[key], std::string("limits.") + key, 10, 3600000));
    };
    ms("idle_timeout_ms", L.idle_timeout);
    ms("write_timeout_ms", L.write_timeout);
    ms("websocket_idle_timeout_ms", L.websocket_idle_timeout);
    ms("shutdown_grace_ms", L.shutdown_grace);
    ms("cancel_grace_ms", c.cancel_grace);
  }
  if (j.contains("runner")) {
    const json& x = j["runner"];
    r.only_keys(x, "runner",
                {"max_grasp_failures",
                 "max_regrasps",
                 "max_empty_plans",
                 "max_driver_faults",
                 "max_items",
                 "wrist_step_deg",
                 "flip",
                 "flip_step_deg",
                 "tilt",
                 "tilt_step_deg",
                 "confirm_views",
                 "plan_top_n",
                 "tabu_radius_m",
                 "same_item_radius_m",
                 "max_attempts_without_progress",
                 "max_set_aside",
                 "face_pair_tolerance_m",
                 "unread_view_scale",
                 "read_while_moving",
                 "signals",
                 "table_check",
                 "push",
                 "fell"});
    auto& R = c.runner;
    if (x.contains("max_grasp_failures")) R.max_grasp_failures = r.integer(x["max_grasp_failures"], "runner.max_grasp_failures", 1, 100);
    if (x.contains("max_regrasps")) R.max_regrasps = r.integer(x["max_regrasps"], "runner.max_regrasps", 0, 100);
    if (x.contains("max_empty_plans")) R.max_empty_plans = r.integer(x["max_empty_plans"], "runner.max_empty_plans", 0, 100);
    if (x.contains("max_driver_faults")) R.max_driver_faults = r.integer(x["max_driver_faults"], "runner.max_driver_faults", 0, 100);
    if (x.contains("max_items")) R.max_items = r.integer(x["max_items"], "runner.max_items", 1, 10000);
    if (x.contains("wrist_step_deg")) R.wrist_step_deg = r.integer(x["wrist_step_deg"], "runner.wrist_step_deg", 1, 360);
    if (x.contains("flip")) R.flip = r.boolean(x["flip"], "runner.flip");
    if (x.contains("flip_step_deg")) R.flip_step_deg = r.integer(x["flip_step_deg"], "runner.flip_step_deg", 1, 360);
    if (x.contains("tilt")) R.tilt = r.boolean(x["tilt"], "runner.tilt");
    if (x.contains("tilt_step_deg")) R.tilt_step_deg = r.integer(x["tilt_step_deg"], "runner.tilt_step_deg", 1, 360);
    if (x.contains("confirm_views"))
      R.confirm_views = r.integer(x["confirm_views"], "runner.confirm_views", 0, 8);
    if (x.contains("plan_top_n")) R.plan_top_n = r.integer(x["plan_top_n"], "runner.plan_top_n", 1, 256);
    if (x.contains("tabu_radius_m")) R.tabu_radius_m = r.number(x["tabu_radius_m"], "runner.tabu_radius_m", 0, 1);
    if (x.contains("same_item_radius_m"))
      R.same_item_radius_m = r.number(x["same_item_radius_m"], "runner.same_item_radius_m", 0, 1);
    if (x.contains("max_attempts_without_progress"))
      R.max_attempts_without_progress =
          r.integer(x["max_attempts_without_progress"], "runner.max_attempts_without_progress", 1, 1000);
    if (x.contains("max_set_aside"))
      R.max_set_aside = r.integer(x["max_set_aside"], "runner.max_set_aside", 0, 100);
    if (x.contains("face_pair_tolerance_m"))
      R.face_pair_tolerance_m = r.number(x["face_pair_tolerance_m"], "runner.face_pair_tolerance_m", 0, 0.1);
    if (x.contains("unread_view_scale"))
      R.unread_view_scale = r.number(x["unread_view_scale"], "runner.unread_view_scale", 0, 1);
    if (x.contains("read_while_moving"))
      R.read_while_moving = r.boolean(x["read_while_moving"], "runner.read_while_moving");
    if (x.contains("fell")) {
      const json& f = x["fell"];
      r.only_keys(
          f, "runner.fell",
          {"gone_share", "slip_gone_m2", "placed_back_gone_share", "gone_volume_m3",
           "bag_excess_m2", "bag_far_gone_m2", "bag_far_lost_m3", "bag_reach_margin_m", "cell_m"});
      if (f.contains("gone_share")) R.fell.gone_share = r.number(f["gone_share"], "runner.fell.gone_share", 0.05, 2);
      if (f.contains("placed_back_gone_share"))
        R.fell.placed_back_gone_share =
            r.number(f["placed_back_gone_share"], "runner.fell.placed_back_gone_share", 0.05, 2);
      if (f.contains("gone_volume_m3"))
        R.fell.gone_volume_m3 = r.number(f["gone_volume_m3"], "runner.fell.gone_volume_m3", 1e-6, 0.1);
      if (f.contains("slip_gone_m2"))
        R.fell.slip_gone_m2 = r.number(f["slip_gone_m2"], "runner.fell.slip_gone_m2", 1e-5, 0.1);
      if (f.contains("bag_excess_m2"))
        R.fell.bag_excess_m2 = r.number(f["bag_excess_m2"], "runner.fell.bag_excess_m2", 1e-5, 0.1);
      if (f.contains("bag_far_gone_m2"))
        R.fell.bag_far_gone_m2 =
            r.number(f["bag_far_gone_m2"], "runner.fell.bag_far_gone_m2", 1e-5, 0.1);
      if (f.contains("bag_far_lost_m3"))
        R.fell.bag_far_lost_m3 =
            r.number(f["bag_far_lost_m3"], "runner.fell.bag_far_lost_m3", 1e-6, 0.1);
      if (f.contains("bag_reach_margin_m"))
        R.fell.bag_reach_margin_m =
            r.number(f["bag_reach_margin_m"], "runner.fell.bag_reach_margin_m", 0, 0.2);
      if (f.contains("cell_m")) R.fell.cell_m = r.number(f["cell_m"], "runner.fell.cell_m", 0.002, 0.1);
    }
    // Issue 10: thresholds of the grasp-signal inference and the table check;
    // issue 11: the push that separates touching items.
    for (const std::string key : {"signals", "table_check", "push"}) {
      if (!x.contains(key)) continue;
      try {
        if (key == "signals") runner::apply_json(x[key], R.signals);
        else if (key == "table_check") runner::apply_json(x[key], R.table_check);
        else runner::apply_json(x[key], R.push);
      } catch (const std::invalid_argument& e) {
        r.fail(std::string("runner.") + key, e.what());
      }
    }
  }
}

Invocation parse_command_line(int argc, const char* const* argv) {
  Invocation inv;
  inv.config = default_config(argc > 0 ? argv[0] : "checkoutd");
  Config& c = inv.config;
  std::vector<std::string> args(argv + 1, argv + argc);
  auto value = [&](size_t& i) -> std::string {
    if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0)
      throw ConfigError("option " + args[i] + " needs a value (see --help)");
    // Values end up in JSON (log lines, --check-config), which holds UTF-8 only.
    try {
      (void)json(args[i + 1]).dump();
    } catch (const json::type_error&) {
      throw ConfigError("option " + args[i] + ": value is not valid UTF-8");
    }
    return args[++i];
  };
  // The config file first, so that flags override it wherever they stand.
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] != "--config") continue;
    const std::string file = value(i);
    std::ifstream in(file);
    if (!in) throw ConfigError("config " + file + ": cannot read");
    json j;
    try {
      j = json::parse(in);
    } catch (const json::exception& e) {  // also out_of_range: a number beyond double (config_fuzz)
      throw ConfigError("config " + file + ": not valid JSON: " + e.what());
    }
    apply_config_json(c, j, "config " + file);
  }
  std::vector<fs::path> extra_dirs;
  std::vector<http::Token> tokens;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") inv.action = Invocation::Action::help;
    else if (a == "--version") inv.action = Invocation::Action::version;
    else if (a == "--config") value(i);
    else if (a == "--listen") parse_listen(c, value(i), "--listen");
    else if (a == "--ledger") c.ledger = value(i);
    else if (a == "--catalogue") c.catalogue = fs::path(value(i));
    else if (a == "--currency") {
      c.currency = value(i);
      if (c.currency.size() != 3) throw ConfigError("--currency: expected a 3-letter ISO 4217 code");
    } else if (a == "--plugin-dir") extra_dirs.push_back(value(i));
    else if (a == "--robot-driver") { const auto v = value(i); for (auto& l : c.lanes) l.robot_driver = {v, json::object(), true}; }
    else if (a == "--grasp-planner") { const auto v = value(i); for (auto& l : c.lanes) l.grasp_planner = {v, json::object(), true}; }
    else if (a == "--barcode-reader") { const auto v = value(i); for (auto& l : c.lanes) l.barcode_reader = {v, json::object()}; }
    else if (a == "--lanes") {
      const std::string v = value(i);
      // At most two digits before stoi: "99999999999" would throw std::out_of_range.
      if (v.empty() || v.size() > 2 || v.find_first_not_of("0123456789") != std::string::npos || std::stoi(v) < 1 ||
          std::stoi(v) > 16)
        throw ConfigError("--lanes: expected a number from 1 to 16, got '" + v + "'");
      c.lanes = numbered_lanes(std::stoi(v), c.lanes.front());
    } else if (a == "--token") tokens.push_back(parse_token(value(i), "--token"));
    else if (a == "--web-root") c.web_root = value(i);
    else if (a == "--artifacts") c.artifacts_dir = value(i);
    else if (a == "--log-level") {
      c.log_level = value(i);
      if (c.log_level != "debug" && c.log_level != "info" && c.log_level != "warning" && c.log_level != "error")
        throw ConfigError("--log-level: expected debug, info, warning or error");
    } else if (a == "--check-config") c.check_only = true;
    else throw ConfigError("unknown option '" + a + "' (see --help)");
  }
  c.plugin_dirs.insert(c.plugin_dirs.begin(), extra_dirs.begin(), extra_dirs.end());
  c.tokens.insert(c.tokens.end(), tokens.begin(), tokens.end());
  c.runner.currency = c.currency;
  c.runner.artifacts_root = c.artifacts_dir;
  if (inv.action == Invocation::Action::run) validate(c);
  return inv;
}

void validate(const Config& c) {
  try {
    http::Authenticator check(c.tokens);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("tokens: ") + e.what());
  }
}

json describe(const Config& c) {
  auto plugin = [](const runner::PluginChoice& p) {
    json j{{"name", p.name}, {"config", p.config}, {"process", p.isolated ? "isolated" : "in_process"}};
    if (p.isolated) {
      json t{{"default", p.default_timeout_ms}};
      for (const auto& [op, ms] : p.timeout_ms) t[op] = ms;
      j["timeout_ms"] = t;
    }
    return j;
  };
  json lanes = json::array();
  for (const auto& l : c.lanes)
    lanes.push_back({{"name", l.name},
                     {"robot_driver", plugin(l.robot_driver)},
                     {"grasp_planner", plugin(l.grasp_planner)},
                     {"barcode_reader", plugin(l.barcode_reader)}});
  json tokens = json::array();
  for (const auto& t : c.tokens)
    tokens.push_back({{"name", t.name}, {"role", std::string(http::role_name(t.role))}, {"secret", "***"}});
  json dirs = json::array();
  for (const auto& d : c.plugin_dirs) dirs.push_back(d.string());
  return {{"version", CHECKOUT_VERSION},
          {"listen", c.listen_host + ":" + std::to_string(c.listen_port)},
          {"ledger", c.ledger.string()},
          {"catalogue", c.catalogue ? json(c.catalogue->string()) : json(nullptr)},
          {"currency", c.currency},
          {"plugin_dirs", dirs},
          {"web_root", c.web_root.string()},
          {"artifacts_dir", c.artifacts_dir.string()},
          {"lanes", lanes},
          {"tokens", tokens},
          {"log_level", c.log_level},
          {"replication", c.replication ? replication::describe(*c.replication) : json(nullptr)},
          {"runner",
           {{"max_grasp_failures", c.runner.max_grasp_failures},
            {"max_regrasps", c.runner.max_regrasps},
            {"max_empty_plans", c.runner.max_empty_plans},
            {"max_driver_faults", c.runner.max_driver_faults},
            {"max_items", c.runner.max_items},
            {"wrist_step_deg", c.runner.wrist_step_deg},
            {"flip", c.runner.flip},
            {"flip_step_deg", c.runner.flip_step_deg},
            {"tilt", c.runner.tilt},
            {"tilt_step_deg", c.runner.tilt_step_deg},
            {"confirm_views", c.runner.confirm_views},
            {"plan_top_n", c.runner.plan_top_n},
            {"tabu_radius_m", c.runner.tabu_radius_m},
            {"same_item_radius_m", c.runner.same_item_radius_m},
            {"max_attempts_without_progress", c.runner.max_attempts_without_progress},
            {"max_set_aside", c.runner.max_set_aside},
            {"signals", runner::to_json(c.runner.signals)},
            {"table_check", runner::to_json(c.runner.table_check)},
            {"face_pair_tolerance_m", c.runner.face_pair_tolerance_m},
            {"unread_view_scale", c.runner.unread_view_scale},
            {"read_while_moving", c.runner.read_while_moving},
            {"push", runner::to_json(c.runner.push)},
            {"fell",
             {{"gone_share", c.runner.fell.gone_share},
              {"placed_back_gone_share", c.runner.fell.placed_back_gone_share},
              {"gone_volume_m3", c.runner.fell.gone_volume_m3},
              {"slip_gone_m2", c.runner.fell.slip_gone_m2},
              {"bag_excess_m2", c.runner.fell.bag_excess_m2},
              {"bag_far_gone_m2", c.runner.fell.bag_far_gone_m2},
              {"bag_far_lost_m3", c.runner.fell.bag_far_lost_m3},
              {"bag_reach_margin_m", c.runner.fell.bag_reach_margin_m},
              {"cell_m", c.runner.fell.cell_m}}}}}};
}

}  // namespace checkout::app
