// Isolated plugins against the scripted fakes in real worker processes: what
// they answer, and what a crash, a hang and garbage in each kind turn into.
#include "plugin_host/isolated_plugins.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "plugin_host/plugin_host.h"

namespace checkout::host {
namespace {

using nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kFakes = CHECKOUT_FAKE_PLUGIN_DIR;
const std::string kWorker = std::string(CHECKOUT_BINARY_DIR) + "/bin/checkout-plugin-worker";

fs::path fake(const std::string& name) { return kFakes / ("lib" + name + ".so"); }

IsolationOptions options(std::shared_ptr<SharedArena> arena = nullptr) {
  IsolationOptions o;
  o.worker = kWorker;
  o.arena = std::move(arena);
  return o;
}

const char* kOneItem = R"({"items": [{"gtin": "05012345678900"}]})";

bool process_exists(pid_t pid) { return pid > 0 && (::kill(pid, 0) == 0 || errno != ESRCH); }

TEST(IsolatedPlugins, ADriverPlannerAndReaderAnswerAsInProcess) {
  auto arena = std::make_shared<SharedArena>();
  IsolatedRobotDriver driver(fake("fake_robot"), "{}", options(arena));
  IsolatedGraspPlanner planner(fake("fake_planner"), "{}", options(arena));
  IsolatedBarcodeReader reader(fake("fake_reader"), "{}", options(arena));
  EXPECT_EQ(driver.plugin_name(), "fake_robot");
  EXPECT_EQ(planner.plugin_name(), "fake_planner");
  EXPECT_TRUE(driver.has_gripper_signals());
  driver.reset_scene(kOneItem);

  const checkout_depth_frame frame = driver.capture_scene();
  ASSERT_EQ(frame.width, 32u);
  ASSERT_EQ(frame.height, 24u);
  // The frame lies in the shared arena: the planner reads it where it is.
  EXPECT_TRUE(arena->offset_of(frame.xyz, frame.width * frame.height * 12).has_value());
  const auto grasps = planner.plan(frame, 8);
  ASSERT_EQ(grasps.size(), 5u);

  // The same frame from elsewhere (an in-process driver's) is copied in first:
  // same answer.
  std::vector<float> copy(frame.xyz, frame.xyz + frame.width * frame.height * 3);
  checkout_depth_frame outside = frame;
  outside.xyz = copy.data();
  const auto again = planner.plan(outside, 8);
  ASSERT_EQ(again.size(), grasps.size());
  EXPECT_EQ(again[0].pose.position[0], grasps[0].pose.position[0]);

  EXPECT_EQ(driver.execute_grasp(grasps[0]).result, CHECKOUT_GRASP_HELD);
  EXPECT_EQ(driver.lift().result, CHECKOUT_GRASP_HELD);
  checkout_grasp_outcome held{};
  const checkout_color_image img = driver.present(0, false, &held);
  EXPECT_EQ(held.result, CHECKOUT_GRASP_HELD);
  const auto reads = reader.read(img);
  ASSERT_EQ(reads.size(), 1u);
  EXPECT_STREQ(reads[0].gtin14, "05012345678900");
  driver.drop_in_bag();
  EXPECT_TRUE(driver.table_empty());
  EXPECT_EQ(json::parse(driver.status_json())["items_on_table"], 0);
  EXPECT_EQ(driver.starts(), 1);
}

TEST(IsolatedPlugins, AnIsolatedDriverForwardsPushOnlyWhenItsAbiHasIt) {
  IsolatedRobotDriver driver(fake("fake_robot"), "{}", options());
  driver.reset_scene(R"({"items": [{"gtin": "05012345678900", "pushes_to_separate": 1}]})");
  ASSERT_TRUE(driver.has_push());
  checkout_push p{};
  p.start[0] = 0.6;
  p.direction[0] = 1;
  p.distance = 0.05;
  driver.push(p);
  EXPECT_EQ(json::parse(driver.status_json())["pushes"], 1);
  // A refused push is the plugin's error, not a broken worker.
  p.distance = 0;
  EXPECT_THROW(driver.push(p), PluginError);
  EXPECT_EQ(driver.starts(), 1);
  IsolatedRobotDriver old(fake("fake_robot_abi11"), "{}", options());
  EXPECT_FALSE(old.has_push());
  EXPECT_THROW(old.push(p), PluginError);
  EXPECT_EQ(old.starts(), 1);
  // The worker's ABI minor also says whether the tilted present exists.
  EXPECT_TRUE(driver.has_tilted_present());
  EXPECT_FALSE(old.has_tilted_present());
  EXPECT_THROW(old.present(0, CHECKOUT_PRESENT_TILTED, nullptr), PluginError);
  EXPECT_EQ(old.starts(), 1);
}

TEST(IsolatedPlugins, AnIsolatedDriverForwardsSetGripForceOnlyWhenItsAbiHasIt) {
  IsolatedRobotDriver driver(fake("fake_robot"), "{}", options());
  ASSERT_TRUE(driver.has_set_grip_force());
  EXPECT_DOUBLE_EQ(driver.set_grip_force(12.5), 12.5);
  EXPECT_EQ(json::parse(driver.status_json())["holds_n"], json::array({12.5}));
  // A refused force is the plugin's error, not a broken worker.
  EXPECT_THROW(driver.set_grip_force(0), PluginError);
  EXPECT_EQ(driver.starts(), 1);
  IsolatedRobotDriver old(fake("fake_robot_abi11"), "{}", options());
  EXPECT_FALSE(old.has_set_grip_force());
  EXPECT_THROW(old.set_grip_force(10), PluginError);
  EXPECT_EQ(old.starts(), 1);
}

TEST(IsolatedPlugins, APluginErrorLeavesTheWorkerRunning) {
  IsolatedRobotDriver driver(fake("fake_robot"), "{}", options());
  driver.reset_scene(R"({"items": [{"gtin": "05012345678900", "fault_on_grasp": 1}]})");
  const pid_t pid = driver.worker_pid();
  checkout_grasp g{};
  EXPECT_THROW(driver.execute_grasp(g), RobotDriverInterface::DriverFault);
  EXPECT_EQ(driver.execute_grasp(g).result, CHECKOUT_GRASP_HELD);
  EXPECT_EQ(driver.worker_pid(), pid);
  EXPECT_EQ(driver.starts(), 1);
}

TEST(IsolatedPlugins, CreateFailuresNameTheLibrary) {
  try {
    IsolatedGraspPlanner p(fake("fake_flaw_create_fails"), "{}", options());
    FAIL() << "created";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("libfake_flaw_create_fails.so"),
                                HasSubstr("create refused on purpose")));
  }
  try {
    IsolatedGraspPlanner p(fake("fake_garbage"), "{}", options());
    FAIL() << "created";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("libfake_garbage.so"), HasSubstr("cannot load")));
  }
  IsolationOptions no_worker = options();
  no_worker.worker = "/nonexistent/checkout-plugin-worker";
  try {
    IsolatedGraspPlanner p(fake("fake_planner"), "{}", no_worker);
    FAIL() << "created";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/checkout-plugin-worker"));
  }
}

