// Every parameter of the grasp planner, with PR2-like defaults. The JSON keys of
// the plugin's configuration are exactly the member names below.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNER_CONFIG_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNER_CONFIG_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace checkout::grasp_klingbeil {

/// Parameters of Klingbeil et al. 2011, section III-A, plus the ones the paper leaves
/// open. Lengths in metres, angles in degrees (JSON friendly), times in ms.
struct PlannerConfig {
  // ---- gripper geometry (PR2 parallel gripper, see shared/facts.md) ----
  /// s_max: largest spread a planar grasp may have. The PR2 opens to 0.09 m; PR2
  /// grasp planners use 0.083 to keep room to open around the item.
  double max_spread = 0.083;
  /// Smallest spread considered: thinner slices are depth noise, not an item.
  double min_spread = 0.008;
  /// delta_max: distance between the gripper tip and the palm.
  double max_grasp_depth = 0.042;
  /// Width of a finger pad across the closing direction (robust-grasp pair spacing).
  double pad_width = 0.023;
  /// Extra spacing beyond pad_width between the two planar grasps of a robust
  /// grasp: the paper's margin for control and perception error.
  double pair_margin = 0.010;
  /// A planar grasp with no similar one pad_width + pair_margin over on either
  /// side lies on a part narrower than a pad (a standing bottle's 28 mm neck
  /// seen from above; two chords 33 mm apart do not both cross it): it is
  /// paired with one this far over instead, for the pads to straddle the part.
  /// Used in the top-down view only (top_down_narrow_pair_spacing); 0 = never.
  double narrow_pair_spacing = 0;
  /// narrow_pair_spacing of the top-down view.
  double top_down_narrow_pair_spacing = 0.010;
  /// How far S_ext reaches past each side of the grasp region.
  double ext_length = 0.020;

  // ---- objective J_g = theta . f ----
  /// theta: weights of f = [normal alignment, grasp-depth fit, spread fit].
  std::array<double, 3> theta = {2.0, 1.0, 1.0};
  /// delta_des: desired grasp-depth (deep enough not to slip, short of the palm).
  double desired_grasp_depth = 0.025;
  /// s_des: desired spread.
  double desired_spread = 0.050;
  /// Contacts whose normal-to-closing alignment (first feature) is below this are
  /// not considered: the paper's "normals aligned" requirement as a friction
  /// cone. 0.75 = 41 deg, the cone of pads with friction 0.9; it also rules out
  /// pinching a box corner (45 deg).
  double min_normal_alignment = 0.75;

  // ---- planar-grasp search ----
  /// A contact needs room for its finger: over the finger's thickness beyond the
  /// contact along the search line, the surface must lie deeper than the fingertip.
  bool require_finger_room = false;
  /// Search angles: the image is scanned along lines at these angles (0 = down the
  /// columns, 90 = along the rows).
  std::vector<double> search_angles_deg = {0.0, 45.0, 90.0, 135.0};
  /// Planar grasps kept per angle as the weighted sampling distribution.
  int planar_top_k = 1500;
  /// Planar grasps with J_g at or below this are dropped.
  double min_planar_score = 0.0;

  // ---- robust grasps (RANSAC-like) ----
  /// Number of sampled planar-grasp pairs.
  int iterations = 1500;
  /// Two planar grasps are "similar" when their grasp-depths and spreads differ by
  /// at most these.
  double similar_depth_tolerance = 0.010;
  double similar_spread_tolerance = 0.010;
  /// A planar grasp "exists" on a line of S_int / S_ext when both its contacts lie
  /// within this distance of the contacts the pair predicts there.
  double match_radius = 0.010;
  /// Delta of the discount 1 / (1 + Delta) is the mean contact offset divided by
  /// this length (the paper leaves Delta's unit open).
  double discount_length = 0.005;
  /// Number of grasps returned (top n distinct).
  int top_n = 10;
  /// Two grasps are distinct when their centres are at least distinct_distance
  /// apart or their closing axes differ by at least distinct_angle_deg.
  double distinct_distance = 0.020;
  double distinct_angle_deg = 30.0;
  /// Seed of the random sampling: equal seeds and inputs give equal grasps.
  uint64_t seed = 1;
  /// Worker threads for the angle search and the sampling (1 = caller's thread only).
  int threads = 1;

