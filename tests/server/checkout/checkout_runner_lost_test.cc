// Items that leave the table other than into the bag (issue 11 item 4), against
// the scripted fake robot: the recounts after a slip, a fault, a failed grasp, a
// place-back or a bag, and the suspicion they leave (lost_items.h). Split from
// checkout_runner_test.cc; the pile cases are in checkout_runner_pile_test.cc.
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

json items_scene(std::vector<json> items) { return {{"items", items}}; }

json item(const std::string& gtin, json extra = json::object()) {
  extra["gtin"] = gtin;
  return extra;
}

json signals_scene(std::vector<json> items) { return {{"signals", true}, {"items", items}}; }

TEST(CheckoutRunner, AnItemThatFellOffTheTableIsNotACompletedCheckout) {
  // The bottle is knocked off the table at the lift: the next frame is clear, but
  // nothing was scanned, so the run must not end "completed".
  Rig rig(signals_scene({item("05012345678900", {{"falls_at_lift", true}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.items, 0);
  EXPECT_THAT(r.reason, HasSubstr("an item slipped from the hand and is not on the table"));
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("slipped", "item_fell"));
}

// Read and sold, then lost on the way to the bag and off the table (the bag is
// beside it); another item is bagged after it. Bagging that one does not account
// for the lost one: the run asks a person, naming the item, and it is not charged.
TEST(CheckoutRunner, AnItemLostOnTheWayToTheBagIsNotACompletedCheckout) {
  Rig rig(items_scene({item("05012345678900", {{"drop_faults", 1}, {"drop_lost", true}}),
                       item("00012345678905", {{"spot", 2}})}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("an item fell on the way to the bag"));
  EXPECT_THAT(r.reason, HasSubstr("05012345678900"));
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("driver_fault", "item_fell"));
  const auto lines = rig.ledger.line_items(rig.id);
  ASSERT_EQ(lines.size(), 3u);
  ASSERT_TRUE(lines[1].voids_line.has_value());
  EXPECT_EQ(*lines[1].voids_line, lines[0].line_no);
  EXPECT_EQ(lines[2].gtin14, "00012345678905");
}

// The first item slips from the hand at the lift and off the table; the second is
// still there, so the table is not clear. The frame after the slip shows the
// table less covered by the first item's footprint: an item fell, a person looks
// (before, bagging the second item accounted for it and the run "completed").
TEST(CheckoutRunner, AnItemThatSlippedOffTheTableIsNoticedInTheNextFrame) {
  json scene = signals_scene({item("05012345678900", {{"falls_at_lift", true}}),
                              item("00012345678905", {{"spot", 2}})});
  scene["show_all_items"] = true;
  Rig rig(scene);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("an item slipped from the hand and is not on the table"));
  // Not a stop: the other item is bagged first, then a person is asked.
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("slipped", "item_fell"));
  const auto recount = rig.events_of("table.recount");
  ASSERT_GE(recount.size(), 1u);
  EXPECT_THAT(recount[0]["suspect"].get<std::string>(), HasSubstr("slipped from the hand"));
  // Two patches of 3 x 8 points 1 cm apart before, one after.
  EXPECT_GT(recount[0]["item_cells"].get<int>(), 0);
  EXPECT_LT(recount[0]["cells_now"].get<int>(), recount[0]["cells_before"].get<int>());
}

// The fake's frames have a point per square centimetre (1.25 cm3 of volume under
// one at 5 cm), a tenth of a real frame's: the volume rule scaled alike.
RunnerConfig sparse_frame_volume_rule() {
  RunnerConfig cfg;
  cfg.fell.gone_volume_m3 = 20e-6;
  return cfg;
}

// A 5 x 16 px item (the one handled first, scripted by `large`) and a 3 x 8 px
// neighbour apart from it, both in every frame.
json large_item_and_neighbour(json large) {
  large["patch_px"] = {5, 16};
  json scene = signals_scene({item("05012345678900", large), item("00012345678905", {{"spot", 2}})});
  scene["show_all_items"] = true;
  return scene;
}

// A large item is presented; its small neighbour leaves the table meanwhile (the
// arm's sweep: robot_sim eval seed, very-cluttered). The item is read and bagged,
// and the next frame is clear. Its footprint rule sees less than 0.6 of the bagged
// item's go, and the bag takes volume away on purpose: only the volume beyond the
// grasped blob's tells that the clear table cannot be believed.
TEST(CheckoutRunner, ANeighbourThatLeftWhileAnotherWasPresentedIsNoticed) {
  Rig rig(large_item_and_neighbour({{"neighbour_falls_at", "present"}}), sparse_frame_volume_rule());
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(r.reason, HasSubstr("may have left the table while another was bagged"));
  const auto recount = rig.events_of("table.recount");
  ASSERT_EQ(recount.size(), 1u);
  EXPECT_EQ(recount[0]["after"], "bagged");
  EXPECT_EQ(recount[0]["cells_now"], 0);
  EXPECT_LT(recount[0]["cells_expected"].get<int>(), 0.6 * recount[0]["item_cells"].get<int>());
}

// The grip is lost on the way to the bag: the item falls back on the table and
// knocks its neighbour off (robot_sim evaluation seed, session 15,
// very-cluttered #1: a soda bottle and a duct tape roll). The item is read and
// bagged on the next grasp; only a recount after the fault sees the neighbour go.
TEST(CheckoutRunner, ANeighbourKnockedOffByAnItemLostOnTheWayToTheBagIsNoticed) {
  Rig rig(large_item_and_neighbour({{"drop_faults", 1}, {"neighbour_falls_at", "drop_in_bag"}}),
          sparse_frame_volume_rule());
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.items, 1);
  const auto recount = rig.events_of("table.recount");
  ASSERT_FALSE(recount.empty());
  EXPECT_EQ(recount[0]["after"], "dropped");
  EXPECT_THAT(r.reason, HasSubstr("may have left the table"));
}

