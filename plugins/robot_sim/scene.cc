#include "scene.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>

namespace checkout::robot_sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFlatPackMaxThickness = 0.020;

Eigen::Quaterniond random_orientation(const Item& it, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double yaw = 2 * kPi * uni(rng);
  const Eigen::Quaterniond qyaw(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  if (uni(rng) < 0.5) {
    // Fully random: the item lands on whatever face physics picks.
    std::normal_distribution<double> g(0, 1);
    return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  }
  // A resting pose a person would put down: one face (box) or the side/end (cylinder).
  Eigen::Quaterniond rest = Eigen::Quaterniond::Identity();
  const int choice = static_cast<int>(uni(rng) * 6);
  if (it.shape == Shape::kBox) {
    const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                     -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
    // A flat pack (a blister carton, a plaster pack: thinnest side at most 20 mm)
    // is laid down on one of its large faces, not stood on an edge.
    const int thin =
        static_cast<int>(std::min_element(it.half.begin(), it.half.end()) - it.half.begin());
    const int face = 2 * it.half[thin] <= kFlatPackMaxThickness ? 2 * thin + choice % 2 : choice;
    rest = Eigen::Quaterniond::FromTwoVectors(axes[face], Eigen::Vector3d::UnitZ());
  } else if (it.shape == Shape::kCapsule || choice >= 2) {
    rest = Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()));
  } else if (choice == 1) {
    rest = Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
  }
  return qyaw * rest;
}

bool penetrates(World& world, int item) {
  mj_forward(world.model(), world.data());
  const mjData* d = world.data();
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    int a = -1, b = -1;
    world.part_of_geom(con.geom1, &a);
    world.part_of_geom(con.geom2, &b);
    if ((a == item || b == item) && con.dist < -0.001) return true;
  }
  return false;
}

}  // namespace

SceneSpec SceneSpec::parse(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.empty() ? "{}" : text);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("scene is not JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument("scene must be a JSON object");
  SceneSpec s;
  s.scenario = j.value("scenario", std::string("single"));
  if (s.scenario != "single" && s.scenario != "cluttered" && s.scenario != "very-cluttered")
    throw std::invalid_argument("scene.scenario must be single, cluttered or very-cluttered, got '" + s.scenario + "'");
  if (j.contains("seed")) {
    if (!j["seed"].is_number_integer() || j["seed"].get<int64_t>() < 0)
      throw std::invalid_argument("scene.seed must be a non-negative integer");
    s.seed = j["seed"].get<uint64_t>();
  }
  if (j.contains("items")) {
    if (!j["items"].is_array()) throw std::invalid_argument("scene.items must be an array of item names");
    for (const auto& n : j["items"]) {
      if (!n.is_string()) throw std::invalid_argument("scene.items must be an array of item names");
      s.items.push_back(n.get<std::string>());
    }
  }
  return s;
}

std::vector<int> choose_items(const SceneSpec& spec, const Catalogue& catalogue, std::mt19937_64& rng) {
  std::vector<int> out;
  for (const auto& n : spec.items) out.push_back(catalogue.index_of(n) >= 0 ? catalogue.index_of(n) : -1);
  for (size_t i = 0; i < out.size(); ++i)
    if (out[i] < 0) throw std::invalid_argument("scene.items: unknown item '" + spec.items[i] + "'");
  if (!out.empty()) {
    if (out.size() > 12) throw std::invalid_argument("scene.items: at most 12 items");
    return out;
  }
  const int n_cat = static_cast<int>(catalogue.items().size());
  int n = 1;
  if (spec.scenario == "cluttered") n = std::uniform_int_distribution<int>(3, 5)(rng);
  if (spec.scenario == "very-cluttered") n = std::uniform_int_distribution<int>(5, 7)(rng);
  std::vector<int> all(n_cat);
  std::iota(all.begin(), all.end(), 0);
  std::shuffle(all.begin(), all.end(), rng);
  for (int i = 0; i < n; ++i) out.push_back(all[i % n_cat]);
  return out;
}

namespace {

double part_support(const ItemPart& p, const Eigen::Vector3d& l) {
  switch (p.shape) {
    case Shape::kBox:
      return std::abs(l.x()) * p.half[0] + std::abs(l.y()) * p.half[1] + std::abs(l.z()) * p.half[2];
    case Shape::kCylinder:
      return p.half[1] * std::abs(l.z()) + p.half[0] * std::sqrt(std::max(0.0, 1 - l.z() * l.z()));
    case Shape::kCapsule:
      return p.half[1] * std::abs(l.z()) + p.half[0];
  }
  return 0;
}

}  // namespace

