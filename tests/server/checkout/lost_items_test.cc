#include "checkout/lost_items.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "checkout/table_footprint.h"
#include "server/checkout/table_frames.h"

namespace checkout::runner {
namespace {

using testing::TableFrame;

std::vector<TableBlob> blobs_of(const TableFrame& fr) {
  std::vector<TableBlob> blobs;
  check_table(fr.f, {}, &blobs);
  return blobs;
}

checkout_grasp grasp_at(double x, double y, double closing_x = 1, double closing_y = 0) {
  checkout_grasp g{};
  g.pose.position[0] = x;
  g.pose.position[1] = y;
  g.closing[0] = closing_x;
  g.closing[1] = closing_y;
  return g;
}

// A box lying at (x, y): `lx` along x, `ly` along y, `h` high.
auto box(double x, double y, double lx, double ly, double h) {
  return [=](double bx, double by) {
    return std::abs(bx - x) < lx / 2 && std::abs(by - y) < ly / 2 ? h : 0.0;
  };
}

TEST(TableFootprint, TheVolumeUnderTheRaisedSurface) {
  const TableFrame fr(box(0.6, 0, 0.10, 0.05, 0.04), 0.001, 1);
  const std::vector<TableBlob> b = blobs_of(fr);
  // 200 cm^3, give or take the cells its edges cut.
  EXPECT_NEAR(covered_volume(b, 0.005) * 1e6, 200, 30);
  EXPECT_NEAR(covered_cells(b, 0.01), 50, 12);
  EXPECT_THROW(covered_volume(b, 0), std::logic_error);
}

// A pile is one blob: the footprint rule measures the gone item against the whole
// pile; the volume says that a neighbour knocked off it may be gone, and a table
// that looks clear later is not believed.
TEST(LostItems, ANeighbourKnockedOffAPileIsMissedByItsVolume) {
  const auto big = box(0.58, 0, 0.12, 0.10, 0.06), small = box(0.655, 0, 0.04, 0.06, 0.05);
  const TableFrame pile([&](double x, double y) { return std::max(big(x, y), small(x, y)); }, 0.001, 2);
  const TableFrame after(big, 0.001, 3);
  LostItems lost({});
  nlohmann::json ev;
  lost.recount(true, blobs_of(pile), &ev);
  EXPECT_FALSE(lost.suspicion());
  ASSERT_EQ(blobs_of(pile).size(), 1u);
  lost.before_grasp(blobs_of(pile), grasp_at(0.58, 0));
  lost.after_attempt("collision");
  EXPECT_FALSE(lost.unaccounted_when_clear());
  lost.recount(true, blobs_of(after), &ev);
  ASSERT_TRUE(ev.contains("suspect"));
  EXPECT_NEAR(ev["volume_before_cm3"].get<double>() - ev["volume_now_cm3"].get<double>(), 120, 30);
  const auto why = lost.unaccounted_when_clear();
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("collision"), std::string::npos) << *why;
  EXPECT_NE(why->find("may have left the table"), std::string::npos) << *why;
  EXPECT_NE(why->find("cm3"), std::string::npos) << *why;
  lost.clear();  // a person saw to the table
  EXPECT_FALSE(lost.unaccounted_when_clear());
}

// Placed back on its end, a flat box covers a fraction of the table it did, under
// about the same volume: not gone.
TEST(LostItems, ABoxPlacedBackOnItsEndIsNotGone) {
  const TableFrame flat(box(0.6, 0, 0.10, 0.06, 0.03), 0.001, 4);
  const TableFrame on_end(box(0.6, 0, 0.03, 0.06, 0.10), 0.001, 5);
  LostItems lost({});
  nlohmann::json ev;
  lost.recount(true, blobs_of(flat), &ev);
  lost.before_grasp(blobs_of(flat), grasp_at(0.6, 0));
  lost.after_attempt("barcode_not_found");
  lost.recount(true, blobs_of(on_end), &ev);
  EXPECT_LT(ev["cells_now"].get<int>(), ev["cells_before"].get<int>() / 2);
  EXPECT_FALSE(ev.contains("suspect"));
  EXPECT_FALSE(lost.unaccounted_when_clear());
}

// Stood on its long edge by the place-back, a flat 10 mm carton covers less than
// a tenth of what it did: the footprint alone would call it gone, its volume says
// it is there.
TEST(LostItems, ACartonPlacedBackOnItsEdgeIsNotGoneThoughItsFootprintAlmostIs) {
  const TableFrame lying(box(0.6, 0, 0.05, 0.24, 0.01), 0.001, 11);
  const TableFrame standing(box(0.6, 0, 0.05, 0.01, 0.24), 0.001, 12);
  const TableFrame gone([](double, double) { return 0.0; }, 0.001, 13);
  for (const TableFrame* after : {&standing, &gone}) {
    LostItems lost({});
    nlohmann::json ev;
    lost.recount(true, blobs_of(lying), &ev);
    lost.before_grasp(blobs_of(lying), grasp_at(0.6, 0));
    lost.after_attempt("barcode_not_found");
    lost.recount(true, blobs_of(*after), &ev);
    if (after == &standing) {
      EXPECT_GE(ev["cells_expected"].get<int>() - ev["cells_now"].get<int>(),
                0.9 * ev["item_cells"].get<int>())
          << ev.dump();
      EXPECT_FALSE(ev.contains("suspect")) << ev.dump();
    } else {
      ASSERT_TRUE(ev.contains("suspect")) << ev.dump();
      EXPECT_NE(ev["suspect"].get<std::string>().find("placed back on the table unread"),
                std::string::npos);
    }
  }
}

// A bag takes an item's volume away on purpose, at most its blob's: no suspicion.
TEST(LostItems, ABagTakesAwayAtMostTheGraspedBlobsVolume) {
  const auto a = box(0.56, -0.06, 0.08, 0.05, 0.05), b = box(0.66, 0.06, 0.06, 0.05, 0.05);
  const TableFrame both([&](double x, double y) { return std::max(a(x, y), b(x, y)); }, 0.001, 6);
  const TableFrame one(b, 0.001, 7);
  LostItems lost({});
  nlohmann::json ev;
  lost.recount(true, blobs_of(both), &ev);
  lost.before_grasp(blobs_of(both), grasp_at(0.56, -0.06));
  lost.after_attempt("bagged");
  lost.recount(true, blobs_of(one), &ev);
  EXPECT_FALSE(lost.unaccounted_when_clear());
  EXPECT_NEAR(ev["item_volume_cm3"].get<double>(), 200, 30);
  lost.before_grasp(blobs_of(one), grasp_at(0.66, 0.06));
  lost.after_attempt("missed");
  const TableFrame empty([](double, double) { return 0.0; }, 0.001, 8);
  lost.recount(true, blobs_of(empty), &ev);
  ASSERT_TRUE(lost.unaccounted_when_clear());  // the footprint rule
  EXPECT_NE(lost.unaccounted_when_clear()->find("knocked off"), std::string::npos);
}

// The bagged item came from a pile (one blob with a small box touching it); a
// separate neighbour left the table meanwhile (robot_sim: knocked off by the arm
// while the other was presented). Its footprint is under 0.6 of the pile's, so
// only the volume, beyond what the pile held, tells.
TEST(LostItems, ANeighbourThatLeftWhileAnotherWasBaggedIsMissedByItsVolume) {
  const auto big = box(0.58, 0, 0.12, 0.10, 0.06), small = box(0.65, 0, 0.03, 0.04, 0.04);
  const auto other = box(0.60, 0.11, 0.06, 0.05, 0.07);
  const TableFrame before(
      [&](double x, double y) {
        return std::max({big(x, y), small(x, y), other(x, y)});
      },
      0.001, 9);
  const TableFrame after(small, 0.001, 10);
  ASSERT_EQ(blobs_of(before).size(), 2u);
  LostItems lost({});
  nlohmann::json ev;
  lost.recount(true, blobs_of(before), &ev);
  lost.before_grasp(blobs_of(before), grasp_at(0.58, 0));
  lost.after_attempt("bagged");
  lost.recount(true, blobs_of(after), &ev);
  ASSERT_TRUE(ev.contains("suspect")) << ev.dump();
  EXPECT_LT(ev["cells_expected"].get<int>() - ev["cells_now"].get<int>(),
            0.6 * ev["item_cells"].get<int>());  // the footprint rule would not tell
  const auto why = lost.unaccounted_when_clear();
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("while another was bagged"), std::string::npos) << *why;
  // 210 cm3 gone, less the 48 cm3 of the small box left of the pile.
  EXPECT_NE(why->find("cm3 less"), std::string::npos) << *why;
}