// A pile, one blob: a 5 x 16 px item (handled first, scripted by `first`) and,
// touching it from column 5, a neighbour of `second_px` (columns x rows).
json pile(json first, const std::vector<int>& second_px) {
  first["patch_px"] = {5, 16};
  json scene = signals_scene({item("05012345678900", first),
                              item("00012345678905", {{"column", 5}, {"patch_px", second_px}})});
  scene["show_all_items"] = true;
  return scene;
}

// A pile: a neighbour touching the item (one blob) leaves the table during the
// item's lift, and the item is read and bagged (robot_sim work seed 1,
// very-cluttered #1: cotton rounds beside the face scrub). Measured against the
// grasped blob nothing is missing; measured against the bagged item's pack size
// from the catalogue, an 8 x 14 cm item's worth is. Without a pack size, the run
// cannot tell and ends "completed".
TEST(CheckoutRunner, ANeighbourKnockedOffAPileDuringABagIsNoticedByThePackSize) {
  for (const bool pack_known : {true, false}) {
    Rig rig(pile({{"neighbour_falls_at", "lift"}}, {8, 14}));
    std::ofstream(rig.dir / "cat.json")
        << R"([{"gtin":"5012345678900","name":"Scrub","price_cents":529)"
        << (pack_known ? R"(,"pack_mm":[50,160,30]}])" : "}]");
    rig.ledger.seed_catalogue(rig.dir / "cat.json", "EUR");
    const auto r = rig.run();
    EXPECT_EQ(r.items, 1);
    const auto recount = rig.events_of("table.recount");
    ASSERT_EQ(recount.size(), 1u);
    EXPECT_EQ(recount[0]["after"], "bagged");
    EXPECT_EQ(recount[0]["cells_before"], recount[0]["item_cells"]) << "one blob";
    if (!pack_known) {
      EXPECT_EQ(r.state, "completed") << r.reason;
      continue;
    }
    EXPECT_EQ(r.state, "needs_attention") << recount[0].dump();
    EXPECT_THAT(r.reason, HasSubstr("may have left the table while another was bagged"));
    EXPECT_THAT(r.reason, HasSubstr("largest face covers at most 111 cm2"));
    EXPECT_THAT(rig.failure_kinds(), ElementsAre("item_fell"));
  }
}

// The lifted item slips out of a pile's blob and off the table: the blob is twice
// its footprint, so gone_share of the blob is not missing; the item's own footprint
// is (robot_sim work seed 3, cluttered #1 ended "completed" so).
TEST(CheckoutRunner, AnItemThatSlippedOutOfAPileAndOffTheTableIsNoticed) {
  Rig rig(pile({{"falls_at_lift", true}}, {5, 14}));
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(r.reason, HasSubstr("an item slipped from the hand and is not on the table"));
  const auto recount = rig.events_of("table.recount");
  ASSERT_GE(recount.size(), 1u);
  EXPECT_EQ(recount[0]["after"], "slipped");
  EXPECT_LT(recount[0]["cells_expected"].get<int>() - recount[0]["cells_now"].get<int>(),
            0.6 * recount[0]["item_cells"].get<int>());
}

// A neighbour riding on the lifted item falls off the table at the lift; the item
// is not read and is placed back. The frame after the place-back shows less raised
// than before the grasp: the run bags the item on the regrasp, then asks a person.
TEST(CheckoutRunner, ANeighbourThatLeftDuringTheLiftOfAnUnreadItemIsNoticed) {
  Rig rig(large_item_and_neighbour({{"neighbour_falls_at", "lift"}, {"readable_after_regrasps", 1}}),
          sparse_frame_volume_rule());
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(r.reason, HasSubstr("an item may have left the table: after an attempt that bagged "
                                  "nothing (barcode_not_found)"));
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("barcode_not_found", "item_fell"));
}

