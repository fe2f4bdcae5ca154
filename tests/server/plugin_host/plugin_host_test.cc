#include "plugin_host/plugin_host.h"

#include <gmock/gmock.h>
#include <cmath>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace checkout::host {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kFakes = CHECKOUT_FAKE_PLUGIN_DIR;

std::string load_error(const std::string& name, checkout_plugin_kind kind) {
  PluginHost host({kFakes});
  try {
    auto lib = host.load(name, kind);
    GraspPlanner planner(lib, "{}");
  } catch (const PluginError& e) {
    return e.what();
  }
  return "";
}

TEST(PluginHost, LoadsAGoodPluginAndCallsIt) {
  PluginHost host({kFakes});
  auto lib = host.load("fake_flaw_none", CHECKOUT_KIND_GRASP_PLANNER);
  EXPECT_EQ(lib->name(), "fake_flaw_none");
  GraspPlanner planner(lib, "{}");
  checkout_depth_frame frame{};
  EXPECT_TRUE(planner.plan(frame).empty());
}

TEST(PluginHost, NotFoundNamesThePluginAndTheFolders) {
  EXPECT_THAT(load_error("no_such_plugin", CHECKOUT_KIND_GRASP_PLANNER),
              AllOf(HasSubstr("no_such_plugin"), HasSubstr("not found"), HasSubstr(kFakes.string())));
}

TEST(PluginHost, NotALibraryNamesTheFile) {
  EXPECT_THAT(load_error("fake_garbage", CHECKOUT_KIND_GRASP_PLANNER),
              AllOf(HasSubstr("libfake_garbage.so"), HasSubstr("cannot load")));
}

TEST(PluginHost, UnresolvedSymbolIsRefusedAtLoad) {
  EXPECT_THAT(load_error("fake_flaw_unresolved", CHECKOUT_KIND_GRASP_PLANNER),
              AllOf(HasSubstr("libfake_flaw_unresolved.so"), HasSubstr("checkout_fake_symbol_that_does_not_exist")));
}

TEST(PluginHost, MissingEntrySymbolIsNamed) {
  EXPECT_THAT(load_error("fake_flaw_no_entry", CHECKOUT_KIND_GRASP_PLANNER),
              AllOf(HasSubstr("libfake_flaw_no_entry.so"), HasSubstr("missing symbol checkout_plugin_entry")));
}

TEST(PluginHost, NullDescriptorIsRefused) {
  EXPECT_THAT(load_error("fake_flaw_null_entry", CHECKOUT_KIND_GRASP_PLANNER),
              AllOf(HasSubstr("libfake_flaw_null_entry.so"), HasSubstr("returned NULL")));
}

TEST(PluginHost, WrongAbiNamesBothVersions) {
  EXPECT_THAT(load_error("fake_flaw_wrong_abi", CHECKOUT_KIND_GRASP_PLANNER),
              AllOf(HasSubstr("libfake_flaw_wrong_abi.so"), HasSubstr("wrong ABI"),
                    HasSubstr("ABI 99." + std::to_string(CHECKOUT_ABI_MINOR)),
                    HasSubstr("host has ABI 1." + std::to_string(CHECKOUT_ABI_MINOR))));
}

TEST(PluginHost, WrongKindNamesBothKinds) {
  EXPECT_THAT(load_error("fake_flaw_none", CHECKOUT_KIND_ROBOT_DRIVER),
              AllOf(HasSubstr("libfake_flaw_none.so"), HasSubstr("wrong kind"),
                    HasSubstr("is a grasp_planner"), HasSubstr("expected a robot_driver")));
}

TEST(PluginHost, CreateFailureCarriesThePluginsReason) {
  EXPECT_THAT(load_error("fake_flaw_create_fails", CHECKOUT_KIND_GRASP_PLANNER),
              AllOf(HasSubstr("fake_flaw_create_fails"), HasSubstr("create failed"),
                    HasSubstr("create refused on purpose")));
}