  // ---- depth preprocessing ----
  /// Plan on an image reduced by this factor (1 = full resolution). Each block
  /// keeps its nearest valid point, so thin foreground survives and no depth is
  /// averaged across an edge.
  int downsample = 2;
  /// Holes (NaN runs) up to this many full-resolution pixels long are filled.
  int max_hole_px = 12;
  /// Depth step, per metre of depth, above which neighbouring pixels are on two
  /// different surfaces (an occluding edge). 0.02 = 2 cm at 1 m.
  double edge_jump_per_m = 0.02;
  /// Points outside [min_range, max_range] (distance from the camera) are ignored:
  /// the sensor's near limit and the arm's reach.
  double min_range = 0.3;
  double max_range = 2.0;

  // ---- normals (integral-image estimation as PCL's, surface_normals.h) ----
  /// Smoothing window of the integral-image normals, pixels of the planning image.
  double normal_smoothing_size = 6.0;
  /// PCL's max depth change factor: stops normal smoothing across depth edges.
  double normal_max_depth_change = 0.02;
  /// Ignore PCL normals within half a smoothing window of an occluding edge
  /// (the edge pixels themselves take the silhouette normal).
  bool distrust_normals_near_edges = true;

  // ---- gripper boxes for the collision check (gripper frame, origin = contact midpoint) ----
  /// The fingertips reach this far past the contacts along the approach.
  double tip_overshoot = 0.005;
  /// Each finger opens this much wider than its contact before closing ...
  double finger_clearance = 0.005;
  /// ... but the hand opens no wider than this (finger gap fully open): near it
  /// the finger boxes stand where the pads really are, closer to the contacts
  /// (robot_sim opens spread + 20 mm but at most 90 mm, so at a spread of 83 mm
  /// its pads stand 3.5 mm outside the contacts). The PR2's 0.09 (facts.md).
  double max_opening = 0.09;
  double finger_thickness = 0.010;
  /// Palm box (behind the fingers): width along closing, height along pad width,
  /// depth along the approach.
  double palm_width = 0.110;
  double palm_height = 0.050;
  double palm_depth = 0.050;
  /// Pre-grasp: the gripper position backed off this far along -approach.
  double pregrasp_distance = 0.10;
  /// Check the fingers' sweep from the pre-grasp too, not only the final pose.
  bool check_approach_path = true;
  /// A gripper box with at least this many scene points in it is in collision.
  int collision_min_points = 3;
  /// Collision-free grasps are ranked before colliding ones (score order within):
  /// up to candidate_factor * top_n distinct grasps are checked to find top_n
  /// free ones.
  bool rank_collision_free_first = false;
  int candidate_factor = 4;

