#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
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

// Issue 11 item 5: the flat and small pharmacy items, at their pack sizes, each
// with a label a 9 cm gripper can leave uncovered from above.
TEST(CatalogueTest, ShippedCatalogueHasTheFlatPharmacyItems) {
  const Catalogue c = Catalogue::load(Catalogue::default_path());
  auto thinnest = [](const Item& it) { return 2 * std::min({it.half[0], it.half[1], it.half[2]}); };
  const Item& blister = c.find("paracetamol_16");
  EXPECT_EQ(blister.shape, Shape::kBox);
  EXPECT_GE(thinnest(blister), 0.010);
  EXPECT_LE(thinnest(blister), 0.016);
  const Item& plasters = c.find("blister_plasters");
  EXPECT_EQ(plasters.shape, Shape::kBox);
  EXPECT_LT(thinnest(plasters), 0.010);
  // The label on a large face: a carton lying flat shows it up or down, never
  // under a pad on the thin sides.
  for (const Item* it : {&blister, &plasters}) {
    EXPECT_FALSE(it->label.wrapped) << it->name;
    EXPECT_DOUBLE_EQ(it->half[it->label.axis], std::min({it->half[0], it->half[1], it->half[2]}))
        << it->name;
  }
  const Item& tube = c.find("antiseptic_cream_tube");
  EXPECT_GE(tube.parts.size(), 3u);  // body, cap, flattening, crimp
  EXPECT_TRUE(tube.label.wrapped);
  EXPECT_TRUE(tube.label.ladder);  // a 28 mm tube: the symbol runs along it
  double crimp = 1;
  for (const ItemPart& p : tube.parts)
    if (p.shape == Shape::kBox)
      crimp = std::min(crimp, 2 * std::min({p.half[0], p.half[1], p.half[2]}));
  EXPECT_LE(crimp, 0.004) << "the crimped end is flat";
  const Item& bottle = c.find("cough_syrup");
  EXPECT_EQ(bottle.shape, Shape::kCylinder);
  EXPECT_LT(2 * bottle.half[0], 0.06);
  for (const Item* it : {&blister, &plasters, &tube, &bottle}) {
    EXPECT_TRUE(gtin_check_ok(it->gtin14)) << it->name;
    EXPECT_EQ(it->label.modules.size(), 95u) << it->name;
    EXPECT_LT(it->mass_kg, 0.3) << it->name;
  }
}

// Issue 11r: GS1's placement rule for curved surfaces. A picket-fence UPC-A at
// 100 % (37.3 mm with quiet zones) turns its ends more than 30 deg away from the
// surface at its centre on a diameter under 71 mm: there it is printed in ladder
// orientation. The glue's and the soda bottle's picket fences read only within
// ~10 deg of facing the camera (README "Curved labels").
TEST(CatalogueTest, GlueAndSodaBottleLabelsAreInLadderOrientation) {
  const Catalogue c = Catalogue::load(Catalogue::default_path());
  for (const char* n : {"glue", "soda_bottle"}) {
    const Item& it = c.find(n);
    ASSERT_TRUE(it.label.wrapped) << n;
    const double d = 2 * it.parts[it.label_part].half[0];
    const double half_turn_deg = 113 * it.label.module_m / d * 180 / M_PI;
    EXPECT_GT(half_turn_deg, 30) << n << ": " << d * 1000 << " mm";
    EXPECT_TRUE(it.label.ladder) << n;
  }
}

TEST(CatalogueTest, CylinderLabelsOnAnEndOrAlongTheAxis) {
  const auto path = std::filesystem::temp_directory_path() / "robot_sim_cylinder_labels.json";
  auto write = [&](const char* label) {
    std::ofstream(path)
        << R"({"items": [{"name": "roll", "shape": "cylinder", "size_m": [0.08, 0.05],
      "mass_kg": 0.1, "friction": 0.5, "color_rgb": [1, 2, 3], "gtin": "036000291452",
      "symbology": "UPC-A", "label": )"
        << label << R"(, "price_cents": 5}]})";
  };
  write(R"({"face": "-z"})");
  Label l = Catalogue::load(path.string()).find("roll").label;
  EXPECT_FALSE(l.wrapped);
  EXPECT_EQ(l.axis, 2);
  EXPECT_EQ(l.sign, -1);
  write(R"({"face": "side", "orientation": "ladder"})");
  l = Catalogue::load(path.string()).find("roll").label;
  EXPECT_TRUE(l.wrapped);
  EXPECT_TRUE(l.ladder);
  for (const char* bad : {R"({"face": "+x"})", R"({"face": "+z", "orientation": "ladder"})",
                          R"({"face": "side", "orientation": "diagonal"})"}) {
    write(bad);
    EXPECT_THROW(Catalogue::load(path.string()), std::runtime_error) << bad;
  }
}