TEST(PluginHost, ExceptionInsidePluginBecomesAnErrorAndTheHostGoesOn) {
  PluginHost host({kFakes});
  GraspPlanner planner(host.load("fake_flaw_throws", CHECKOUT_KIND_GRASP_PLANNER), "{}");
  checkout_depth_frame frame{};
  for (int i = 0; i < 3; ++i) {
    try {
      planner.plan(frame);
      FAIL() << "plan should have failed";
    } catch (const PluginError& e) {
      EXPECT_THAT(e.what(), AllOf(HasSubstr("fake_flaw_throws.plan"), HasSubstr("plan threw on purpose")));
    }
  }
}

TEST(PluginHost, PathNamesLoadDirectly) {
  PluginHost host({});
  auto lib = host.load((kFakes / "libfake_flaw_none.so").string(), CHECKOUT_KIND_GRASP_PLANNER);
  EXPECT_EQ(lib->name(), "fake_flaw_none");
}

TEST(PluginHost, KindNamesRoundTrip) {
  for (auto k : {CHECKOUT_KIND_GRASP_PLANNER, CHECKOUT_KIND_BARCODE_READER, CHECKOUT_KIND_ROBOT_DRIVER})
    EXPECT_EQ(kind_from_name(kind_name(k)), k);
  EXPECT_THROW(kind_from_name("toaster"), std::invalid_argument);
}

TEST(PluginHost, ListsManifestsAndReportsBadOnes) {
  const fs::path dir = fs::temp_directory_path() / ("checkout_manifest_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "good.json") << R"({"name":"good","kind":"grasp_planner","version":"1","library":"libgood.so"})";
  std::ofstream(dir / "bad.json") << "{ not json";
  PluginHost host({dir});
  std::vector<std::string> problems;
  auto list = host.list(&problems);
  fs::remove_all(dir);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].name, "good");
  EXPECT_EQ(list[0].library.filename(), "libgood.so");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_THAT(problems[0], HasSubstr("bad.json"));
}

}  // namespace
}  // namespace checkout::host

namespace checkout::host {
namespace {

TEST(PluginHost, AnAbi10DriverStillLoadsAndIsNeverAskedForSignals) {
  PluginHost host({kFakes});
  auto lib = host.load("fake_robot_abi10", CHECKOUT_KIND_ROBOT_DRIVER);
  EXPECT_EQ(lib->descriptor().abi_minor, 0u);
  RobotDriver driver(lib, R"({"signals": true, "items": [{"gtin": "05012345678900"}]})");
  EXPECT_FALSE(driver.has_gripper_signals());
  try {
    driver.gripper_signals();
    FAIL() << "an ABI 1.0 driver has no gripper_signals";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("ABI 1.0"));
  }
  // Its own verdicts still come through.
  checkout_grasp g{};
  g.pose.orientation[0] = 1;
  EXPECT_EQ(driver.execute_grasp(g).result, CHECKOUT_GRASP_HELD);
}

TEST(PluginHost, An11DriverReportsGripperSignals) {
  PluginHost host({kFakes});
  RobotDriver driver(
      host.load("fake_robot", CHECKOUT_KIND_ROBOT_DRIVER),
      R"({"signals": true, "items": [{"gtin": "05012345678900", "grasps": ["missed"]}]})");
  ASSERT_TRUE(driver.has_gripper_signals());
  checkout_grasp g{};
  g.pose.orientation[0] = 1;
  EXPECT_EQ(driver.execute_grasp(g).result, CHECKOUT_GRASP_UNJUDGED);
  const checkout_gripper_signals s = driver.gripper_signals();
  EXPECT_TRUE(s.measured & CHECKOUT_SIGNAL_OPENING);
  EXPECT_LT(s.opening_m, 0.002);
  EXPECT_EQ(s.pad_force_n[0], 0);
}

}  // namespace
}  // namespace checkout::host