// A tube lying on a box (pile), the box alone (gone: the tube off the table or
// out of view), and the tube beside the box (back).
struct TubeOnABox {
  std::function<double(double, double)> big = box(0.58, 0, 0.12, 0.10, 0.05),
                                        tube = box(0.58, 0.06, 0.11, 0.03, 0.02),
                                        beside = box(0.58, -0.09, 0.11, 0.03, 0.02);
  TableFrame pile{[this](double x, double y) { return std::max(big(x, y), tube(x, y)); }, 0.001,
                  25};
  TableFrame gone{big, 0.001, 26};
  TableFrame back{[this](double x, double y) { return std::max(big(x, y), beside(x, y)); }, 0.001,
                  27};
};

// A tube lifted out of a pile slips from the hand. Off the table, the pile's blob
// (the grasped blob) is three times its footprint, so gone_share of it is not
// missing; the tube's own footprint is (robot_sim work seed 3, cluttered #1: the
// checkout ended "completed"). Back on the table beside the pile, nothing is.
TEST(LostItems, AnItemThatSlippedOutOfAPileAndOffTheTableIsMissed) {
  const TubeOnABox scene;
  const TableFrame &pile = scene.pile, &gone = scene.gone, &back = scene.back;
  ASSERT_EQ(blobs_of(pile).size(), 1u);
  for (const double slip_gone_m2 : {30e-4, 1.0}) {
    for (const bool off : {true, false}) {
      FellConfig cfg;
      cfg.slip_gone_m2 = slip_gone_m2;
      LostItems lost(cfg);
      nlohmann::json ev;
      lost.recount(true, blobs_of(pile), &ev);
      lost.before_grasp(blobs_of(pile), grasp_at(0.58, 0.06));
      lost.after_attempt("slipped");
      lost.recount(true, blobs_of(off ? gone : back), &ev);
      EXPECT_LT(ev["cells_expected"].get<int>() - ev["cells_now"].get<int>(),
                0.6 * ev["item_cells"].get<int>());  // the blob's share would not tell
      const bool missed = off && slip_gone_m2 < 1;
      ASSERT_EQ(lost.unaccounted_when_clear().has_value(), missed) << ev.dump();
      if (missed) {
        EXPECT_THAT(*lost.unaccounted_when_clear(), ::testing::HasSubstr("slipped from the hand"));
      }
    }
  }
}