TEST(IsolatedPlugins, TheWorkerHasItsOwnGroupAndNoInheritedDescriptors) {
  // A descriptor without FD_CLOEXEC, as a careless library in checkoutd might leave.
  const int leak = ::open("/dev/null", O_RDONLY);
  ASSERT_GE(leak, 0);
  IsolatedGraspPlanner planner(fake("fake_planner"), "{}", options());
  ::close(leak);
  const pid_t pid = planner.worker_pid();
  ASSERT_GT(pid, 0);
  EXPECT_EQ(::getpgid(pid), pid);
  std::vector<int> fds;
  for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd"))
    fds.push_back(std::stoi(e.path().filename().string()));
  std::sort(fds.begin(), fds.end());
  EXPECT_EQ(fds, (std::vector<int>{0, 1, 2, 3, 4}));
}

// One kind, one misbehaviour: the call fails naming the plugin, the operation
// and the cause; the worker is gone; the next call starts a new worker.
struct Case {
  std::string kind, how;
};

class Misbehaving : public ::testing::TestWithParam<Case> {
 protected:
  static std::string config(const std::string& op, const std::string& how) {
    return json{{"misbehave", {{"op", op}, {"how", how}}}}.dump();
  }
  static IsolationOptions short_deadline(const std::string& op) {
    IsolationOptions o = options();
    o.timeout_ms[op] = 300;  // the hang sleeps an hour
    return o;
  }
  static std::string cause(const std::string& how, const std::string& op) {
    if (how == "crash") return "crashed with signal 11";
    if (how == "hang") return "did not answer " + op + " within 300 ms";
    return "answered garbage";
  }
};

