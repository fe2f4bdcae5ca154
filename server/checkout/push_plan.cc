#include "checkout/push_plan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace checkout::runner {

void apply_json(const nlohmann::json& j, PushConfig& c) {
  if (!j.is_object()) throw std::invalid_argument("expected an object");
  for (const auto& [k, v] : j.items()) {
    if (k == "max_pushes") {
      if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > 20)
        throw std::invalid_argument(k + ": expected an integer between 0 and 20");
      c.max_pushes = v.get<int>();
    } else if (k == "clearance_m" || k == "overtravel_m") {
      if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() <= 0.2))
        throw std::invalid_argument(k + ": expected metres between 0 and 0.2");
      (k == "clearance_m" ? c.clearance_m : c.overtravel_m) = v.get<double>();
    } else if (k == "into_view_reach_m") {
      if (!v.is_number() || !(v.get<double>() >= 0 && v.get<double>() <= 0.3))
        throw std::invalid_argument(k + ": expected metres between 0 and 0.3");
      c.into_view_reach_m = v.get<double>();
    } else {
      throw std::invalid_argument(k + ": unknown field");
    }
  }
}

nlohmann::json to_json(const PushConfig& c) {
  return {{"max_pushes", c.max_pushes},
          {"clearance_m", c.clearance_m},
          {"overtravel_m", c.overtravel_m},
          {"into_view_reach_m", c.into_view_reach_m}};
}

namespace {

// How far from (x, y) along -(dx, dy) the workspace goes on, for a point inside it.
double to_workspace_edge(const TableCheckConfig& t, double x, double y, double dx, double dy) {
  double s = 1e9;
  if (dx > 1e-9) s = std::min(s, (x - t.workspace_x[0]) / dx);
  if (dx < -1e-9) s = std::min(s, (x - t.workspace_x[1]) / dx);
  if (dy > 1e-9) s = std::min(s, (y - t.workspace_y[0]) / dy);
  if (dy < -1e-9) s = std::min(s, (y - t.workspace_y[1]) / dy);
  return std::max(0.0, s);
}

// Whether the closed hand, fingertips down at (x, y, z) and the palm along the
// push (dx, dy), comes down clear of every outline: no raised point within 2 cm of
// the fingertips, none taller than the palm's underside (the fingers are 42 mm
// long) under the palm (124 mm along the push, 30 mm across it). On the work seeds
// a third of the pushes stopped on the way down at the 15 N contact limit.
bool hand_comes_down_clear(const std::vector<TableBlob>& blobs, double x, double y, double z,
                           double dx, double dy) {
  const double palm_z = z + 0.042 - 0.005;
  for (const TableBlob& b : blobs)
    for (const auto& p : b.points) {
      const double ex = p[0] - x, ey = p[1] - y;
      if (ex * ex + ey * ey < 0.02 * 0.02) return false;
      const double along = ex * dx + ey * dy, across = -ex * dy + ey * dx;
      if (p[2] > palm_z && std::abs(along) < 0.062 && std::abs(across) < 0.015) return false;
    }
  return true;
}

// The push into view of `blob`, cut by the frame's border; nullopt when the
// workspace leaves no room beyond the border for the fingertips.
std::optional<PushPlan> push_into_view(const TableBlob& blob, const TableCheckConfig& table,
                                       const PushConfig& config) {
  double cx = 0, cy = 0, bx = 0, by = 0;
  for (const auto& p : blob.points) {
    cx += p[0];
    cy += p[1];
  }
  cx /= static_cast<double>(blob.points.size());
  cy /= static_cast<double>(blob.points.size());
  for (const auto& p : blob.cut_points) {
    bx += p[0];
    by += p[1];
  }
  bx /= static_cast<double>(blob.cut_points.size());
  by /= static_cast<double>(blob.cut_points.size());
  // Away from the border: from the cut toward what is in view of the item; for
  // an outline centred on its cut, toward the middle of the workspace.
  double dx = cx - bx, dy = cy - by;
  if (std::hypot(dx, dy) < 0.005) {
    dx = (table.workspace_x[0] + table.workspace_x[1]) / 2 - bx;
    dy = (table.workspace_y[0] + table.workspace_y[1]) / 2 - by;
  }
  const double norm = std::hypot(dx, dy);
  if (norm < 1e-9) return std::nullopt;
  dx /= norm;
  dy /= norm;
  const double back = std::min(config.into_view_reach_m, to_workspace_edge(table, bx, by, dx, dy));
  if (back < config.clearance_m) return std::nullopt;
  double ahead = 0;
  for (const auto& p : blob.points) ahead = std::max(ahead, (p[0] - bx) * dx + (p[1] - by) * dy);
  PushPlan plan;
  checkout_push& p = plan.push;
  p.start[0] = bx - back * dx;
  p.start[1] = by - back * dy;
  p.start[2] = std::clamp(0.5 * blob.top_m, 0.006, 0.03);
  p.direction[0] = dx;
  p.direction[1] = dy;
  p.direction[2] = 0;
  p.distance = std::min(0.40, back + ahead + config.overtravel_m);
  plan.why = {{"outline",
               {{"centre", {cx, cy}},
                {"cut_centre", {bx, by}},
                {"cut_px", blob.cut_points.size()},
                {"top_m", blob.top_m},
                {"px", blob.points.size()}}},
              {"end", "into_view"},
              {"start", {p.start[0], p.start[1], p.start[2]}},
              {"direction", {dx, dy}},
              {"distance_m", p.distance}};
  return plan;
}

}  // namespace