TEST(LostItems, ASlipSuspicionIsWithdrawnWhenAFrameBeforeTheNextBagShowsTheTableAsBefore) {
  // The tube out of view, then pushed back beside the box.
  const TubeOnABox scene;
  const TableFrame &pile = scene.pile, &gone = scene.gone, &back = scene.back;
  const auto slipped_out = [&](LostItems& lost) {
    nlohmann::json ev;
    lost.recount(true, blobs_of(pile), &ev);
    lost.before_grasp(blobs_of(pile), grasp_at(0.58, 0.06));
    lost.after_attempt("slipped");
    lost.recount(true, blobs_of(gone), &ev);
    ASSERT_TRUE(lost.suspicion().has_value()) << ev.dump();
  };
  {
    LostItems lost{FellConfig{}};
    slipped_out(lost);
    nlohmann::json ev;
    lost.recount(true, blobs_of(gone), &ev);  // still out of view: kept
    EXPECT_TRUE(lost.suspicion().has_value());
    lost.recount(true, blobs_of(back), &ev);
    EXPECT_FALSE(lost.suspicion().has_value()) << ev.dump();
    ASSERT_TRUE(ev.contains("withdrawn")) << ev.dump();
    EXPECT_THAT(ev["withdrawn"]["suspicion"].get<std::string>(),
                ::testing::HasSubstr("slipped from the hand"));
    EXPECT_FALSE(lost.unaccounted_when_clear().has_value());
  }
  {
    // The box is bagged before the tube shows again: the table before the slip
    // is no measure any more, and the suspicion stays.
    LostItems lost{FellConfig{}};
    slipped_out(lost);
    nlohmann::json ev;
    lost.before_grasp(blobs_of(gone), grasp_at(0.58, 0));
    lost.after_attempt("bagged");
    lost.recount(true, blobs_of(back), &ev);
    EXPECT_TRUE(lost.suspicion().has_value()) << ev.dump();
    EXPECT_FALSE(ev.contains("withdrawn"));
  }
}

