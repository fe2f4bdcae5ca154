#include "plugin_host/plugin_host.h"

#include <dlfcn.h>

#include <algorithm>

#include <fstream>
#include <nlohmann/json.hpp>

namespace checkout::host {
namespace fs = std::filesystem;

std::string_view kind_name(int32_t kind) {
  switch (kind) {
    case CHECKOUT_KIND_GRASP_PLANNER: return "grasp_planner";
    case CHECKOUT_KIND_BARCODE_READER: return "barcode_reader";
    case CHECKOUT_KIND_ROBOT_DRIVER: return "robot_driver";
    default: return "unknown";
  }
}

checkout_plugin_kind kind_from_name(std::string_view name) {
  if (name == "grasp_planner") return CHECKOUT_KIND_GRASP_PLANNER;
  if (name == "barcode_reader") return CHECKOUT_KIND_BARCODE_READER;
  if (name == "robot_driver") return CHECKOUT_KIND_ROBOT_DRIVER;
  throw std::invalid_argument("unknown plugin kind '" + std::string(name) +
                              "' (expected grasp_planner, barcode_reader or robot_driver)");
}

PluginLibrary::PluginLibrary(fs::path path, void* handle, const checkout_plugin* d)
    : path_(std::move(path)), handle_(handle), descriptor_(d) {}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

std::shared_ptr<PluginLibrary> PluginLibrary::open(const fs::path& path, int32_t expected_kind) {
  const std::string where = "plugin " + path.string() + ": ";
  if (!fs::exists(path)) throw PluginError(where + "file not found");
  dlerror();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = dlerror();
    throw PluginError(where + "cannot load: " + (e ? e : "unknown dlopen error"));
  }
  // From here on, every refusal must close the handle.
  auto refuse = [&](const std::string& why) {
    dlclose(handle);
    return PluginError(where + why);
  };
  void* sym = dlsym(handle, CHECKOUT_ENTRY_SYMBOL);
  if (sym == nullptr) throw refuse("missing symbol " CHECKOUT_ENTRY_SYMBOL);
  auto entry = reinterpret_cast<checkout_plugin_entry_fn>(sym);
  const checkout_plugin* d = entry(CHECKOUT_ABI_MAJOR);
  if (d == nullptr) throw refuse(CHECKOUT_ENTRY_SYMBOL " returned NULL");
  if (d->abi_major != CHECKOUT_ABI_MAJOR) {
    throw refuse("wrong ABI: plugin built for ABI " + std::to_string(d->abi_major) + "." +
                 std::to_string(d->abi_minor) + ", host has ABI " +
                 std::to_string(CHECKOUT_ABI_MAJOR) + "." + std::to_string(CHECKOUT_ABI_MINOR));
  }
  // A descriptor shorter than ours came from an older minor: fields we would read
  // past its end do not exist. Minor 0 is the first, so any shortfall is a bad build.
  if (d->struct_size < sizeof(checkout_plugin)) {
    throw refuse("bad descriptor: struct_size " + std::to_string(d->struct_size) + " < " +
                 std::to_string(sizeof(checkout_plugin)));
  }
  if (expected_kind != 0 && d->kind != expected_kind) {
    throw refuse("wrong kind: is a " + std::string(kind_name(d->kind)) + ", expected a " +
                 std::string(kind_name(expected_kind)));
  }
  if (d->name == nullptr || d->version == nullptr || d->create == nullptr ||
      d->destroy == nullptr || d->last_error == nullptr || d->last_report == nullptr) {
    throw refuse("bad descriptor: name, version, create, destroy, last_error and last_report are required");
  }
  const bool ops_ok = (d->kind == CHECKOUT_KIND_GRASP_PLANNER && d->grasp_planner && d->grasp_planner->plan) ||
                      (d->kind == CHECKOUT_KIND_BARCODE_READER && d->barcode_reader && d->barcode_reader->read) ||
                      (d->kind == CHECKOUT_KIND_ROBOT_DRIVER && d->robot_driver);
  if (!ops_ok) throw refuse("bad descriptor: no operations for kind " + std::string(kind_name(d->kind)));
  return std::shared_ptr<PluginLibrary>(new PluginLibrary(fs::absolute(path), handle, d));
}

PluginHost::PluginHost(std::vector<fs::path> folders) : folders_(std::move(folders)) {}

std::vector<PluginManifest> PluginHost::list(std::vector<std::string>* problems) const {
  std::vector<PluginManifest> out;
  for (const auto& folder : folders_) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(folder, ec))
      if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      try {
        std::ifstream in(file);
        const auto j = nlohmann::json::parse(in);
        PluginManifest m;
        m.name = j.at("name").get<std::string>();
        m.kind = j.at("kind").get<std::string>();
        m.version = j.value("version", "");
        m.description = j.value("description", "");
        m.library = fs::absolute(folder / j.at("library").get<std::string>());
        m.manifest = fs::absolute(file);
        out.push_back(std::move(m));
      } catch (const std::exception& e) {
        if (problems) problems->push_back("manifest " + file.string() + ": " + e.what());
      }
    }
  }
  return out;
}