// A slip back onto the table covers what the item covered before: the run goes on.
TEST(CheckoutRunner, AnItemThatSlippedBackOntoTheTableIsGraspedAgain) {
  json scene = signals_scene({item("05012345678900", {{"lifts", {"slipped"}}}),
                              item("00012345678905", {{"spot", 2}})});
  scene["show_all_items"] = true;
  Rig rig(scene);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed") << r.reason;
  EXPECT_EQ(r.items, 2);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("slipped"));
  // Recounted after the slip and after each bag (the last on the clear frame);
  // none finds an item gone.
  const auto recount = rig.events_of("table.recount");
  ASSERT_EQ(recount.size(), 3u);
  EXPECT_EQ(recount[0]["after"], "slipped");
  EXPECT_EQ(recount[0]["cells_now"], recount[0]["cells_before"]);
  for (int k : {1, 2}) {
    EXPECT_EQ(recount[k]["after"], "bagged");
    EXPECT_GE(recount[k]["cells_now"].get<int>(), recount[k]["cells_expected"].get<int>());
    EXPECT_FALSE(recount[k].contains("suspect"));
  }
  EXPECT_EQ(recount[2]["cells_now"], 0);
}

// A grasp that collides knocks the item off the table, beside another that stays:
// the next frame shows the table uncovered by its footprint (before, bagging the
// other item hid the loss and the run "completed").
TEST(CheckoutRunner, AnItemKnockedOffTheTableByAFailedGraspIsNoticed) {
  json scene = items_scene({item("05012345678900", {{"grasps", {"collision"}}, {"knocked_off", true}}),
                            item("00012345678905", {{"spot", 2}})});
  scene["show_all_items"] = true;
  Rig rig(scene);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("an item was knocked off the table by a failed grasp"));
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("collision", "item_fell"));
}

// In a pile the grasped outline is the whole pile, and a knocked-off neighbour is a
// small share of it (here: the footprint rule made blind). The volume raised above
// the table says something left; the checkout goes on, bags the rest, and asks a
// person instead of ending "completed" (robot_sim work seed 1, very-cluttered #7).
TEST(CheckoutRunner, AVolumeGoneAfterAFailedGraspIsNotACompletedCheckout) {
  json scene = items_scene({item("05012345678900", {{"grasps", {"collision"}}, {"knocked_off", true}}),
                            item("00012345678905", {{"spot", 2}})});
  scene["show_all_items"] = true;
  RunnerConfig cfg;
  cfg.fell.gone_share = 2;
  cfg.fell.gone_volume_m3 = 1e-6;
  Rig rig(scene, cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("an item may have left the table"));
  EXPECT_THAT(r.reason, HasSubstr("collision"));
  EXPECT_EQ(r.items, 1);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("collision", "item_fell"));
}

// A suspicion does not stop the checkout; a person called for something else
// hears it too.
TEST(CheckoutRunner, APersonCalledForAnotherReasonAlsoHearsWhatTheRecountSuspects) {
  json scene = items_scene({item("05012345678900", {{"grasps", {"collision"}}, {"knocked_off", true}}),
                            item("00012345678905", {{"spot", 2}, {"read_views", json::array()}})});
  scene["show_all_items"] = true;
  Rig rig(scene);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("no barcode read after"));
  EXPECT_THAT(r.reason, HasSubstr("; also an item was knocked off the table by a failed grasp"));
}

// Robot_sim, work seed 1, cluttered #1: an apricot scrub placed back unread rolled
// off the table; the rest were bagged and the checkout ended "completed".
TEST(CheckoutRunner, AnItemPlacedBackUnreadThatRolledOffTheTableIsNoticed) {
  json scene = items_scene({item("05012345678900", {{"read_views", json::array()}, {"rolls_off_when_placed_back", true}}),
                            item("00012345678905", {{"spot", 2}})});
  scene["show_all_items"] = true;
  // The fake draws the item to handle next larger than the others, so when this
  // one is gone the frame covers 14 of its 18 cells less (78 %), not all of them.
  RunnerConfig cfg;
  cfg.fell.placed_back_gone_share = 0.7;
  Rig rig(scene, cfg);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "needs_attention");
  EXPECT_THAT(r.reason, HasSubstr("an item placed back on the table unread is not on it"));
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("barcode_not_found", "item_fell"));
}

// A place-back turns the item on purpose: a footprint that shrank but is still
// there (here the same item, placed back and then read) is no alarm.
TEST(CheckoutRunner, AnItemPlacedBackUnreadAndStillOnTheTableIsGraspedAgain) {
  json scene = items_scene({item("05012345678900", {{"readable_after_regrasps", 1}}),
                            item("00012345678905", {{"spot", 2}})});
  scene["show_all_items"] = true;
  Rig rig(scene);
  const auto r = rig.run();
  EXPECT_EQ(r.state, "completed");
  EXPECT_EQ(r.items, 2);
  EXPECT_THAT(rig.failure_kinds(), ElementsAre("barcode_not_found"));
  ASSERT_FALSE(rig.events_of("table.recount").empty());
  EXPECT_EQ(rig.events_of("table.recount").at(0)["after"], "barcode_not_found");
}

}  // namespace
}  // namespace checkout::runner