TEST_P(Misbehaving, EndsInAnErrorNamingPluginOperationAndCauseAndRestarts) {
  const Case c = GetParam();
  std::string first, second;
  pid_t before = -1;
  int starts = 0;
  bool after_ok = false;
  if (c.kind == "robot_driver") {
    IsolatedRobotDriver driver(fake("fake_robot"), config("execute_grasp", c.how),
                               short_deadline("execute_grasp"));
    driver.reset_scene(kOneItem);
    before = driver.worker_pid();
    try {
      driver.execute_grasp(checkout_grasp{});
    } catch (const RobotDriverInterface::DriverFault& e) {
      first = std::string("fake_robot:") + e.what();
    }
    EXPECT_FALSE(process_exists(before));
    // Another operation works on the new worker (a fresh driver: its table is
    // the config's, empty).
    after_ok = driver.capture_scene().width == 32;
    starts = driver.starts();
  } else if (c.kind == "grasp_planner") {
    IsolatedGraspPlanner planner(fake("fake_planner"), config("plan", c.how),
                                 short_deadline("plan"));
    before = planner.worker_pid();
    std::vector<float> xyz(4 * 4 * 3, 0.5f);
    checkout_depth_frame f{};
    f.width = f.height = 4;
    f.xyz = xyz.data();
    for (std::string* out : {&first, &second}) {
      try {
        planner.plan(f, 8);
      } catch (const PluginError& e) {
        *out = std::string("fake_planner:") + e.what();
      }
    }
    EXPECT_FALSE(process_exists(before));
    after_ok = second.find("fake_planner.plan") != std::string::npos;
    starts = planner.starts();
  } else {
    IsolatedBarcodeReader reader(fake("fake_reader"), config("read", c.how),
                                 short_deadline("read"));
    before = reader.worker_pid();
    std::vector<uint8_t> px(64 * 8, 0);
    const checkout_color_image img{64, 8, 64, CHECKOUT_PIXEL_GRAY8, px.data()};
    for (std::string* out : {&first, &second}) {
      try {
        reader.read(img);
      } catch (const PluginError& e) {
        *out = std::string("fake_reader:") + e.what();
      }
    }
    EXPECT_FALSE(process_exists(before));
    after_ok = second.find("fake_reader.read") != std::string::npos;
    starts = reader.starts();
  }
  const std::string op = c.kind == "robot_driver"    ? "execute_grasp"
                         : c.kind == "grasp_planner" ? "plan"
                                                     : "read";
  EXPECT_THAT(first, AllOf(HasSubstr("." + op + ": worker "), HasSubstr(cause(c.how, op))));
  EXPECT_TRUE(after_ok) << second;
  EXPECT_EQ(starts, 2);
}

INSTANTIATE_TEST_SUITE_P(
    EveryKind, Misbehaving,
    ::testing::Values(Case{"robot_driver", "crash"}, Case{"robot_driver", "hang"},
                      Case{"robot_driver", "garbage"}, Case{"grasp_planner", "crash"},
                      Case{"grasp_planner", "hang"}, Case{"grasp_planner", "garbage"},
                      Case{"barcode_reader", "crash"}, Case{"barcode_reader", "hang"},
                      Case{"barcode_reader", "garbage"}),
    [](const auto& info) { return info.param.kind + "_" + info.param.how; });

TEST(IsolatedPlugins, GarbageFramesAndImagesAreRefused) {
  IsolatedRobotDriver frames(
      fake("fake_robot"), R"({"misbehave": {"op": "capture_scene", "how": "garbage"}})", options());
  try {
    frames.capture_scene();
    FAIL() << "a 2^20 x 2^20 frame was accepted";
  } catch (const RobotDriverInterface::DriverFault& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("fake_robot.capture_scene"),
                                HasSubstr("larger than the shared arena")));
  }
  IsolatedRobotDriver images(fake("fake_robot"),
                             R"({"misbehave": {"op": "present", "how": "garbage"}})", options());
  EXPECT_THROW(images.present(0, false, nullptr), RobotDriverInterface::DriverFault);
}

TEST(IsolatedPlugins, InterruptEndsAHungCallNamingWhy) {
  IsolationOptions o = options();
  o.timeout_ms["execute_grasp"] = 3600000;
  IsolatedRobotDriver driver(fake("fake_robot"),
                             R"({"misbehave": {"op": "execute_grasp", "how": "hang"}})", o);
  std::thread canceler([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_TRUE(driver.interrupt("the test canceled"));
  });
  try {
    driver.execute_grasp(checkout_grasp{});
    ADD_FAILURE() << "returned";
  } catch (const RobotDriverInterface::DriverFault& e) {
    EXPECT_THAT(e.what(), HasSubstr("the test canceled"));
  }
  canceler.join();
}

}  // namespace
}  // namespace checkout::host