std::shared_ptr<PluginLibrary> PluginHost::load(std::string_view name, checkout_plugin_kind kind) const {
  return PluginLibrary::open(find(name, kind), kind);
}

fs::path PluginHost::find(std::string_view name, checkout_plugin_kind kind) const {
  if (name.find('/') != std::string_view::npos) return fs::path(name);
  std::string searched;
  for (const auto& folder : folders_) {
    fs::path lib = folder / ("lib" + std::string(name) + ".so");
    const fs::path manifest = folder / (std::string(name) + ".json");
    if (fs::exists(manifest)) {
      try {
        std::ifstream in(manifest);
        lib = folder / nlohmann::json::parse(in).at("library").get<std::string>();
      } catch (const std::exception& e) {
        throw PluginError("plugin manifest " + manifest.string() + ": " + e.what());
      }
    }
    if (fs::exists(lib)) return lib;
    searched += (searched.empty() ? "" : ", ") + folder.string();
  }
  throw PluginError("plugin '" + std::string(name) + "' (" + std::string(kind_name(kind)) +
                    ") not found in: " + (searched.empty() ? "(no plugin folders)" : searched));
}

PluginInstance::PluginInstance(std::shared_ptr<PluginLibrary> library, const std::string& config_json)
    : library_(std::move(library)) {
  char error[512] = {0};
  self_ = d().create(config_json.c_str(), error, sizeof error);
  if (self_ == nullptr) {
    throw PluginError("plugin " + library_->name() + " (" + library_->path().string() +
                      "): create failed: " + (error[0] ? error : "no reason given"));
  }
}

PluginInstance::~PluginInstance() {
  if (self_ != nullptr) d().destroy(self_);
}

std::string PluginInstance::last_report() const {
  const char* r = d().last_report(self_);
  return r ? r : "{}";
}

void PluginInstance::check(checkout_status status, const char* op) const {
  if (status == CHECKOUT_OK) return;
  const char* e = d().last_error(self_);
  throw PluginError(library_->name() + "." + op + ": " + (e && *e ? e : "failed with status " + std::to_string(status)));
}

namespace {
std::shared_ptr<PluginLibrary> require_kind(std::shared_ptr<PluginLibrary> lib, int32_t kind) {
  if (!lib) throw PluginError("no plugin library given");
  if (lib->descriptor().kind != kind) {
    throw PluginError("plugin " + lib->path().string() + ": wrong kind: is a " +
                      std::string(kind_name(lib->descriptor().kind)) + ", expected a " +
                      std::string(kind_name(kind)));
  }
  return lib;
}
}  // namespace

GraspPlanner::GraspPlanner(std::shared_ptr<PluginLibrary> library, const std::string& config_json)
    : PluginInstance(require_kind(std::move(library), CHECKOUT_KIND_GRASP_PLANNER), config_json) {}

std::vector<checkout_grasp> GraspPlanner::plan(const checkout_depth_frame& frame, uint32_t max_grasps) {
  std::vector<checkout_grasp> out(max_grasps);
  uint32_t count = 0;
  check(d().grasp_planner->plan(self(), &frame, out.data(), max_grasps, &count), "plan");
  out.resize(std::min(count, max_grasps));
  return out;
}

BarcodeReader::BarcodeReader(std::shared_ptr<PluginLibrary> library, const std::string& config_json)
    : PluginInstance(require_kind(std::move(library), CHECKOUT_KIND_BARCODE_READER), config_json) {}

std::vector<checkout_barcode> BarcodeReader::read(const checkout_color_image& image) {
  std::vector<checkout_barcode> out(16);
  uint32_t count = 0;
  checkout_status s = d().barcode_reader->read(self(), &image, out.data(), out.size(), &count);
  if (s == CHECKOUT_ERR_CAPACITY && count > out.size()) {
    out.resize(count);
    s = d().barcode_reader->read(self(), &image, out.data(), out.size(), &count);
  }
  check(s, "read");
  out.resize(std::min<size_t>(count, out.size()));
  return out;
}

RobotDriver::RobotDriver(std::shared_ptr<PluginLibrary> library, const std::string& config_json)
    : PluginInstance(require_kind(std::move(library), CHECKOUT_KIND_ROBOT_DRIVER), config_json) {}

void RobotDriver::check_driver(checkout_status status, const char* op) const {
  if (status == CHECKOUT_ERR_FAULT) {
    const char* e = d().last_error(self());
    throw DriverFault(library().name() + "." + op + ": robot fault: " + (e && *e ? e : "no detail"));
  }
  check(status, op);
}

