// Items that leave a pile while another is bagged, against the scripted fake
// robot: where the table changed, beyond the bagged item's reach (lost_items.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "checkout/checkout_runner.h"
#include "server/checkout/runner_rig.h"

namespace checkout::runner {
namespace {

using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Rig = testing::RunnerRig;

// One blob of three touching patches, 1 cm per pixel: the item handled first
// (5 x 8 px, grasped at its first pixel, its corner), a middle item (5 x 6 px)
// and, beyond it, a far item (8 x 2 px) that leaves the table while the first is
// presented when `falls`. The far item lies 10-18 cm from the grasp.
json chain(bool falls) {
  json first{{"gtin", "05012345678900"}, {"column", 0}, {"patch_px", {5, 8}}};
  if (falls) first["neighbour_falls_at"] = "present";
  return {{"signals", true},
          {"show_all_items", true},
          {"items",
           {first,
            {{"gtin", "04006381333931"}, {"column", 10}, {"patch_px", {8, 2}}},
            {{"gtin", "00012345678905"}, {"column", 5}, {"patch_px", {5, 6}}}}}};
}

// The table loses less than the first item's face could cover (a 50 x 80 mm
// pack: 59 cm2 with a cell around it), and the blob held it all: the face and
// volume rules do not tell. But 14 cm2 of it lay farther from the grasp than
// a 50 x 80 mm pack reaches (10 cm), and nothing was newly covered: an item left.
// Without a pack size there is no reach and the run ends "completed"; with
// nothing gone it does too.
TEST(CheckoutRunnerPile, AnItemThatLeftAPileFarFromTheBaggedOneIsNoticedWhereTheTableChanged) {
  for (const bool falls : {true, false}) {
    for (const bool pack_known : {true, false}) {
      Rig rig(chain(falls));
      std::ofstream(rig.dir / "cat.json")
          << R"([{"gtin":"5012345678900","name":"Plasters","price_cents":649)"
          << (pack_known ? R"(,"pack_mm":[50,80,30]}])" : "}]");
      rig.ledger.seed_catalogue(rig.dir / "cat.json", "EUR");
      const auto r = rig.run();
      const auto recount = rig.events_of("table.recount");
      ASSERT_GE(recount.size(), 1u);
      EXPECT_EQ(recount[0]["after"], "bagged");
      EXPECT_EQ(recount[0]["cells_before"], recount[0]["item_cells"]) << "one blob";
      if (!falls || !pack_known) {
        EXPECT_EQ(r.state, "completed") << r.reason << recount[0].dump();
        EXPECT_EQ(r.items, falls ? 2 : 3);
        continue;
      }
      EXPECT_EQ(r.state, "needs_attention") << recount[0].dump();
      EXPECT_EQ(r.items, 2);
      EXPECT_LT(recount[0]["cells_before"].get<double>() - recount[0]["cells_now"].get<double>() -
                    recount[0]["bagged_face_cm2"].get<double>(),
                12);
      EXPECT_THAT(r.reason, HasSubstr("where the bagged item cannot have lain (over 10 cm"));
      EXPECT_THAT(rig.failure_kinds(), ElementsAre("item_fell"));
    }
  }
}

}  // namespace
}  // namespace checkout::runner
