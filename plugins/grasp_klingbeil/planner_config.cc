#include "planner_config.h"

#include <stdexcept>

#include <nlohmann/json.hpp>

namespace checkout::grasp_klingbeil {
namespace {

using nlohmann::json;

// One visitor over every field keeps parsing and printing in step: a field added to
// the struct and here is both read and written.
template <class Visit>
void for_each_field(PlannerConfig& c, Visit&& v) {
  v("max_spread", c.max_spread);
  v("min_spread", c.min_spread);
  v("max_grasp_depth", c.max_grasp_depth);
  v("pad_width", c.pad_width);
  v("pair_margin", c.pair_margin);
  v("ext_length", c.ext_length);
  v("theta", c.theta);
  v("desired_grasp_depth", c.desired_grasp_depth);
  v("desired_spread", c.desired_spread);
  v("min_normal_alignment", c.min_normal_alignment);
  v("require_finger_room", c.require_finger_room);
  v("search_angles_deg", c.search_angles_deg);
  v("planar_top_k", c.planar_top_k);
  v("min_planar_score", c.min_planar_score);
  v("iterations", c.iterations);
  v("similar_depth_tolerance", c.similar_depth_tolerance);
  v("similar_spread_tolerance", c.similar_spread_tolerance);
  v("match_radius", c.match_radius);
  v("discount_length", c.discount_length);
  v("top_n", c.top_n);
  v("distinct_distance", c.distinct_distance);
  v("distinct_angle_deg", c.distinct_angle_deg);
  v("seed", c.seed);
  v("threads", c.threads);
  v("downsample", c.downsample);
  v("max_hole_px", c.max_hole_px);
  v("edge_jump_per_m", c.edge_jump_per_m);
  v("min_range", c.min_range);
  v("max_range", c.max_range);
  v("normal_smoothing_size", c.normal_smoothing_size);
  v("normal_max_depth_change", c.normal_max_depth_change);
  v("distrust_normals_near_edges", c.distrust_normals_near_edges);
  v("tip_overshoot", c.tip_overshoot);
  v("finger_clearance", c.finger_clearance);
  v("max_opening", c.max_opening);
  v("finger_thickness", c.finger_thickness);
  v("palm_width", c.palm_width);
  v("palm_height", c.palm_height);
  v("palm_depth", c.palm_depth);
  v("pregrasp_distance", c.pregrasp_distance);
  v("check_approach_path", c.check_approach_path);
  v("collision_min_points", c.collision_min_points);
  v("rank_collision_free_first", c.rank_collision_free_first);
  v("candidate_factor", c.candidate_factor);
  v("max_closing_tilt_deg", c.max_closing_tilt_deg);
  v("approach_view", c.approach_view);
  v("grasp_orientation", c.grasp_orientation);
  v("top_down_search_angles_deg", c.top_down_search_angles_deg);
  v("top_down_max_hole_px", c.top_down_max_hole_px);
  v("unseen_contact_margin", c.unseen_contact_margin);
  v("top_down_desired_grasp_depth", c.top_down_desired_grasp_depth);
  v("max_centre_offset", c.max_centre_offset);
  v("slide_to_weight", c.slide_to_weight);
  v("align_closing", c.align_closing);
  v("move_clearance", c.move_clearance);
  v("min_blob_area", c.min_blob_area);
  v("max_part_area", c.max_part_area);
  v("long_item_axis_ratio", c.long_item_axis_ratio);
  v("lone_item_search_angles_deg", c.lone_item_search_angles_deg);
  v("rank_clear_of_unseen", c.rank_clear_of_unseen);
  v("unseen_tip_allowance", c.unseen_tip_allowance);
  v("narrow_pair_spacing", c.narrow_pair_spacing);
  v("top_down_narrow_pair_spacing", c.top_down_narrow_pair_spacing);
  v("edge_fit_clearance", c.edge_fit_clearance);
  v("edge_fit_max_turn_deg", c.edge_fit_max_turn_deg);
  v("edge_fit_max_drop", c.edge_fit_max_drop);
  v("edge_fit_min_room", c.edge_fit_min_room);
  v("edge_fit_stays_out_of_unseen", c.edge_fit_stays_out_of_unseen);
  v("edge_fit_max_outer_spread", c.edge_fit_max_outer_spread);
  v("demote_colliding_top_down", c.demote_colliding_top_down);
  v("unseen_height_margin", c.unseen_height_margin);
  v("unseen_move_tolerance", c.unseen_move_tolerance);
  v("support_plane", c.support_plane);
  v("max_table_tilt_deg", c.max_table_tilt_deg);
  v("plane_distance_threshold", c.plane_distance_threshold);
  v("plane_iterations", c.plane_iterations);
  v("min_support_share", c.min_support_share);
  v("min_item_height", c.min_item_height);
  v("max_item_height", c.max_item_height);
  v("workspace", c.workspace);
  v("top_down_max_view_angle_deg", c.top_down_max_view_angle_deg);
  v("top_down_max_extra_opening", c.top_down_max_extra_opening);
}

void read_value(const json& j, const std::string& key, double& out) {
  if (!j.is_number()) throw std::invalid_argument("config: '" + key + "' must be a number");
  out = j.get<double>();
}
void read_value(const json& j, const std::string& key, int& out) {
  if (!j.is_number_integer())
    throw std::invalid_argument("config: '" + key + "' must be an integer");
  out = j.get<int>();
}
void read_value(const json& j, const std::string& key, uint64_t& out) {
  if (!j.is_number_unsigned() && !(j.is_number_integer() && j.get<int64_t>() >= 0))
    throw std::invalid_argument("config: '" + key + "' must be a non-negative integer");
  out = j.get<uint64_t>();
}
void read_value(const json& j, const std::string& key, bool& out) {
  if (!j.is_boolean()) throw std::invalid_argument("config: '" + key + "' must be true or false");
  out = j.get<bool>();
}
void read_value(const json& j, const std::string& key, std::string& out) {
  if (!j.is_string()) throw std::invalid_argument("config: '" + key + "' must be a string");
  out = j.get<std::string>();
}
void read_value(const json& j, const std::string& key, std::array<double, 3>& out) {
  if (!j.is_array() || j.size() != 3)
    throw std::invalid_argument("config: '" + key + "' must be an array of 3 numbers");
  for (size_t i = 0; i < 3; ++i) read_value(j[i], key, out[i]);
}
void read_value(const json& j, const std::string& key, std::vector<double>& out) {
  if (!j.is_array())
    throw std::invalid_argument("config: '" + key + "' must be an array of numbers");
  out.clear();
  for (const auto& e : j) {
    double v = 0;
    read_value(e, key, v);
    out.push_back(v);
  }
}

void require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("config: '") + field + "' " + what);
}

}  // namespace