// The bound on what one bagged item covers holds at its worst turn on the cells.
TEST(TableFootprint, ALyingItemCoversAtMostItsLargestFaceGrownByACell) {
  EXPECT_NEAR(largest_face_cells({0.05, 0.05, 0.08}, 0.01), 40 + std::sqrt(2.0) * 13 + 1, 1e-9);
  const double c45 = std::sqrt(0.5);
  for (const double turn : {0.0, 0.3, c45}) {
    const double cs = std::cos(turn), sn = std::sin(turn);
    const TableFrame fr(
        [&](double x, double y) {
          const double u = cs * (x - 0.6) + sn * y, v = -sn * (x - 0.6) + cs * y;
          return std::abs(u) < 0.04 && std::abs(v) < 0.025 ? 0.05 : 0.0;
        },
        0.001, 20);
    EXPECT_LE(covered_cells(blobs_of(fr), 0.01), largest_face_cells({0.08, 0.05, 0.05}, 0.01))
        << "turned " << turn;
  }
  EXPECT_THROW(largest_face_cells({0.1, 0.1, 0.1}, 0), std::logic_error);
}

// Two boxes touching are one blob. The bag takes one; the other fell off the table
// meanwhile (robot_sim: knocked off by the lift). Measured against the blob, the
// table lost no more than the grasped blob held; measured against the bagged
// item's pack, it lost a whole item more.
TEST(LostItems, ANeighbourKnockedOffAPileWhileAnotherWasBaggedIsMissedByThePackSize) {
  const auto a = box(0.56, -0.02, 0.08, 0.05, 0.05), b = box(0.635, -0.02, 0.07, 0.06, 0.04);
  const TableFrame pile([&](double x, double y) { return std::max(a(x, y), b(x, y)); }, 0.001, 21);
  const TableFrame empty([](double, double) { return 0.0; }, 0.001, 22);
  ASSERT_EQ(blobs_of(pile).size(), 1u);
  const std::array<double, 3> a_pack{0.08, 0.05, 0.05};
  for (const bool known : {false, true}) {
    LostItems lost({});
    nlohmann::json ev;
    lost.recount(true, blobs_of(pile), &ev);
    lost.before_grasp(blobs_of(pile), grasp_at(0.56, -0.02));
    lost.after_attempt("bagged", known ? std::optional(a_pack) : std::nullopt);
    lost.recount(true, blobs_of(empty), &ev);
    if (!known) {
      EXPECT_FALSE(lost.unaccounted_when_clear()) << ev.dump();  // the blind spot this closes
      continue;
    }
    EXPECT_NEAR(ev["bagged_face_cm2"].get<double>(), 59, 1);
    const auto why = lost.unaccounted_when_clear();
    ASSERT_TRUE(why.has_value()) << ev.dump();
    EXPECT_NE(why->find("while another was bagged"), std::string::npos) << *why;
    EXPECT_NE(why->find("largest face covers at most 59 cm2"), std::string::npos) << *why;
  }
}