TEST(CatalogueTest, NovelCatalogueIsDisjointAndHasCompoundObjects) {
  const Catalogue main = Catalogue::load(Catalogue::default_path());
  const Catalogue novel = Catalogue::load(CHECKOUT_ROBOT_SIM_NOVEL_ITEMS);
  ASSERT_GE(novel.items().size(), 6u);
  int compound = 0;
  for (const Item& it : novel.items()) {
    EXPECT_LT(main.index_of(it.name), 0) << it.name << " is in both catalogues";
    for (const Item& m : main.items()) EXPECT_NE(m.gtin14, it.gtin14) << it.name;
    compound += it.parts.size() > 1;
    double mass = 0;
    for (const ItemPart& p : it.parts) mass += p.mass_kg;
    EXPECT_NEAR(mass, it.mass_kg, 1e-9) << it.name;
  }
  EXPECT_GE(compound, 3);
  int main_compound = 0;
  for (const Item& it : main.items()) main_compound += it.parts.size() > 1;
  EXPECT_GE(main_compound, 3);
}

TEST(CatalogueTest, CompoundPartsPlaceAndTurnAndSizeTheBound) {
  const auto path = std::filesystem::temp_directory_path() / "robot_sim_compound_items.json";
  std::ofstream(path) << R"({"items": [{"name": "bottle", "shape": "compound", "parts": [
      {"shape": "cylinder", "size_m": [0.06, 0.10]},
      {"shape": "cylinder", "size_m": [0.02, 0.04], "pos_m": [0, 0, 0.07]},
      {"shape": "capsule", "size_m": [0.01, 0.03], "pos_m": [0.04, 0, 0], "axis": "x"}],
    "mass_kg": 0.3, "friction": 0.5, "color_rgb": [1, 2, 3], "gtin": "036000291452",
    "symbology": "UPC-A", "label": {"face": "side", "part": 0}, "price_cents": 5}]})";
  const Catalogue c = Catalogue::load(path.string());
  const Item& b = c.find("bottle");
  ASSERT_EQ(b.parts.size(), 3u);
  EXPECT_EQ(b.shape, Shape::kCylinder);
  EXPECT_TRUE(b.label.wrapped);
  EXPECT_NEAR(b.bounding_radius(), 0.07 + std::hypot(0.01, 0.02), 1e-9);
  // x: the capsule's far cap at 0.04 + 0.03 / 2; z: the neck's top at 0.07 + 0.02.
  const auto e = b.extent_m();
  EXPECT_NEAR(e[0], 0.03 + 0.055, 1e-9);
  EXPECT_NEAR(e[1], 0.06, 1e-9);
  EXPECT_NEAR(e[2], 0.05 + 0.09, 1e-9);
  // axis x: the capsule's own z axis turned onto the item's x axis.
  const auto& q = b.parts[2].quat;
  const Eigen::Vector3d z = Eigen::Quaterniond(q[0], q[1], q[2], q[3]) * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(z.x(), 1.0, 1e-9);
  EXPECT_GT(b.parts[0].mass_kg, b.parts[1].mass_kg);
}

// The pack size the ledger is given is the item's bounding box rounded up to
// whole mm (a product master's outer pack): a catalogue edited on one side only fails.
TEST(CatalogueTest, EveryShippedItemsPackSizeIsItsBoundingBox) {
  for (const std::string& path :
       {Catalogue::default_path(), std::string(CHECKOUT_ROBOT_SIM_NOVEL_ITEMS)}) {
    const Catalogue cat = Catalogue::load(path);
    for (const Item& it : cat.items()) {
      const auto e = it.extent_m();
      for (int i = 0; i < 3; ++i) {
        EXPECT_GE(it.pack_mm[i], 1000 * e[i] - 1e-6) << it.name << " side " << i;
        EXPECT_LT(it.pack_mm[i], 1000 * e[i] + 1) << it.name << " side " << i;
      }
    }
  }
}

TEST(CatalogueTest, CompoundErrorsNameTheField) {
  const auto path = std::filesystem::temp_directory_path() / "robot_sim_bad_compound.json";
  std::ofstream(path) << R"({"items": [{"name": "lump", "shape": "compound", "parts": [
      {"shape": "box", "size_m": [0.06, 0.05, 0.04]}, {"shape": "box", "size_m": [0.02, 0.02, 0.02]}],
    "mass_kg": 0.3, "friction": 0.5, "color_rgb": [1, 2, 3], "gtin": "036000291452",
    "symbology": "UPC-A", "label": {"face": "+x", "part": 5}, "price_cents": 5}]})";
  try {
    Catalogue::load(path.string());
    FAIL() << "accepted a label on a part that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("label.part"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lump"), std::string::npos) << e.what();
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