PlannerConfig config_from_json(std::string_view json_text) {
  json j;
  try {
    j = json::parse(json_text.empty() ? std::string_view("{}") : json_text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(std::string("config: not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument("config: must be a JSON object");
  PlannerConfig c;
  size_t used = 0;
  for_each_field(c, [&](const char* name, auto& field) {
    auto it = j.find(name);
    if (it == j.end()) return;
    read_value(*it, name, field);
    ++used;
  });
  if (used != j.size()) {
    PlannerConfig probe;
    for (const auto& [key, value] : j.items()) {
      bool known = false;
      for_each_field(probe, [&](const char* name, auto&) { known = known || key == name; });
      if (!known) throw std::invalid_argument("config: unknown key '" + key + "'");
    }
  }
  validate(c);
  return c;
}

std::string config_to_json(const PlannerConfig& config) {
  PlannerConfig c = config;
  json j = json::object();
  for_each_field(c, [&](const char* name, auto& field) { j[name] = field; });
  return j.dump();
}

void validate(const PlannerConfig& c) {
  require(c.max_spread > 0 && c.max_spread < 1, "max_spread", "must be in (0, 1) m");
  require(c.min_spread >= 0 && c.min_spread < c.max_spread, "min_spread",
          "must be in [0, max_spread)");
  require(c.max_grasp_depth > 0 && c.max_grasp_depth < 1, "max_grasp_depth", "must be in (0, 1) m");
  require(c.pad_width > 0, "pad_width", "must be > 0");
  require(c.pair_margin >= 0, "pair_margin", "must be >= 0");
  require(c.ext_length >= 0, "ext_length", "must be >= 0");
  require(c.desired_grasp_depth > 0 && c.desired_grasp_depth <= c.max_grasp_depth,
          "desired_grasp_depth", "must be in (0, max_grasp_depth]");
  require(c.desired_spread > 0 && c.desired_spread <= c.max_spread, "desired_spread",
          "must be in (0, max_spread]");
  require(c.min_normal_alignment >= -1 && c.min_normal_alignment <= 1, "min_normal_alignment",
          "must be in [-1, 1]");
  require(!c.search_angles_deg.empty() && c.search_angles_deg.size() <= 36, "search_angles_deg",
          "must hold 1 to 36 angles");
  require(c.top_down_search_angles_deg.size() <= 36, "top_down_search_angles_deg",
          "must hold at most 36 angles (empty = search_angles_deg)");
  require(c.planar_top_k >= 2, "planar_top_k", "must be >= 2");
  require(c.iterations >= 1 && c.iterations <= 1000000, "iterations", "must be in [1, 1e6]");
  require(c.similar_depth_tolerance >= 0, "similar_depth_tolerance", "must be >= 0");
  require(c.similar_spread_tolerance >= 0, "similar_spread_tolerance", "must be >= 0");
  require(c.match_radius > 0, "match_radius", "must be > 0");
  require(c.discount_length > 0, "discount_length", "must be > 0");
  require(c.top_n >= 1 && c.top_n <= 1000, "top_n", "must be in [1, 1000]");
  require(c.distinct_distance >= 0, "distinct_distance", "must be >= 0");
  require(c.distinct_angle_deg >= 0 && c.distinct_angle_deg <= 90, "distinct_angle_deg",
          "must be in [0, 90]");
  require(c.threads >= 1 && c.threads <= 64, "threads", "must be in [1, 64]");
  require(c.downsample >= 1 && c.downsample <= 8, "downsample", "must be in [1, 8]");
  require(c.max_hole_px >= 0 && c.max_hole_px <= 200, "max_hole_px", "must be in [0, 200]");
  require(c.edge_jump_per_m > 0, "edge_jump_per_m", "must be > 0");
  require(c.min_range >= 0 && c.min_range < c.max_range, "min_range", "must be in [0, max_range)");
  require(c.normal_smoothing_size > 0, "normal_smoothing_size", "must be > 0");
  require(c.normal_max_depth_change > 0, "normal_max_depth_change", "must be > 0");
  require(c.finger_clearance >= 0, "finger_clearance", "must be >= 0");
  require(c.max_opening >= c.max_spread && c.max_opening < 1, "max_opening",
          "must be in [max_spread, 1) m");
  require(c.finger_thickness > 0, "finger_thickness", "must be > 0");
  require(c.palm_width > 0 && c.palm_height > 0 && c.palm_depth > 0, "palm_width",
          "palm_width, palm_height and palm_depth must be > 0");
  require(c.pregrasp_distance >= 0, "pregrasp_distance", "must be >= 0");
  require(c.candidate_factor >= 1 && c.candidate_factor <= 100, "candidate_factor",
          "must be in [1, 100]");
  require(c.max_closing_tilt_deg >= 0 && c.max_closing_tilt_deg <= 90, "max_closing_tilt_deg",
          "must be in [0, 90]");
  require(c.approach_view == "camera" || c.approach_view == "top_down" || c.approach_view == "both",
          "approach_view", "must be \"camera\", \"top_down\" or \"both\"");
  require(c.grasp_orientation == "optical_axis" || c.grasp_orientation == "contact_plane",
          "grasp_orientation", "must be \"optical_axis\" or \"contact_plane\"");
  require(c.top_down_max_hole_px >= 0 && c.top_down_max_hole_px <= 200, "top_down_max_hole_px",
          "must be in [0, 200]");
  require(c.unseen_contact_margin >= 0 && c.unseen_contact_margin <= 0.05, "unseen_contact_margin",
          "must be in [0, 0.05] m");
  require(c.top_down_desired_grasp_depth > 0 && c.top_down_desired_grasp_depth <= c.max_grasp_depth,
          "top_down_desired_grasp_depth", "must be in (0, max_grasp_depth]");
  require(c.max_centre_offset >= 0, "max_centre_offset", "must be >= 0 m");
  require(c.narrow_pair_spacing >= 0 && c.narrow_pair_spacing <= c.pad_width + c.pair_margin,
          "narrow_pair_spacing", "must be in [0, pad_width + pair_margin]");
  require(c.top_down_narrow_pair_spacing >= 0 &&
              c.top_down_narrow_pair_spacing <= c.pad_width + c.pair_margin,
          "top_down_narrow_pair_spacing", "must be in [0, pad_width + pair_margin]");
  require(c.unseen_tip_allowance >= 0 && c.unseen_tip_allowance <= c.max_grasp_depth,
          "unseen_tip_allowance", "must be in [0, max_grasp_depth]");
  require(c.unseen_height_margin >= 0 && c.unseen_height_margin <= 0.05, "unseen_height_margin",
          "must be in [0, 0.05] m");
  require(c.edge_fit_clearance >= 0 && c.edge_fit_clearance <= 0.05, "edge_fit_clearance",
          "must be in [0, 0.05] m");
  require(c.edge_fit_max_turn_deg >= 0 && c.edge_fit_max_turn_deg <= 45, "edge_fit_max_turn_deg",
          "must be in [0, 45]");
  require(c.edge_fit_max_drop >= 0 && c.edge_fit_max_drop <= 0.1, "edge_fit_max_drop",
          "must be in [0, 0.1] m");
  require(c.edge_fit_min_room >= 0 && c.edge_fit_min_room <= 0.02, "edge_fit_min_room",
          "must be in [0, 0.02] m");
  require(c.edge_fit_max_outer_spread >= 0 && c.edge_fit_max_outer_spread <= c.max_opening,
          "edge_fit_max_outer_spread", "must be in [0, max_opening]");
  require(c.unseen_move_tolerance >= 0, "unseen_move_tolerance", "must be >= 0");
  require(c.move_clearance >= 0 && c.move_clearance <= 0.3, "move_clearance",
          "must be in [0, 0.3] m");
  require(c.min_blob_area >= 0, "min_blob_area", "must be >= 0 m^2");
  require(c.max_part_area >= 0, "max_part_area", "must be >= 0 m^2");
  require(c.long_item_axis_ratio == 0 || c.long_item_axis_ratio >= 1, "long_item_axis_ratio",
          "must be 0 (off) or >= 1");
  require(c.lone_item_search_angles_deg.size() <= 36, "lone_item_search_angles_deg",
          "must hold at most 36 angles (empty = top_down_search_angles_deg)");
  require(c.collision_min_points >= 1, "collision_min_points", "must be >= 1");
  require(c.support_plane == "auto" || c.support_plane == "off", "support_plane",
          "must be \"auto\" or \"off\"");
  require(c.max_table_tilt_deg >= 0 && c.max_table_tilt_deg <= 45, "max_table_tilt_deg",
          "must be in [0, 45]");
  require(c.plane_distance_threshold > 0 && c.plane_distance_threshold <= 0.1,
          "plane_distance_threshold", "must be in (0, 0.1] m");
  require(c.top_down_max_view_angle_deg > 0 && c.top_down_max_view_angle_deg <= 90,
          "top_down_max_view_angle_deg", "must be in (0, 90]");
  require(c.top_down_max_extra_opening >= 0 && c.top_down_max_extra_opening <= 0.03,
          "top_down_max_extra_opening", "must be in [0, 0.03] m");
  require(c.plane_iterations >= 1 && c.plane_iterations <= 100000, "plane_iterations",
          "must be in [1, 1e5]");
  require(c.min_support_share > 0 && c.min_support_share <= 1, "min_support_share",
          "must be in (0, 1]");
  require(c.min_item_height > 0 && c.min_item_height < c.max_item_height, "min_item_height",
          "must be in (0, max_item_height)");
  require(
      c.workspace.empty() || (c.workspace.size() == 6 && c.workspace[0] < c.workspace[3] &&
                              c.workspace[1] < c.workspace[4] && c.workspace[2] < c.workspace[5]),
      "workspace", "must be empty or [xmin, ymin, zmin, xmax, ymax, zmax] with min < max");
}

}  // namespace checkout::grasp_klingbeil