// The same pile, and only the bagged item left: nothing is suspected.
TEST(LostItems, ABagFromAPileTakesAwayNoMoreThanTheBaggedPack) {
  const auto a = box(0.56, -0.02, 0.08, 0.05, 0.05), b = box(0.635, -0.02, 0.07, 0.06, 0.04);
  const TableFrame pile([&](double x, double y) { return std::max(a(x, y), b(x, y)); }, 0.001, 23);
  const TableFrame rest(b, 0.001, 24);
  LostItems lost({});
  nlohmann::json ev;
  lost.recount(true, blobs_of(pile), &ev);
  lost.before_grasp(blobs_of(pile), grasp_at(0.56, -0.02));
  lost.after_attempt("bagged", std::array<double, 3>{0.05, 0.08, 0.05});
  lost.recount(true, blobs_of(rest), &ev);
  EXPECT_FALSE(ev.contains("suspect")) << ev.dump();
  EXPECT_FALSE(lost.unaccounted_when_clear());
}

// A held item lay within its farthest corner of the grasp: half its second side
// across the pads, its whole longest side along them.
TEST(TableFootprint, AHeldItemLayWithinItsReachOfTheGrasp) {
  const GraspReach r = pack_reach(grasp_at(0.6, 0), {0.05, 0.095, 0.08}, 0.02);
  EXPECT_NEAR(r.radius_m, std::hypot(0.095, 0.04) + 0.02, 1e-9);
  EXPECT_FALSE(r.beyond(0.6, 0.12));
  EXPECT_TRUE(r.beyond(0.6, 0.13));
  EXPECT_TRUE(r.beyond(0.7, -0.08));
}

// What left beyond the reach, and what came anywhere: a box taken from the grasp
// counts nothing; one far from it counts its footprint and volume; a box that
// only moved counts about as much new as gone.
TEST(TableFootprint, FarChangeCountsWhatLeftBeyondTheReachAndWhatCameAnywhere) {
  const auto near = box(0.6, -0.06, 0.06, 0.05, 0.05), far = box(0.6, 0.08, 0.05, 0.05, 0.04);
  const auto moved = box(0.54, 0.10, 0.05, 0.05, 0.04);
  const TableFrame both([&](double x, double y) { return std::max(near(x, y), far(x, y)); }, 0.001,
                        30);
  const TableFrame empty([](double, double) { return 0.0; }, 0.001, 31);
  const TableFrame only_far(far, 0.001, 32), only_moved(moved, 0.001, 33);
  const std::vector<CellTop> before = cell_tops(blobs_of(both), 0.01);
  const GraspReach reach = pack_reach(grasp_at(0.6, -0.06), {0.06, 0.05, 0.05}, 0.02);
  const FarChange taken = far_change(before, cell_tops(blobs_of(only_far), 0.01), reach, 0.01);
  EXPECT_LE(taken.gone_m2, 2e-4);  // a cell or two at the far box's noisy edge
  EXPECT_LE(taken.lost_m3, 10e-6);
  const FarChange left = far_change(before, cell_tops(blobs_of(empty), 0.01), reach, 0.01);
  EXPECT_NEAR(left.gone_m2 * 1e4, 25, 12);
  EXPECT_NEAR(left.lost_m3 * 1e6, 100, 40);
  EXPECT_EQ(left.new_m2, 0);
  const FarChange shifted = far_change(before, cell_tops(blobs_of(only_moved), 0.01), reach, 0.01);
  EXPECT_GT(shifted.gone_m2, 0);
  EXPECT_NEAR(shifted.gone_m2 - shifted.new_m2, 0, 4e-4) << "as much came as went";
  EXPECT_NEAR(shifted.lost_m3 - shifted.gained_m3, 0, 10e-6);
  EXPECT_THROW(far_change(before, before, reach, 0), std::logic_error);
}