  // ---- robot geometry (used only when the frame's camera_pose is known, not identity) ----
  /// Largest tilt (degrees) of the closing axis out of the table plane (the base
  /// frame's xy plane, normal +z) for a grasp to rank first. Grasps within it are
  /// ranked before the others, by J_G within each group. From an oblique head
  /// camera a closing axis along the image's vertical squeezes an item between the
  /// bottom of its near face and its far top edge, ~45 deg off the face normals and
  /// outside the pads' friction cone (robot_sim: 5 % held, vs 74 % diagonal, 80 %
  /// horizontal; issue 5). 35 keeps horizontal and diagonal closings from a 47 deg
  /// head camera (0 and ~29 deg tilt) and demotes vertical ones (~43 deg); 90 = off.
  double max_closing_tilt_deg = 35;
  /// Which depth image grasps are planned in: "camera" (the input frame, approach
  /// along its optical axis, as the paper), "top_down" (a virtual camera straight
  /// above the table rendered from the frame's points: approach along gravity,
  /// level closing) or "both" (candidates of both, ranked together). Frames
  /// without a camera pose are planned in "camera" only.
  std::string approach_view = "both";
  /// Gripper orientation of a planar-grasp pair: "optical_axis" (approach along the
  /// view's optical axis, closing along the contact chord) or "contact_plane" (the
  /// paper's q = h(v, u): approach along the normal u of the contacts' plane, pads
  /// along v; paper_orientation.h).
  std::string grasp_orientation = "optical_axis";
  /// Search angles of the top-down view (empty = search_angles_deg). Closing
  /// axes come out within half a step of the search angles: across a lying
  /// cylinder a closing 22.5 deg off square (4 angles) closes at 71 mm on the
  /// 66 mm soda bottle, which the pads then turn square, twisting the bottle out
  /// of their grip (ROTATED); 8 angles (0, 22.5, ..., 157.5) keep every closing
  /// within 11.25 deg. Empty by default: the work clutter scenes did not show 8
  /// angles free of cost (README), and they cost ~4-10 ms of CPU per plan; a
  /// view holding one item gets lone_item_search_angles_deg instead.
  std::vector<double> top_down_search_angles_deg;
  /// max_hole_px for the top-down view: its holes are mostly the real camera's
  /// shadow behind items, about as long as the item is tall.
  int top_down_max_hole_px = 60;
  /// In the top-down view, a contact with unmeasured pixels within this distance
  /// outside it gets this much more room (see widen_toward_unseen): from a 47 deg
  /// camera a lying cylinder's far flank hides 0.27 r past its last seen point.
  double unseen_contact_margin = 0.008;
  /// desired_grasp_depth for the top-down view. From above the fingers slide down
  /// an item's flanks, and a convex item is widest halfway down: deeper contacts
  /// sit nearer its equator (robot_sim soda bottle lying, 66 mm: 3/10 held at
  /// 0.025, 9/10 at 0.032).
  double top_down_desired_grasp_depth = 0.032;
  /// Top-down grasps whose centre lies at most this far from the item's weight
  /// along the pads (centre_offset(): the centroid of the seen item's height
  /// above the contacts) rank first. J_G's S_ext looks only ext_length past the
  /// pads, so on a long heavy item it cannot tell the middle from near an end,
  /// where the weight's torque twists the item out of the pads (robot_sim soda
  /// bottle, 0.62 kg, its weight 21 mm off its extent's middle toward the body;
  /// held within ~5 mm of it, see the README's step 7).
  double max_centre_offset = 0.015;
  /// Slide each top-down grasp along the pads onto the item's estimated centre of
  /// mass when the item is as wide there and the hand stays free
  /// (slide_to_weight()), on an item clear of all others (move_clearance). A
  /// move may not reach further into the unseen space (unseen_move_tolerance).
  /// On single items it pays (session 9, work seeds 1-3 with align_closing: the
  /// soda bottle ROTATED far less); on the work clutter scenes, applied to every
  /// grasp, it cost items and collisions in every session that measured it
  /// (README), hence the clearance.
  bool slide_to_weight = true;
  /// Turn each top-down grasp about its approach to the closing direction across
  /// which the item is narrowest (align_closing()), when the hand stays free, on
  /// an item clear of all others (move_clearance), as slide_to_weight.
  bool align_closing = true;
  /// align_closing and slide_to_weight move a grasp only if its item (the blob
  /// of raised pixels it closes on, item_blobs.h) has no other blob within this
  /// distance, metres: a neighbour the top-down view sees near the item may be
  /// where a moved finger goes down, and what stands in the item's shadow is
  /// nearer still. 0 = every grasp may be moved (session 9's "on").
  double move_clearance = 0.03;
  /// Blobs of raised pixels smaller than this (m^2 of table) are sensor
  /// specks, not items (item_blobs.h).
  double min_blob_area = 2e-4;
  /// A blob smaller than this (m^2) within move_clearance of another, with
  /// only never-measured pixels between them, is a part of that item (a lying
  /// bottle's neck seen apart from its body across a hole of the view), not a
  /// neighbour. 0 = never.
  double max_part_area = 1.5e-3;
  /// With align_closing, a grasp on a blob this elongated (square root of the
  /// ratio of its principal second moments, item_blobs.h long_axis()) is turned
  /// square to the blob's long axis rather than to where the item is narrowest
  /// across the grasp: seen from above a lying bottle's far flank is in the
  /// camera's shadow, and the narrowest closing across what is seen stayed
  /// 7-13 deg off square, closing at 69-70 mm on the 66 mm body (ROTATED).
  /// 0 = always the narrowest.
  double long_item_axis_ratio = 1.5;
  /// The top-down view's search angles when it holds one item only (one blob):
  /// with the squaring, 8 angles keep every closing within 11.25 deg of square
  /// and let a lying 80 mm Band-Aid box be closed across its width under s_max
  /// (session 9: whole catalogue 734 -> 773/840 with 8 angles and the moves).
  /// Not used for more items: the work clutter scenes did not show 8 angles
  /// free of cost, and they cost ~4-10 ms of CPU per plan. Empty = the usual
  /// angles (top_down_search_angles_deg).
  std::vector<double> lone_item_search_angles_deg{0, 22.5, 45, 67.5, 90, 112.5, 135, 157.5};
  /// In the top-down view the gripper boxes are also counted against the space the
  /// real camera could not see (unseen_space(): a neighbour may stand in an item's
  /// shadow, which the hole filling made table). A squared or slid grasp is kept
  /// only if none of its boxes reaches further into that space than before the
  /// move; and with this key, top-down grasps whose boxes are clear of it rank
  /// before those that are not (after collision-free, J_G order inside each).
  bool rank_clear_of_unseen = true;
  /// The unseen space is counted against finger boxes shortened by this much at
  /// their tips (rank_clear_of_unseen, unseen_move_tolerance): below a convex
  /// item's widest level its hidden far flank curves away from the finger, so
  /// the space a fingertip meets beside it is the item's own shadow. From a
  /// 47 deg camera the far fingertip of a grasp at a lying cylinder's widest
  /// level stands 0-5 mm in it (robot_sim soda bottle: such grasps ranked
  /// after shallow ones closing 17 mm above its axis at 60-61 mm, which
  /// SLIPPED). A hidden neighbour as tall as the fingers reach still meets the
  /// rest of the finger. 0 = the whole finger.
  double unseen_tip_allowance = 0.020;
  /// A top-down grasp on an item clear of others (move_clearance) whose hand
  /// cannot open this far past both contacts (spread + 2 edge_fit_clearance >
  /// max_opening) is squared to the item's sides and centred between its
  /// measured edges (edge_fit.h fit_between_edges()), where the hand stays
  /// free and reaches no further into the unseen space. Robot_sim opens its
  /// pads 10 mm past each contact, at most to 90 mm: on its 80 mm Band-Aid box
  /// lying flat 5 mm per side remain, and grasps up to 10 mm off the middle
  /// and 16 deg off square were blocked on the way down. 0 = never.
  double edge_fit_clearance = 0.010;
  /// Largest turn about the approach fit_between_edges() makes, degrees: the
  /// lone item's 8 search angles leave a closing within 11.25 deg of square.
  double edge_fit_max_turn_deg = 15.0;
  /// fit_between_edges() fits only an item whose top is level out to both
  /// edges over the pads' strip: near each edge it stands within this of its
  /// highest point there. From a 47 deg camera a lying cylinder's far edge
  /// seen from above is its silhouette, 0.32 r below its top and 0.27 r short
  /// of its flank (robot_sim duct tape roll lying: centred on what was seen,
  /// the far pad came down on the flank, blocked twice in work seeds 1-3).
  double edge_fit_max_drop = 0.005;
  /// fit_between_edges() keeps a fit only if the fully open hand
  /// (max_opening) stands at least this far outside both fitted contacts.
  double edge_fit_min_room = 0.002;
  /// Where the top-down view of an isolated item holds no grasp at all, its
  /// planar search runs again with spreads up to this (between the outermost
  /// pixels), and such a grasp wider than max_spread is kept only if
  /// fit_between_edges() centres it between the item's edge lines
  /// (edge_lines_across_pads(): per pixel slice the extremes, their median)
  /// with the open hand edge_fit_min_room outside them and free; others are
  /// dropped.
  /// Robot_sim's 80 mm Band-Aid box lying with that side toward the camera
  /// measured 84-88 mm between outermost pixels on every search line (its near
  /// face's scatter, a pixel of fill at its far edge), and the camera-view
  /// fallback closed 6 mm on its top edge and SLIPPED. At most max_opening;
  /// max_spread or less = never.
  double edge_fit_max_outer_spread = 0.088;
  /// A fit (fit_between_edges()) is kept only if no box reaches further into
  /// the unseen space than before it (as the moves, unseen_move_tolerance).
  bool edge_fit_stays_out_of_unseen = false;
  /// Without rank_collision_free_first: a camera-view grasp the boxes find free
  /// ranks before a top-down one they find colliding (ranking.h). Before, every
  /// top-down grasp ranked first, and in clutter the hand went down onto a
  /// neighbour the check had seen (very-cluttered work seed 1: chosen grasps
  /// flagged colliding, with a free one in the list).
  bool demote_colliding_top_down = true;
  /// Unseen space counts where it rises more than this above what a never-measured
  /// pixel holds (its densify fill): below it is the sensor's noise.
  double unseen_height_margin = 0.004;
  /// A squared or slid grasp whose finger box already reached into the unseen
  /// space before the move may hold up to this share more unseen points after
  /// it (0 = none more). A lying cylinder's far finger stands in the cylinder's
  /// own shadow (20-35 points on the soda bottle), and turning it square changes
  /// that count by a few points either way: with 0 most squarings were refused.
  /// A box clear of the unseen space before the move must stay clear.
  double unseen_move_tolerance = 0.25;
  // ---- support plane and workspace (support_plane.h) ----
  /// "auto": when the frame's camera_pose is unknown (identity), find the table
  /// in the frame, take its normal as gravity and plan as with a known pose;
  /// "off": frames without a pose are planned in the camera view only, as before.
  /// With a pose, "auto" also finds the table in the frame, for the thin-item
  /// edge rule only (min_item_height; not the item mask or the workspace).
  std::string support_plane = "auto";
  /// With a pose, the table found in the frame is used only if its normal lies
  /// within this many degrees of the base frame's +z (gravity says where up is).
  double max_table_tilt_deg = 15;
  /// RANSAC inlier distance of the support plane (Kinect-class noise at ~1.5 m).
  double plane_distance_threshold = 0.01;
  /// RANSAC samples per plane.
  int plane_iterations = 200;
  /// A plane holding less than this share of the sampled points is no table.
  double min_support_share = 0.10;
  /// With a table plane an item is what stands at least this high above it (its
  /// outline against the table is an edge however small the depth step).
  double min_item_height = 0.008;
  /// ... and at most this high: taller structures (walls, shelves) are no items.
  double max_item_height = 0.40;
  /// Workspace box in the base frame (the frame grasps are reported in; the
  /// camera frame for frames without a pose): [xmin, ymin, zmin, xmax, ymax,
  /// zmax]. Empty: the table's extent as seen (with a table plane) or anywhere.
  std::vector<double> workspace;
  /// With the table found in the frame (a real sensor's frame), points seen at
  /// more than this angle from their surface normal are left out of the top-down
  /// view: at depth edges a sensor measures veil points between an item and the
  /// background, which from above lie where the fingers go. 90 = keep all.
  double top_down_max_view_angle_deg = 80;
  /// With the table found in the frame, a top-down grasp whose finger box holds
  /// points (a real flank's scatter outside the silhouette) is opened up to
  /// this much wider per finger (2 mm steps, spread <= max_spread) if that
  /// frees it; the boxes and their test are unchanged. 0 = never.
  double top_down_max_extra_opening = 0.010;
};

/// Parses a JSON object of settings over the defaults ("{}" = defaults).
/// @throws std::invalid_argument naming the key on unknown keys, wrong types or
///   out-of-range values (one line).
PlannerConfig config_from_json(std::string_view json_text);

/// The configuration as a JSON object (every key).
std::string config_to_json(const PlannerConfig& config);

/// Checks ranges and consistency. @throws std::invalid_argument naming the field.
void validate(const PlannerConfig& config);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_PLANNER_CONFIG_H_
