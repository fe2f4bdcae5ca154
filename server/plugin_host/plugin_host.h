// Loads plugin libraries with dlopen and hands out checked descriptors.
#ifndef CHECKOUT_SERVER_PLUGIN_HOST_PLUGIN_HOST_H_
#define CHECKOUT_SERVER_PLUGIN_HOST_PLUGIN_HOST_H_

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "checkout/plugin.h"
#include "plugin_host/plugin_interfaces.h"

namespace checkout::host {

/// "grasp_planner", "barcode_reader", "robot_driver" (the manifest's spelling).
std::string_view kind_name(int32_t kind);
/// Inverse of kind_name. @throws std::invalid_argument for an unknown name.
checkout_plugin_kind kind_from_name(std::string_view name);

/// What a plugin's JSON manifest says, read without loading the library.
struct PluginManifest {
  std::string name;
  std::string kind;
  std::string version;
  std::string description;
  std::filesystem::path library;   ///< absolute path of the .so
  std::filesystem::path manifest;  ///< absolute path of the .json
};

/// One dlopen'ed library and its validated descriptor. Never unloaded while any
/// instance made from it lives: instances hold a shared_ptr to it.
class PluginLibrary {
 public:
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;
  ~PluginLibrary();

  /// Opens `path`, resolves checkout_plugin_entry, checks ABI, struct size and
  /// (when expected_kind != 0) kind.
  /// @throws PluginError naming the file: cannot open, missing symbol, entry
  ///   returned NULL, wrong ABI (both versions named), wrong kind, bad descriptor.
  static std::shared_ptr<PluginLibrary> open(const std::filesystem::path& path,
                                             int32_t expected_kind);

  const checkout_plugin& descriptor() const { return *descriptor_; }
  const std::filesystem::path& path() const { return path_; }
  std::string name() const { return descriptor_->name; }

 private:
  PluginLibrary(std::filesystem::path path, void* handle, const checkout_plugin* d);
  std::filesystem::path path_;
  void* handle_;
  const checkout_plugin* descriptor_;
};

/// Finds plugins by name in an ordered list of folders (first match wins).
class PluginHost {
 public:
  explicit PluginHost(std::vector<std::filesystem::path> folders);

  /// Manifests of every plugin in the folders; unreadable manifests are skipped
  /// and reported in `problems` when given.
  std::vector<PluginManifest> list(std::vector<std::string>* problems = nullptr) const;

  /// Loads plugin `name` (manifest `<name>.json`, else `lib<name>.so`) of `kind`.
  /// A name containing '/' is taken as a path to the library itself.
  /// @throws PluginError when not found in any folder (folders listed) or when
  ///   PluginLibrary::open refuses it.
  std::shared_ptr<PluginLibrary> load(std::string_view name, checkout_plugin_kind kind) const;
  /// Where load() would find plugin `name`, without loading it (an isolated
  /// plugin is loaded by its worker only). @throws PluginError as load() does
  ///   when it is not found or its manifest is unreadable.
  std::filesystem::path find(std::string_view name, checkout_plugin_kind kind) const;

  const std::vector<std::filesystem::path>& folders() const { return folders_; }

 private:
  std::vector<std::filesystem::path> folders_;
};

/// One plugin instance (create/destroy) of any kind; base of the typed wrappers.
/// Not thread-safe: use one instance from one thread at a time.
class PluginInstance {
 public:
  /// @throws PluginError when create() returns NULL (with the plugin's reason).
  PluginInstance(std::shared_ptr<PluginLibrary> library, const std::string& config_json);
  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;
  virtual ~PluginInstance();

  const PluginLibrary& library() const { return *library_; }
  /// JSON of the plugin's last_report ("{}" when it has none).
  std::string last_report() const;

 protected:
  /// Turns a non-OK status into PluginError("<plugin>.<op>: <last_error>").
  void check(checkout_status status, const char* op) const;
  const checkout_plugin& d() const { return library_->descriptor(); }
  void* self() const { return self_; }

 private:
  std::shared_ptr<PluginLibrary> library_;
  void* self_ = nullptr;
};

/// A grasp-planner plugin instance in this process.
class GraspPlanner : public PluginInstance, public GraspPlannerInterface {
 public:
  /// @throws PluginError when the library is not a grasp planner or create fails.
  GraspPlanner(std::shared_ptr<PluginLibrary> library, const std::string& config_json);
  std::string plugin_name() const override { return library().name(); }
  std::string last_report() const override { return PluginInstance::last_report(); }
  std::vector<checkout_grasp> plan(const checkout_depth_frame& frame,
                                   uint32_t max_grasps = 16) override;
};

/// A barcode-reader plugin instance in this process.
class BarcodeReader : public PluginInstance, public BarcodeReaderInterface {
 public:
  BarcodeReader(std::shared_ptr<PluginLibrary> library, const std::string& config_json);
  std::string plugin_name() const override { return library().name(); }
  std::string last_report() const override { return PluginInstance::last_report(); }
  std::vector<checkout_barcode> read(const checkout_color_image& image) override;
};

/// A robot-driver plugin instance in this process. A CHECKOUT_ERR_FAULT is
/// reported as DriverFault so callers can tell a robot fault from a plugin bug.
class RobotDriver : public PluginInstance, public RobotDriverInterface {
 public:
  RobotDriver(std::shared_ptr<PluginLibrary> library, const std::string& config_json);
  std::string plugin_name() const override { return library().name(); }
  std::string last_report() const override { return PluginInstance::last_report(); }
  checkout_depth_frame capture_scene() override;
  checkout_grasp_outcome execute_grasp(const checkout_grasp& grasp) override;
  checkout_grasp_outcome lift() override;
  checkout_color_image present(double wrist_angle, int32_t presentation,
                               checkout_grasp_outcome* held) override;
  checkout_grasp_outcome place_back() override;
  void drop_in_bag() override;
  bool table_empty() override;
  bool has_gripper_signals() const override;
  /// @throws PluginError when the driver does not report them (see
  ///   has_gripper_signals) or fails.
  checkout_gripper_signals gripper_signals() override;
  void reset_scene(const std::string& scene_json) override;
  std::string status_json() override;
  bool has_push() const override;
  void push(const checkout_push& push) override;
  bool has_tilted_present() const override;
  bool has_set_grip_force() const override;
  double set_grip_force(double newtons) override;

 private:
  void check_driver(checkout_status status, const char* op) const;
};

}  // namespace checkout::host

#endif  // CHECKOUT_SERVER_PLUGIN_HOST_PLUGIN_HOST_H_
