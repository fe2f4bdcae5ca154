// What the robot_sim tests share: a tiny catalogue of test solids written to a
// temporary file, and a top-down grasp.
#ifndef CHECKOUT_TESTS_ROBOT_SIM_TEST_ITEMS_H_
#define CHECKOUT_TESTS_ROBOT_SIM_TEST_ITEMS_H_

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <Eigen/Geometry>

#include "sim_robot.h"

namespace checkout::robot_sim::testing {

/// "kilo_box" (1 kg, mu 0.5, 6 cm cube) and "small_box" (0.1 kg, mu 0.6,
/// 30 x 50 x 40 mm), as entries of a catalogue's "items" array.
inline constexpr const char* kTestBoxes = R"(
    {"name": "kilo_box", "shape": "box", "size_m": [0.06, 0.06, 0.06], "mass_kg": 1.0,
     "friction": 0.5, "color_rgb": [200, 200, 200], "gtin": "4006381333931", "symbology": "EAN-13",
     "label": {"face": "+x", "module_mm": 0.33, "bar_height_mm": 20}, "price_cents": 100},
    {"name": "small_box", "shape": "box", "size_m": [0.03, 0.05, 0.04], "mass_kg": 0.1,
     "friction": 0.6, "color_rgb": [200, 100, 100], "gtin": "036000291452", "symbology": "UPC-A",
     "label": {"face": "+y", "module_mm": 0.33, "bar_height_mm": 20}, "price_cents": 100})";

/// Writes a catalogue of the test boxes plus `extra_items` (more entries, each
/// starting with a comma) to `file_name`, with this process's id in its name, in
/// the temporary folder; returns its path. ctest runs each test as a process of its
/// own, side by side: with one shared name, one test read the file another had
/// just truncated (an empty catalogue).
inline std::string write_test_items(const std::string& extra_items = "",
                                    const std::string& file_name = "robot_sim_test_items.json") {
  const std::filesystem::path name(file_name);
  const auto path = std::filesystem::temp_directory_path() /
                    (name.stem().string() + "_" + std::to_string(::getpid()) +
                     name.extension().string());
  std::ofstream(path) << R"({"items": [)" << kTestBoxes << extra_items << "]}";
  return path.string();
}

/// Top-down grasp (approach -z) at `centre`, closing along base y.
inline GraspCommand top_down_grasp(const Eigen::Vector3d& centre, double spread,
                                   double depth = 0.02) {
  GraspCommand g;
  Eigen::Matrix3d r;
  r.col(0) = -Eigen::Vector3d::UnitZ();
  r.col(1) = Eigen::Vector3d::UnitY();
  r.col(2) = r.col(0).cross(r.col(1));
  g.pose.linear() = r;
  g.pose.translation() = centre;
  g.spread = spread;
  g.grasp_depth = depth;
  return g;
}

}  // namespace checkout::robot_sim::testing

#endif  // CHECKOUT_TESTS_ROBOT_SIM_TEST_ITEMS_H_
