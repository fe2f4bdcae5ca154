#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "catalogue.h"

namespace checkout::robot_sim {
namespace {

TEST(CatalogueTest, CheckDigits) {
  EXPECT_TRUE(gtin_check_ok("4006381333931"));
  EXPECT_TRUE(gtin_check_ok("036000291452"));
  EXPECT_FALSE(gtin_check_ok("036000291453"));
  EXPECT_FALSE(gtin_check_ok("03600029145x"));
  EXPECT_FALSE(gtin_check_ok("123"));
}

TEST(CatalogueTest, ShippedCatalogueHasThePapersTenItems) {
  const Catalogue c = Catalogue::load(Catalogue::default_path());
  for (const char* n : {"band_aid", "hydrocortisone_cream", "glue", "cotton_rounds", "deodorant", "soap_bar",
                        "duct_tape", "apricot_scrub", "soda_bottle", "tums"}) {
    const Item& it = c.find(n);
    EXPECT_TRUE(gtin_check_ok(it.gtin14)) << n;
    EXPECT_EQ(it.label.modules.size(), 95u) << n;
    EXPECT_GT(it.price_cents, 0) << n;
    // Graspable by a 9 cm gripper in some direction.
    const double smallest = it.shape == Shape::kBox ? 2 * std::min({it.half[0], it.half[1], it.half[2]}) : 2 * it.half[0];
    EXPECT_LT(smallest, 0.085) << n;
  }
}

TEST(CatalogueTest, BadGtinNamesTheItem) {
  const auto path = std::filesystem::temp_directory_path() / "robot_sim_bad_items.json";
  std::ofstream(path) << R"({"items": [{"name": "oops", "shape": "box", "size_m": [0.05, 0.05, 0.05],
    "mass_kg": 0.1, "friction": 0.5, "color_rgb": [1, 2, 3], "gtin": "036000291453",
    "symbology": "UPC-A", "label": {"face": "+x"}, "price_cents": 5}]})";
  try {
    Catalogue::load(path.string());
    FAIL() << "accepted a wrong check digit";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("oops"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace checkout::robot_sim