double support(const Item& it, const Eigen::Matrix3d& rot, const Eigen::Vector3d& n) {
  const Eigen::Vector3d l = rot.transpose() * n;
  double best = -1e9;
  for (const ItemPart& p : it.parts) {
    const Eigen::Quaterniond q(p.quat[0], p.quat[1], p.quat[2], p.quat[3]);
    const Eigen::Vector3d pos(p.pos[0], p.pos[1], p.pos[2]);
    best = std::max(best, pos.dot(l) + part_support(p, q.conjugate() * l));
  }
  return best;
}

double settle(World& world, double max_s, bool damped) {
  const double t0 = world.time();
  int calm = 0;
  mjData* d = world.data();
  const int first_item_dof = world.model()->nv - 6 * world.num_items();
  while (world.time() - t0 < max_s) {
    if (damped) {
      for (int k = 0; k < 10; ++k) {
        world.step();
        for (int j = first_item_dof; j < world.model()->nv; ++j) d->qvel[j] *= 0.98;
      }
    } else {
      world.step(10);
    }
    calm = world.max_item_speed() < 0.003 ? calm + 10 : 0;
    if (calm >= 50 && world.time() - t0 > 0.2) break;
  }
  for (int i = 0; i < world.num_items(); ++i) {
    if (world.parked(i)) continue;
    if (off_table(world.item_pose(i).translation())) world.park_item(i);
  }
  return world.time() - t0;
}

bool off_table(const Eigen::Vector3d& p) {
  return p.z() < -0.02 || p.x() < layout::kTableX[0] || p.x() > layout::kTableX[1] ||
         p.y() < layout::kTableY[0] || p.y() > layout::kTableY[1];
}

double build_scene(World& world, const SceneSpec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const int n = world.num_items();
  const bool clutter = spec.scenario != "single";
  const int n_stack = spec.scenario == "very-cluttered" ? std::max(1, std::min(2, n - 3)) : 0;
  const Eigen::Vector3d centre((layout::kWorkX[0] + layout::kWorkX[1]) / 2, 0, 0);
  std::vector<int> placed;
  double t = 0;
  for (int i = 0; i < n; ++i) {
    const Item& it = world.item(i);
    bool ok = false;
    for (int attempt = 0; attempt < 40 && !ok; ++attempt) {
      const Eigen::Quaterniond q = random_orientation(it, rng);
      const Eigen::Matrix3d R = q.toRotationMatrix();
      Eigen::Vector3d p;
      const bool stack = clutter && i >= n - n_stack && !placed.empty();
      if (placed.empty() || !clutter) {
        const double span = clutter ? 0.4 : 1.0;
        p = Eigen::Vector3d(centre.x() + span * (uni(rng) - 0.5) * (layout::kWorkX[1] - layout::kWorkX[0]),
                            span * (uni(rng) - 0.5) * (layout::kWorkY[1] - layout::kWorkY[0]), 0);
        p.z() = support(it, R, Eigen::Vector3d::UnitZ()) + 0.003;
      } else {
        const int j = placed[static_cast<size_t>(uni(rng) * placed.size())];
        const Eigen::Isometry3d pj = world.item_pose(j);
        const Item& other = world.item(j);
        if (stack) {
          // Dropped on top of another item, a little off centre so it may tip over.
          p = pj.translation() + Eigen::Vector3d(0.02 * (uni(rng) - 0.5), 0.02 * (uni(rng) - 0.5), 0);
          p.z() = pj.translation().z() + support(other, pj.linear(), Eigen::Vector3d::UnitZ()) +
                  support(it, R, Eigen::Vector3d::UnitZ()) + 0.01;
        } else {
          // Touching: centres apart by the sum of the support distances along a random direction.
          const double phi = 2 * kPi * uni(rng);
          const Eigen::Vector3d dir(std::cos(phi), std::sin(phi), 0);
          const double dist = support(other, pj.linear(), dir) + support(it, R, -dir) + 0.001;
          p = pj.translation() + dist * dir;
          p.z() = support(it, R, Eigen::Vector3d::UnitZ()) + 0.003;
        }
      }
      if (p.x() < layout::kWorkX[0] || p.x() > layout::kWorkX[1] || p.y() < layout::kWorkY[0] ||
          p.y() > layout::kWorkY[1])
        continue;
      world.set_item_pose(i, make_pose(p, q));
      if (penetrates(world, i)) continue;
      ok = true;
    }
    if (!ok) {
      world.park_item(i);  // no room: the item stays out of the scene
      continue;
    }
    if (clutter) t += settle(world, 1.0, true);
    placed.push_back(i);
  }
  return t + settle(world, 3.0, true);
}

}  // namespace checkout::robot_sim
