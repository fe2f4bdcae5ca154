#include "cli_args.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace checkout::grasp_klingbeil {
namespace {

std::string read_file(const std::string& flag, const std::string& path) {
  std::ifstream f(path);
  if (!f) throw UsageError(flag + ": cannot read '" + path + "'");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Eigen::Isometry3d make_pose(const std::vector<double>& v) {
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1.0) > 1e-3)
    throw UsageError("--camera-pose: the quaternion (qw, qx, qy, qz) must have unit length");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return t;
}

}  // namespace

std::vector<double> parse_numbers(const std::string& flag, const std::string& text, size_t count) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    double x = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), x);
    if (ec != std::errc() || end != part.data() + part.size() || !std::isfinite(x))
      throw UsageError(flag + ": not a number: '" + part + "'");
    v.push_back(x);
  }
  if (v.size() != count)
    throw UsageError(flag + ": need " + std::to_string(count) + " comma-separated numbers");
  return v;
}

Eigen::Isometry3d parse_camera_pose(const std::string& text) {
  if (!text.empty() && (std::isdigit(static_cast<unsigned char>(text[0])) || text[0] == '-' ||
                        text[0] == '+' || text[0] == '.'))
    return make_pose(parse_numbers("--camera-pose", text, 7));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file("--camera-pose", text));
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError("--camera-pose: '" + text + "' is not valid JSON");
  }
  const auto pos = j.find("position"), ori = j.find("orientation");
  if (!j.is_object() || pos == j.end() || ori == j.end() || !pos->is_array() || pos->size() != 3 ||
      !ori->is_array() || ori->size() != 4)
    throw UsageError("--camera-pose: '" + text +
                     "' needs \"position\": [x, y, z] and \"orientation\": [w, x, y, z]");
  std::vector<double> v;
  for (const auto* arr : {&*pos, &*ori})
    for (const auto& e : *arr) {
      if (!e.is_number())
        throw UsageError("--camera-pose: '" + text + "' holds a value that is not a number");
      v.push_back(e.get<double>());
    }
  return make_pose(v);
}

PlannerConfig parse_config(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\n");
  if (first != std::string::npos && text[first] == '{') return config_from_json(text);
  return config_from_json(read_file("--config", text));
}

}  // namespace checkout::grasp_klingbeil