// One pile across the table: a band-aid box standing at one end (bagged), a
// lying tube, a standing bottle at the far end. The bottle leaves the table while
// the box is presented (robot_sim work seed 4, very-cluttered #5, the arm's
// sweep). The table lost less than the box's face could cover, and the pile's
// blob held it all; but it lost it 20 cm from the grasp, where the box never lay.
// The bottle pushed along the table instead, and no suspicion.
TEST(LostItems, ANeighbourThatLeftAPileFarFromTheBaggedItemIsMissedWhereTheTableChanged) {
  const auto band_aid = box(0.6, -0.12, 0.038, 0.08, 0.095),
             tube = box(0.6, -0.015, 0.05, 0.165, 0.05);
  const auto bottle = box(0.6, 0.09, 0.056, 0.056, 0.10),
             pushed = box(0.68, 0.09, 0.056, 0.056, 0.10);
  const TableFrame pile(
      [&](double x, double y) {
        return std::max({band_aid(x, y), tube(x, y), bottle(x, y)});
      },
      0.001, 34);
  const TableFrame gone(tube, 0.001, 35);
  const TableFrame moved([&](double x, double y) { return std::max(tube(x, y), pushed(x, y)); },
                         0.001, 36);
  ASSERT_EQ(blobs_of(pile).size(), 1u);
  const std::array<double, 3> band_aid_pack{0.095, 0.08, 0.038};
  for (const TableFrame* after : {&gone, &moved}) {
    for (const bool known : {true, false}) {
      LostItems lost({});
      nlohmann::json ev;
      lost.recount(true, blobs_of(pile), &ev);
      lost.before_grasp(blobs_of(pile), grasp_at(0.6, -0.12));
      lost.after_attempt("bagged", known ? std::optional(band_aid_pack) : std::nullopt);
      lost.recount(true, blobs_of(*after), &ev);
      if (!known) {
        EXPECT_FALSE(lost.unaccounted_when_clear()) << ev.dump();  // no pack: no reach
        continue;
      }
      // The face bound and the blob's volume alone would not tell.
      EXPECT_LT((ev["cells_before"].get<double>() - ev["cells_now"].get<double>()) -
                    ev["bagged_face_cm2"].get<double>(),
                1e4 * FellConfig{}.bag_excess_m2)
          << ev.dump();
      EXPECT_EQ(ev["item_cells"], ev["cells_before"]) << "one blob";
      if (after == &moved) {
        EXPECT_FALSE(ev.contains("suspect")) << ev.dump();
        continue;
      }
      const auto why = lost.unaccounted_when_clear();
      ASSERT_TRUE(why.has_value()) << ev.dump();
      EXPECT_THAT(*why, ::testing::HasSubstr("cm2 of the table uncovered where the bagged item "
                                             "cannot have lain (over 12 cm from the grasp)"));
    }
  }
}

// A pile's top item far from the bagged one leaves the table: the cells under it
// stay covered by the item it lay on, so no footprint tells; the height lost
// there, where the bagged item never lay, does (robot_sim work seed 4,
// very-cluttered #5: a tums bottle lying on a tube, 270 cm3). Slid off onto the
// table beside the pile instead, it raises about what it lost: no suspicion.
TEST(LostItems, AnItemThatLeftTheTopOfAPileFarFromTheBaggedItemIsMissedByTheHeightLostThere) {
  const auto taken = box(0.6, -0.09, 0.05, 0.05, 0.04), base = box(0.6, 0.01, 0.12, 0.16, 0.03);
  const auto top = box(0.6, 0.05, 0.10, 0.056, 0.086), beside = box(0.69, 0.05, 0.05, 0.10, 0.056);
  const TableFrame before(
      [&](double x, double y) {
        return std::max({taken(x, y), base(x, y), top(x, y)});
      },
      0.001, 37);
  const TableFrame gone(base, 0.001, 38);
  const TableFrame slid([&](double x, double y) { return std::max(base(x, y), beside(x, y)); },
                        0.001, 39);
  ASSERT_EQ(blobs_of(before).size(), 1u);
  for (const TableFrame* after : {&gone, &slid}) {
    LostItems lost({});
    nlohmann::json ev;
    lost.recount(true, blobs_of(before), &ev);
    lost.before_grasp(blobs_of(before), grasp_at(0.6, -0.09));
    lost.after_attempt("bagged", std::array<double, 3>{0.05, 0.05, 0.04});
    lost.recount(true, blobs_of(*after), &ev);
    if (after == &slid) {
      EXPECT_FALSE(ev.contains("suspect")) << ev.dump();
      continue;
    }
    EXPECT_LE(ev["far_gone_cm2"].get<double>(), 2) << ev.dump();
    const auto why = lost.unaccounted_when_clear();
    ASSERT_TRUE(why.has_value()) << ev.dump();
    EXPECT_THAT(*why,
                ::testing::HasSubstr("cm3 less raised where the bagged item cannot have lain"));
  }
}

