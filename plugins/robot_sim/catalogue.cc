#include "catalogue.h"

#include <ZXing/BitMatrix.h>
#include <ZXing/MultiFormatWriter.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace checkout::robot_sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<bool> encode_modules(const std::string& code, const std::string& symbology) {
  const auto format =
      symbology == "EAN-13" ? ZXing::BarcodeFormat::EAN13 : ZXing::BarcodeFormat::UPCA;
  const ZXing::BitMatrix m = ZXing::MultiFormatWriter(format).setMargin(0).encode(code, 0, 1);
  std::vector<bool> out(m.width());
  for (int x = 0; x < m.width(); ++x) out[x] = m.get(x, 0);
  return out;
}

Label parse_label(const nlohmann::json& j, Shape shape) {
  Label l;
  const std::string face = j.at("face").get<std::string>();
  const bool signed_face =
      face.size() == 2 && (face[0] == '+' || face[0] == '-') && face[1] >= 'x' && face[1] <= 'z';
  if (shape == Shape::kBox) {
    if (!signed_face)
      throw std::runtime_error("label.face must be one of +x -x +y -y +z -z, got '" + face + "'");
    l.sign = face[0] == '+' ? 1 : -1;
    l.axis = face[1] - 'x';
  } else if (shape == Shape::kCylinder && signed_face && face[1] == 'z') {
    l.sign = face[0] == '+' ? 1 : -1;
    l.axis = 2;
  } else if (face == "side") {
    l.wrapped = true;
  } else {
    throw std::runtime_error(
        std::string("label.face of a ") +
        (shape == Shape::kCylinder ? "cylinder must be side, +z or -z" : "capsule must be side") +
        ", got '" + face + "'");
  }
  const std::string orientation = j.value("orientation", std::string("picket"));
  if (orientation != "picket" && orientation != "ladder")
    throw std::runtime_error("label.orientation must be picket or ladder, got '" + orientation +
                             "'");
  if (orientation == "ladder" && !l.wrapped)
    throw std::runtime_error("label.orientation ladder needs a label wrapped around a side");
  l.ladder = orientation == "ladder";
  l.module_m = j.value("module_mm", 0.33) * 1e-3;
  l.bar_height_m = j.value("bar_height_mm", 22.85) * 1e-3;
  if (l.module_m < 0.2e-3 || l.module_m > 0.7e-3)
    throw std::runtime_error("label.module_mm outside GS1's 0.264..0.66 mm range");
  return l;
}

// One solid: {"shape", "size_m", "pos_m" (optional), "axis" (cylinder/capsule: x, y
// or z, default z)}.
ItemPart parse_part(const nlohmann::json& j) {
  ItemPart p;
  const std::string shape = j.at("shape").get<std::string>();
  const auto size = j.at("size_m").get<std::vector<double>>();
  if (shape == "box" && size.size() == 3) {
    p.shape = Shape::kBox;
    p.half = {size[0] / 2, size[1] / 2, size[2] / 2};
  } else if (shape == "cylinder" && size.size() == 2) {
    p.shape = Shape::kCylinder;
    p.half = {size[0] / 2, size[1] / 2, 0};
  } else if (shape == "capsule" && size.size() == 2 && size[1] > size[0]) {
    p.shape = Shape::kCapsule;
    p.half = {size[0] / 2, (size[1] - size[0]) / 2, 0};
  } else {
    throw std::runtime_error("shape must be box [x,y,z], cylinder [d,h], capsule [d,l>d] or compound with parts");
  }
  if (*std::min_element(size.begin(), size.end()) <= 0.002)
    throw std::runtime_error("size_m entries must exceed 2 mm");
  if (j.contains("pos_m")) {
    const auto pos = j.at("pos_m").get<std::vector<double>>();
    if (pos.size() != 3) throw std::runtime_error("pos_m needs 3 values");
    p.pos = {pos[0], pos[1], pos[2]};
  }
  const std::string axis = j.value("axis", std::string("z"));
  if (axis != "x" && axis != "y" && axis != "z") throw std::runtime_error("part axis must be x, y or z");
  if (axis != "z" && p.shape == Shape::kBox) throw std::runtime_error("box parts take yaw_deg, not axis");
  // Rotations taking the part's z axis to x (about y by +90 deg) or to y (about x by
  // -90 deg), then turned by yaw_deg about the item's z axis (the walls of a bowl).
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (axis == "x") q = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY());
  if (axis == "y") q = Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX());
  const double yaw = j.value("yaw_deg", 0.0);
  if (!std::isfinite(yaw)) throw std::runtime_error("yaw_deg must be finite");
  q = Eigen::AngleAxisd(yaw * kPi / 180, Eigen::Vector3d::UnitZ()) * q;
  p.quat = {q.w(), q.x(), q.y(), q.z()};
  return p;
}

}  // namespace

bool gtin_check_ok(std::string_view digits) {
  if (digits.size() != 8 && digits.size() != 12 && digits.size() != 13 && digits.size() != 14)
    return false;
  int sum = 0;
  for (size_t i = 0; i + 1 < digits.size(); ++i) {
    const char c = digits[digits.size() - 2 - i];
    if (c < '0' || c > '9') return false;
    sum += (c - '0') * (i % 2 == 0 ? 3 : 1);
  }
  const char last = digits.back();
  return last >= '0' && last <= '9' && (10 - sum % 10) % 10 == last - '0';
}

double ItemPart::volume() const {
  switch (shape) {
    case Shape::kBox: return 8 * half[0] * half[1] * half[2];
    case Shape::kCylinder: return kPi * half[0] * half[0] * 2 * half[1];
    case Shape::kCapsule: return kPi * half[0] * half[0] * (2 * half[1] + 4.0 / 3 * half[0]);
  }
  return 0;
}