namespace checkout::host {
namespace {

checkout_push a_push() {
  checkout_push p{};
  p.start[0] = 0.6;
  p.start[2] = 0.02;
  p.direction[1] = 1;
  p.distance = 0.1;
  return p;
}

TEST(PluginHost, AnAbi12DriverPushesAndOlderOnesAreNeverAsked) {
  PluginHost host({kFakes});
  RobotDriver now(host.load("fake_robot", CHECKOUT_KIND_ROBOT_DRIVER),
                  R"({"items": [{"gtin": "05012345678900", "pushes_to_separate": 1}]})");
  ASSERT_TRUE(now.has_push());
  now.push(a_push());
  EXPECT_EQ(nlohmann::json::parse(now.status_json())["pushes"], 1);
  checkout_push bad = a_push();
  bad.direction[1] = 2;
  EXPECT_THROW(now.push(bad), PluginError);
  // ABI 1.0 and 1.1 plugins' ops end before push: the fakes abort if it is called.
  for (const char* old : {"fake_robot_abi10", "fake_robot_abi11"}) {
    RobotDriver driver(host.load(old, CHECKOUT_KIND_ROBOT_DRIVER), "{}");
    EXPECT_FALSE(driver.has_push()) << old;
    try {
      driver.push(a_push());
      FAIL() << old << " has no push";
    } catch (const PluginError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("not provided")) << old;
    }
  }
}

TEST(PluginHost, AnAbi14DriverSetsItsGripForceAndOlderOnesAreNeverAsked) {
  PluginHost host({kFakes});
  RobotDriver now(host.load("fake_robot", CHECKOUT_KIND_ROBOT_DRIVER),
                  R"({"items": [{"gtin": "05012345678900"}]})");
  ASSERT_TRUE(now.has_set_grip_force());
  EXPECT_DOUBLE_EQ(now.set_grip_force(12.5), 12.5);
  EXPECT_DOUBLE_EQ(now.set_grip_force(90), 40);  // the fake's fingers stop at 40 N
  EXPECT_THROW(now.set_grip_force(-1), PluginError);
  EXPECT_THROW(now.set_grip_force(std::nan("")), PluginError);
  // Older plugins' ops end before set_grip_force: the fakes abort if it is called.
  for (const char* old : {"fake_robot_abi10", "fake_robot_abi11"}) {
    RobotDriver driver(host.load(old, CHECKOUT_KIND_ROBOT_DRIVER), "{}");
    EXPECT_FALSE(driver.has_set_grip_force()) << old;
    EXPECT_THROW(driver.set_grip_force(10), PluginError) << old;
  }
}

TEST(PluginHost, OnlyAnAbi13DriverIsAskedForATiltedPresent) {
  PluginHost host({kFakes});
  const char* scene = R"({"items": [{"gtin": "05012345678900", "read_views": [27]}]})";
  RobotDriver now(host.load("fake_robot", CHECKOUT_KIND_ROBOT_DRIVER), scene);
  ASSERT_TRUE(now.has_tilted_present());
  checkout_grasp g{};
  g.pose.orientation[0] = 1;
  now.execute_grasp(g);
  now.lift();
  // fake_robot shows the code in tilted view 27 (wrist 90 deg) alone.
  const checkout_color_image tilted = now.present(M_PI / 2, CHECKOUT_PRESENT_TILTED, nullptr);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(tilted.data), 5), "GTIN:");
  const checkout_color_image upright = now.present(M_PI / 2, CHECKOUT_PRESENT_UPRIGHT, nullptr);
  EXPECT_NE(std::string(reinterpret_cast<const char*>(upright.data), 5), "GTIN:");
  EXPECT_THROW(now.present(0, 3, nullptr), PluginError);
  // An ABI 1.1 driver would take any nonzero presentation for the flip.
  RobotDriver old(host.load("fake_robot_abi11", CHECKOUT_KIND_ROBOT_DRIVER), scene);
  EXPECT_FALSE(old.has_tilted_present());
  old.execute_grasp(g);
  old.lift();
  try {
    old.present(0, CHECKOUT_PRESENT_TILTED, nullptr);
    FAIL() << "an ABI 1.1 driver was asked for a tilted present";
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("needs ABI 1.3"));
  }
  EXPECT_NO_THROW(old.present(0, CHECKOUT_PRESENT_FLIPPED, nullptr));
}

}  // namespace
}  // namespace checkout::host
