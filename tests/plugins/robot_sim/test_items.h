// A tiny catalogue of test solids written to a temporary file.
#ifndef CHECKOUT_TESTS_ROBOT_SIM_TEST_ITEMS_H_
#define CHECKOUT_TESTS_ROBOT_SIM_TEST_ITEMS_H_

#include <filesystem>
#include <fstream>
#include <string>

namespace checkout::robot_sim::testing {

/// Writes a catalogue with "kilo_box" (1 kg, mu 0.5, 6 cm cube) and "small_box"
/// (0.1 kg, mu 0.6, 30 x 50 x 40 mm) and returns its path.
inline std::string write_test_items() {
  const auto path = std::filesystem::temp_directory_path() / "robot_sim_test_items.json";
  std::ofstream(path) << R"({"items": [
    {"name": "kilo_box", "shape": "box", "size_m": [0.06, 0.06, 0.06], "mass_kg": 1.0,
     "friction": 0.5, "color_rgb": [200, 200, 200], "gtin": "4006381333931", "symbology": "EAN-13",
     "label": {"face": "+x", "module_mm": 0.33, "bar_height_mm": 20}, "price_cents": 100},
    {"name": "small_box", "shape": "box", "size_m": [0.03, 0.05, 0.04], "mass_kg": 0.1,
     "friction": 0.6, "color_rgb": [200, 100, 100], "gtin": "036000291452", "symbology": "UPC-A",
     "label": {"face": "+y", "module_mm": 0.33, "bar_height_mm": 20}, "price_cents": 100}]})";
  return path.string();
}

}  // namespace checkout::robot_sim::testing

#endif  // CHECKOUT_TESTS_ROBOT_SIM_TEST_ITEMS_H_