std::optional<PushPlan> plan_push(const std::vector<TableBlob>& blobs,
                                  const TableCheckConfig& table, const PushConfig& config,
                                  int attempt, const TableBlob* target) {
  const TableBlob* cut = nullptr;
  for (const TableBlob& b : blobs)
    if ((!target || &b == target) && b.cut_points.size() >= 3 &&
        (!cut || b.cut_points.size() > cut->cut_points.size()))
      cut = &b;
  if (cut)
    if (auto plan = push_into_view(*cut, table, config)) return plan;
  const TableBlob* blob = target && !target->points.empty() ? target : nullptr;
  for (const TableBlob& b : blobs)
    if (!target && !b.points.empty() && (!blob || b.points.size() > blob->points.size())) blob = &b;
  if (!blob) return std::nullopt;
  // Centroid and principal horizontal axis.
  double cx = 0, cy = 0;
  for (const auto& p : blob->points) {
    cx += p[0];
    cy += p[1];
  }
  const double n = static_cast<double>(blob->points.size());
  cx /= n;
  cy /= n;
  double sxx = 0, syy = 0, sxy = 0;
  for (const auto& p : blob->points) {
    sxx += (p[0] - cx) * (p[0] - cx);
    syy += (p[1] - cy) * (p[1] - cy);
    sxy += (p[0] - cx) * (p[1] - cy);
  }
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double ax = std::cos(angle), ay = std::sin(angle);
  double nx = -ay, ny = ax;  // across the outline
  // Push toward the middle of the workspace, so that nothing goes over the edge.
  const double mx = (table.workspace_x[0] + table.workspace_x[1]) / 2 - cx;
  const double my = (table.workspace_y[0] + table.workspace_y[1]) / 2 - cy;
  if (nx * mx + ny * my < 0) {
    nx = -nx;
    ny = -ny;
  }
  double amin = 1e9, amax = -1e9, bmin = 1e9, bmax = -1e9;
  for (const auto& p : blob->points) {
    const double a = (p[0] - cx) * ax + (p[1] - cy) * ay, b = (p[0] - cx) * nx + (p[1] - cy) * ny;
    amin = std::min(amin, a);
    amax = std::max(amax, a);
    bmin = std::min(bmin, b);
    bmax = std::max(bmax, b);
  }
  const double length = amax - amin;
  // The end item: a quarter of the outline in from one end, at most 4 cm.
  const double in = std::min(0.04, length / 4);
  // Low on the items' flanks, clear of the table.
  const double z = std::clamp(0.5 * blob->top_m, 0.006, 0.03);
  // The attempt's end first, then farther out, then the other end: the first
  // start where the hand comes down clear of what the frame shows (else the
  // attempt's end, as it is).
  int end = attempt % 2;
  double clearance = config.clearance_m;
  bool clear = false;
  for (int k = 0; k < 6 && !clear; ++k) {
    const int e = (attempt + k / 3) % 2;
    const double c = config.clearance_m + 0.02 * (k % 3);
    const double s = e == 0 ? amax - in : amin + in;
    if (hand_comes_down_clear(blobs, cx + s * ax + (bmin - c) * nx, cy + s * ay + (bmin - c) * ny,
                              z, nx, ny)) {
      end = e;
      clearance = c;
      clear = true;
    }
  }
  const double s = end == 0 ? amax - in : amin + in;
  PushPlan plan;
  checkout_push& p = plan.push;
  p.start[0] = cx + s * ax + (bmin - clearance) * nx;
  p.start[1] = cy + s * ay + (bmin - clearance) * ny;
  p.start[2] = z;
  p.direction[0] = nx;
  p.direction[1] = ny;
  p.direction[2] = 0;
  p.distance = clearance + (bmax - bmin) + config.overtravel_m;
  plan.why = {{"outline",
               {{"centre", {cx, cy}},
                {"length_m", length},
                {"width_m", bmax - bmin},
                {"top_m", blob->top_m},
                {"px", blob->points.size()}}},
              {"end", end == 0 ? "far" : "near"},
              {"clear_way_down", clear},
              {"start", {p.start[0], p.start[1], p.start[2]}},
              {"direction", {nx, ny}},
              {"distance_m", p.distance}};
  return plan;
}

}  // namespace checkout::runner