double ItemPart::bounding_radius() const {
  switch (shape) {
    case Shape::kBox: return std::sqrt(half[0] * half[0] + half[1] * half[1] + half[2] * half[2]);
    case Shape::kCylinder: return std::hypot(half[0], half[1]);
    case Shape::kCapsule: return half[0] + half[1];
  }
  return 0;
}

double Item::bounding_radius() const {
  double r = 0;
  for (const ItemPart& p : parts) r = std::max(r, std::hypot(p.pos[0], p.pos[1], p.pos[2]) + p.bounding_radius());
  return r;
}

std::array<double, 3> Item::extent_m() const {
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (const ItemPart& p : parts) {
    // The part's half extents along its own axes: a cylinder or capsule runs along z.
    const double r = p.half[0];
    const std::array<double, 3> h = p.shape == Shape::kBox        ? p.half
                                    : p.shape == Shape::kCylinder ? std::array{r, r, p.half[1]}
                                                                  : std::array{r, r, p.half[1] + r};
    const auto [w, x, y, z] = p.quat;
    const double R[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                            {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                            {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    for (int i = 0; i < 3; ++i) {
      const double e =
          std::abs(R[i][0]) * h[0] + std::abs(R[i][1]) * h[1] + std::abs(R[i][2]) * h[2];
      lo[i] = std::min(lo[i], p.pos[i] - e);
      hi[i] = std::max(hi[i], p.pos[i] + e);
    }
  }
  return {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
}

std::string Catalogue::default_path() {
  if (const char* env = std::getenv("CHECKOUT_SIM_ITEMS")) return env;
  return CHECKOUT_ROBOT_SIM_ITEMS;
}

Catalogue Catalogue::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open item catalogue " + path);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error("item catalogue " + path + " is not JSON: " + e.what());
  }
  Catalogue cat;
  for (const auto& j : doc.at("items")) {
    Item it;
    it.name = j.at("name").get<std::string>();
    try {
      it.display_name = j.value("display_name", it.name);
      if (j.at("shape").get<std::string>() == "compound") {
        if (!j.contains("parts") || !j["parts"].is_array() || j["parts"].size() < 2 || j["parts"].size() > 12)
          throw std::runtime_error("a compound item needs 2-12 parts");
        for (const auto& pj : j["parts"]) it.parts.push_back(parse_part(pj));
      } else {
        it.parts.push_back(parse_part(j));
        const auto size = j.at("size_m").get<std::vector<double>>();
        if (*std::min_element(size.begin(), size.end()) <= 0.005)
          throw std::runtime_error("size_m entries must exceed 5 mm");
      }
      it.shape = it.parts[0].shape;
      it.half = it.parts[0].half;
      it.mass_kg = j.at("mass_kg").get<double>();
      it.friction = j.at("friction").get<double>();
      if (it.mass_kg <= 0 || it.friction <= 0) throw std::runtime_error("mass and friction must be > 0");
      double volume = 0;
      for (const ItemPart& p : it.parts) volume += p.volume();
      for (ItemPart& p : it.parts) p.mass_kg = it.mass_kg * p.volume() / volume;
      const auto rgb = j.at("color_rgb").get<std::vector<int>>();
      if (rgb.size() != 3) throw std::runtime_error("color_rgb needs 3 values");
      for (int k = 0; k < 3; ++k) it.color[k] = std::clamp(rgb[k], 0, 255) / 255.0;
      it.code = j.at("gtin").get<std::string>();
      it.symbology = j.at("symbology").get<std::string>();
      const size_t want = it.symbology == "EAN-13" ? 13 : it.symbology == "UPC-A" ? 12 : 0;
      if (want == 0) throw std::runtime_error("symbology must be EAN-13 or UPC-A");
      if (it.code.size() != want || !gtin_check_ok(it.code))
        throw std::runtime_error("gtin '" + it.code + "' is not a valid " + it.symbology);
      it.gtin14 = std::string(14 - it.code.size(), '0') + it.code;
      it.label_part = j.at("label").value("part", 0);
      if (it.label_part < 0 || it.label_part >= static_cast<int>(it.parts.size()))
        throw std::runtime_error("label.part must name one of the item's parts");
      it.label = parse_label(j.at("label"), it.parts[it.label_part].shape);
      it.label.modules = encode_modules(it.code, it.symbology);
      it.price_cents = j.at("price_cents").get<long>();
      if (j.contains("pack_mm")) {
        const auto pack = j["pack_mm"].get<std::vector<int>>();
        if (pack.size() != 3 || *std::min_element(pack.begin(), pack.end()) < 1)
          throw std::runtime_error("pack_mm needs three sides of at least 1 mm");
        std::copy(pack.begin(), pack.end(), it.pack_mm.begin());
      }
    } catch (const std::exception& e) {
      throw std::runtime_error("item catalogue " + path + ", item '" + it.name + "': " + e.what());
    }
    if (cat.index_of(it.name) >= 0)
      throw std::runtime_error("item catalogue " + path + ": duplicate item '" + it.name + "'");
    cat.items_.push_back(std::move(it));
  }
  if (cat.items_.empty()) throw std::runtime_error("item catalogue " + path + " has no items");
  return cat;
}

int Catalogue::index_of(std::string_view name) const {
  for (size_t i = 0; i < items_.size(); ++i)
    if (items_[i].name == name) return static_cast<int>(i);
  return -1;
}

const Item& Catalogue::find(std::string_view name) const {
  const int i = index_of(name);
  if (i < 0) throw std::invalid_argument("unknown item '" + std::string(name) + "'");
  return items_[i];
}

}  // namespace checkout::robot_sim