#define CHECKOUT_REQUIRE_OP(op)                                                        \
  if (d().robot_driver->op == nullptr)                                                 \
    throw PluginError(library().name() + "." #op ": not provided by this driver")

checkout_depth_frame RobotDriver::capture_scene() {
  CHECKOUT_REQUIRE_OP(capture_scene);
  checkout_depth_frame f{};
  check_driver(d().robot_driver->capture_scene(self(), &f), "capture_scene");
  if (f.xyz == nullptr || f.width == 0 || f.height == 0)
    throw PluginError(library().name() + ".capture_scene: returned an empty frame");
  return f;
}

checkout_grasp_outcome RobotDriver::execute_grasp(const checkout_grasp& grasp) {
  CHECKOUT_REQUIRE_OP(execute_grasp);
  checkout_grasp_outcome o{};
  check_driver(d().robot_driver->execute_grasp(self(), &grasp, &o), "execute_grasp");
  return o;
}

checkout_grasp_outcome RobotDriver::lift() {
  CHECKOUT_REQUIRE_OP(lift);
  checkout_grasp_outcome o{};
  check_driver(d().robot_driver->lift(self(), &o), "lift");
  return o;
}

checkout_color_image RobotDriver::present(double wrist_angle, int32_t presentation,
                                          checkout_grasp_outcome* held) {
  CHECKOUT_REQUIRE_OP(present);
  require_presentation(presentation, has_tilted_present(), library().name());
  checkout_color_image img{};
  checkout_grasp_outcome h{};
  check_driver(d().robot_driver->present(self(), wrist_angle, presentation, &img, &h), "present");
  if (held) *held = h;
  return img;
}

checkout_grasp_outcome RobotDriver::place_back() {
  CHECKOUT_REQUIRE_OP(place_back);
  checkout_grasp_outcome o{};
  check_driver(d().robot_driver->place_back(self(), &o), "place_back");
  return o;
}

void RobotDriver::drop_in_bag() {
  CHECKOUT_REQUIRE_OP(drop_in_bag);
  check_driver(d().robot_driver->drop_in_bag(self()), "drop_in_bag");
}

bool RobotDriver::table_empty() {
  CHECKOUT_REQUIRE_OP(table_empty);
  int32_t empty = 0;
  check_driver(d().robot_driver->table_empty(self(), &empty), "table_empty");
  return empty != 0;
}

bool RobotDriver::has_gripper_signals() const {
  // An ABI 1.0 plugin's ops end before gripper_signals: never read the field.
  return d().abi_minor >= 1 && d().robot_driver->gripper_signals != nullptr;
}

checkout_gripper_signals RobotDriver::gripper_signals() {
  if (!has_gripper_signals())
    throw PluginError(library().name() + ".gripper_signals: not provided by this driver (ABI " +
                      std::to_string(d().abi_major) + "." + std::to_string(d().abi_minor) + ")");
  checkout_gripper_signals s{};
  check_driver(d().robot_driver->gripper_signals(self(), &s), "gripper_signals");
  s.motion_fault_message[sizeof s.motion_fault_message - 1] = '\0';
  return s;
}

bool RobotDriver::has_tilted_present() const { return d().abi_minor >= 3; }

bool RobotDriver::has_push() const {
  // Ops of an older minor end before push: never read the field.
  return d().abi_minor >= 2 && d().robot_driver->push != nullptr;
}

void RobotDriver::push(const checkout_push& p) {
  if (!has_push())
    throw PluginError(library().name() + ".push: not provided by this driver (ABI " +
                      std::to_string(d().abi_major) + "." + std::to_string(d().abi_minor) + ")");
  check_driver(d().robot_driver->push(self(), &p), "push");
}

bool RobotDriver::has_set_grip_force() const {
  return d().abi_minor >= 4 && d().robot_driver->set_grip_force != nullptr;
}

double RobotDriver::set_grip_force(double newtons) {
  if (!has_set_grip_force())
    throw PluginError(library().name() + ".set_grip_force: not provided by this driver (ABI " +
                      std::to_string(d().abi_major) + "." + std::to_string(d().abi_minor) + ")");
  double applied = 0;
  check_driver(d().robot_driver->set_grip_force(self(), newtons, &applied), "set_grip_force");
  if (!std::isfinite(applied) || applied <= 0)
    throw PluginError(library().name() + ".set_grip_force: the driver says it holds with " +
                      std::to_string(applied) + " N");
  return applied;
}

void RobotDriver::reset_scene(const std::string& scene_json) {
  CHECKOUT_REQUIRE_OP(reset_scene);
  check_driver(d().robot_driver->reset_scene(self(), scene_json.c_str()), "reset_scene");
}

std::string RobotDriver::status_json() {
  if (d().robot_driver->status_json == nullptr) return "{}";
  const char* s = d().robot_driver->status_json(self());
  return s ? s : "{}";
}

#undef CHECKOUT_REQUIRE_OP

}  // namespace checkout::host