// The fingers closed on two items and let go: nothing left the hand, so the next
// frame shows what the last did, unless the closing pushed a neighbour off the
// table (recounted since session 15; before, two_items was not recounted).
TEST(LostItems, ANeighbourPushedOffWhenTheFingersClosedOnTwoItemsIsMissed) {
  const auto a = box(0.56, -0.05, 0.06, 0.05, 0.05), b = box(0.64, 0.08, 0.05, 0.05, 0.08);
  const TableFrame both([&](double x, double y) { return std::max(a(x, y), b(x, y)); }, 0.001, 40);
  const TableFrame again([&](double x, double y) { return std::max(a(x, y), b(x, y)); }, 0.001, 41);
  const TableFrame one(a, 0.001, 42);
  for (const TableFrame* after : {&again, &one}) {
    LostItems lost({});
    nlohmann::json ev;
    lost.recount(true, blobs_of(both), &ev);
    lost.before_grasp(blobs_of(both), grasp_at(0.56, -0.05));
    lost.after_attempt("two_items");
    lost.recount(true, blobs_of(*after), &ev);
    ASSERT_EQ(ev["after"], "two_items") << ev.dump();
    if (after == &again) {
      EXPECT_FALSE(lost.unaccounted_when_clear()) << ev.dump();
      continue;
    }
    ASSERT_TRUE(lost.unaccounted_when_clear()) << ev.dump();
    EXPECT_THAT(*lost.unaccounted_when_clear(),
                ::testing::HasSubstr("after an attempt that bagged nothing (two_items)"));
  }
}

// Let go on the way to the bag (a robot fault), an item lands where it falls:
// one that stood and now lies covers more and looks lower, and is not gone
// (robot_sim evaluation seed, session 15, single #34); a neighbour it knocked off
// takes away footprint as well as volume (very-cluttered #1). As a slip, the
// fallen-over item's lost volume would have raised a suspicion.
TEST(LostItems, AnItemDroppedOnTheWayToTheBagThatFellOverIsNotGoneButANeighbourItKnockedOffIs) {
  const auto standing = box(0.56, -0.05, 0.06, 0.06, 0.15),
             lying = box(0.56, -0.05, 0.14, 0.05, 0.035);
  const auto neighbour = box(0.68, 0.10, 0.05, 0.05, 0.08);
  const auto with = [&](auto item) {
    return [=](double x, double y) { return std::max(item(x, y), neighbour(x, y)); };
  };
  const TableFrame before(with(standing), 0.001, 50);
  const TableFrame fell_over(with(lying), 0.001, 51);
  const TableFrame knocked_off(lying, 0.001, 52);
  for (const char* how : {"dropped", "slipped"}) {
    for (const TableFrame* after : {&fell_over, &knocked_off}) {
      LostItems lost({});
      nlohmann::json ev;
      lost.recount(true, blobs_of(before), &ev);
      lost.before_grasp(blobs_of(before), grasp_at(0.56, -0.05));
      lost.after_attempt(how);
      lost.recount(true, blobs_of(*after), &ev);
      ASSERT_EQ(ev["after"], how) << ev.dump();
      const bool gone = after == &knocked_off || std::string(how) == "slipped";
      EXPECT_EQ(lost.unaccounted_when_clear().has_value(), gone) << how << ": " << ev.dump();
    }
  }
}

}  // namespace
}  // namespace checkout::runner
