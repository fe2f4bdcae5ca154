#include "robust_grasps.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "paper_orientation.h"

namespace checkout::grasp_klingbeil {
namespace {

constexpr int kBlock = 64;  // iterations per seeded block: the unit of parallel work

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Portable uniform [0, 1): std distributions differ between standard libraries.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

Eigen::Vector3d vec(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

struct Candidate {
  double score;
  int angle;
  int32_t mu, eta;
  int int_count, ext_count;
};

class Sampler {
 public:
  Sampler(const PlanningImage& img, const std::vector<AnglePlanarGrasps>& angles, const PlannerConfig& c)
      : img_(img), angles_(angles), c_(c) {
    for (size_t a = 0; a < angles.size(); ++a) {
      for (int32_t g : angles[a].top) {
        total_ += angles[a].grasps[g].score;
        cumulative_.push_back(total_);
        entries_.push_back({static_cast<int>(a), g});
      }
    }
  }

  bool empty() const { return entries_.empty() || !(total_ > 0); }

  // One block of iterations with its own generator.
  void run_block(int block, int iterations, std::vector<Candidate>* out, SamplingStats* st) const {
    std::mt19937_64 rng(splitmix64(c_.seed ^ splitmix64(static_cast<uint64_t>(block))));
    for (int it = 0; it < iterations; ++it) {
      ++st->samples;
      const double r = uniform01(rng) * total_;
      const size_t e = std::min(entries_.size() - 1,
                                static_cast<size_t>(std::upper_bound(cumulative_.begin(), cumulative_.end(), r) -
                                                    cumulative_.begin()));
      const int side = (rng() >> 63) ? 1 : -1;
      sample(entries_[e].first, entries_[e].second, side, out, st);
    }
  }

 private:
  double px_per_m(double z) const { return img_.intrinsics.fx / z; }

  void project(const Eigen::Vector3d& p, double* u, double* v) const {
    const Intrinsics& k = img_.intrinsics;
    *u = k.fx * p.x() / p.z() + k.cx;
    *v = k.fy * p.y() / p.z() + k.cy;
  }

  // Index along line l of the pixel nearest to camera point p, clamped to the line.
  int index_on_line(const SearchLines& lines, int l, const Eigen::Vector3d& p) const {
    double u, v;
    project(p, &u, &v);
    int line, pos;
    lines.locate(u, v, &line, &pos);
    return std::clamp(pos - lines.first_pos(l), 0, lines.length(l) - 1);
  }

  // Planar grasps of line l whose first contact lies within `radius` indices of k.
  std::pair<const PlanarGrasp*, const PlanarGrasp*> near(const AnglePlanarGrasps& ag, int l, int k,
                                                         int radius) const {
    const PlanarGrasp* b = ag.grasps.data() + ag.line_begin[l];
    const PlanarGrasp* e = ag.grasps.data() + ag.line_begin[l + 1];
    auto lo = std::lower_bound(b, e, k - radius, [](const PlanarGrasp& g, int v) { return g.ki < v; });
    auto hi = std::upper_bound(lo, e, k + radius, [](int v, const PlanarGrasp& g) { return v < g.ki; });
    return {lo, hi};
  }

  // The planar grasp on line l2 most like mu (similar grasp-depth and spread) near
  // where mu's contacts land `shift` pixels over, perpendicular to the lines.
  const PlanarGrasp* partner(const AnglePlanarGrasps& ag, const PlanarGrasp& mu, const Eigen::Vector3d& mci,
                             const Eigen::Vector3d& mcj, int l2, double shift, int radius) const {
    const SearchLines& lines = *ag.lines;
    auto shifted_index = [&](const Eigen::Vector3d& p) {
      double u, v;
      project(p, &u, &v);
      int line, pos;
      lines.locate(u + shift * lines.perp_u(), v + shift * lines.perp_v(), &line, &pos);
      return pos - lines.first_pos(l2);
    };
    const int ti = shifted_index(mci), tj = shifted_index(mcj);
    const PlanarGrasp* eta = nullptr;
    int best_offset = 2 * radius + 1;
    auto [lo, hi] = near(ag, l2, ti, radius);
    for (const PlanarGrasp* g = lo; g != hi; ++g) {
      if (std::abs(g->depth - mu.depth) > c_.similar_depth_tolerance) continue;
      if (std::abs(g->spread - mu.spread) > c_.similar_spread_tolerance) continue;
      const int offset = std::abs(g->ki - ti) + std::abs(g->kj - tj);
      if (offset < best_offset) {
        best_offset = offset;
        eta = g;
      }
    }
    return eta;
  }

  void sample(int a, int32_t mu_index, int side, std::vector<Candidate>* out, SamplingStats* st) const {
    const AnglePlanarGrasps& ag = angles_[a];
    const SearchLines& lines = *ag.lines;
    const PlanarGrasp& mu = ag.grasps[mu_index];
    const Eigen::Vector3d mci = vec(mu.ci), mcj = vec(mu.cj);
    const double z = 0.5 * (mci.z() + mcj.z());
    const double lines_per_m = px_per_m(z) / lines.spacing();
    const int gap = std::max(1, static_cast<int>(std::lround((c_.pad_width + c_.pair_margin) * lines_per_m)));
    const int radius = std::max(2, static_cast<int>(std::lround(c_.match_radius * px_per_m(z))));
    // The partner one gap over on the drawn side, else on the other side (mu may
    // sit at an end of the object).
    const PlanarGrasp* eta = nullptr;
    int l2 = -1;
    for (int attempt = 0; attempt < 2 && !eta; ++attempt, side = -side) {
      l2 = mu.line + side * gap;
      if (l2 < 0 || l2 >= lines.count()) continue;
      eta = partner(ag, mu, mci, mcj, l2, side * gap * lines.spacing(), radius);
    }
    // A part narrower than a pad along the pads (a standing bottle's neck) has
    // no similar planar grasp a pad width over, nor half of it, on either side:
    // the pads cover it whole, and a partner nearer on it stands for the pad's
    // other edge. (Mid-way across a wider item, a grasp half a gap over pairs
    // with others: that item has the paper's pairs.)
    const int narrow =
        std::max(1, static_cast<int>(std::lround(c_.narrow_pair_spacing * lines_per_m)));
    if (!eta && c_.narrow_pair_spacing > 0 && narrow < gap) {
      const int half = std::max(narrow + 1, (gap + 1) / 2);
      bool wider = false;
      for (int s = -1; s <= 1 && !wider; s += 2) {
        const int lh = mu.line + s * half;
        wider = lh >= 0 && lh < lines.count() &&
                partner(ag, mu, mci, mcj, lh, s * half * lines.spacing(), radius) != nullptr;
      }
      for (int attempt = 0; !wider && attempt < 2 && !eta; ++attempt, side = -side) {
        l2 = mu.line + side * narrow;
        if (l2 < 0 || l2 >= lines.count()) continue;
        eta = partner(ag, mu, mci, mcj, l2, side * narrow * lines.spacing(), radius);
      }
    }
    if (!eta) {
      ++st->no_partner;
      return;
    }

    const Eigen::Vector3d eci = vec(eta->ci), ecj = vec(eta->cj);
    const int ext = static_cast<int>(std::lround(c_.ext_length * lines_per_m));
    const int l_lo = std::max(0, std::min(mu.line, l2) - ext);
    const int l_hi = std::min(lines.count() - 1, std::max(mu.line, l2) + ext);
    double score = 0;
    int n_int = 0, n_ext = 0;
    for (int l = l_lo; l <= l_hi; ++l) {
      const double t = static_cast<double>(l - mu.line) / static_cast<double>(l2 - mu.line);
      const Eigen::Vector3d pi = mci + t * (eci - mci), pj = mcj + t * (ecj - mcj);
      if (lines.length(l) == 0) continue;
      const int ki = index_on_line(lines, l, pi), kj = index_on_line(lines, l, pj);
      const bool interior = t >= 0.0 && t <= 1.0;
      if (interior && !slice_fits(lines, l, ki, kj, std::max(pi.z(), pj.z()))) {
        ++st->infeasible;
        return;  // J_G = -infinity: the region inside the grasp does not fit the hand
      }
      double best = 0;
      auto [glo, ghi] = near(ag, l, ki, radius);
      for (const PlanarGrasp* g = glo; g != ghi; ++g) {
        const double di = (vec(g->ci) - pi).norm(), dj = (vec(g->cj) - pj).norm();
        if (di > c_.match_radius || dj > c_.match_radius) continue;
        const double delta = 0.5 * (di + dj) / c_.discount_length;
        best = std::max(best, g->score / (1.0 + delta));
      }
      if (best > 0) (interior ? n_int : n_ext)++;
      score += best;
    }
    ++st->scored;
    if (score > 0) {
      out->push_back({score, a, mu_index, static_cast<int32_t>(eta - ag.grasps.data()), n_int, n_ext});
    }
  }

  // The visible slice between two predicted contacts on line l may rise at most
  // max_grasp_depth above the fingertips' level (else the palm hits it).
  bool slice_fits(const SearchLines& lines, int l, int ka, int kb, double tip_z) const {
    if (ka > kb) std::swap(ka, kb);
    const int32_t* pix = lines.pixels(l);
    float top = INFINITY;
    for (int k = ka; k <= kb; ++k) {
      const float z = img_.z(pix[k]);
      if (z < top) top = z;  // NaN never lowers top
    }
    return !(tip_z - top > c_.max_grasp_depth + 1e-6);
  }

  const PlanningImage& img_;
  const std::vector<AnglePlanarGrasps>& angles_;
  const PlannerConfig& c_;
  std::vector<double> cumulative_;
  std::vector<std::pair<int, int32_t>> entries_;
  double total_ = 0;
};

RobustGrasp make_grasp(const std::vector<AnglePlanarGrasps>& angles, const Candidate& cand,
                       const PlannerConfig& c) {
  const AnglePlanarGrasps& ag = angles[cand.angle];
  const PlanarGrasp& mu = ag.grasps[cand.mu];
  const PlanarGrasp& eta = ag.grasps[cand.eta];
  RobustGrasp g;
  g.contact[0] = 0.5 * (vec(mu.ci) + vec(eta.ci));
  g.contact[1] = 0.5 * (vec(mu.cj) + vec(eta.cj));
  g.position = 0.5 * (g.contact[0] + g.contact[1]);
  // Approach = the optical axis, along which the planar grasps measured their
  // grasp-depth; closing = the contact chord perpendicular to it. (The paper's
  // normal u of the contact plane tilts by tens of degrees when one contact is on
  // a visible face and the other on a hidden edge; see README.)
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d y = g.contact[1] - g.contact[0];
  y.z() = 0;
  if (y.norm() < 1e-9) y = Eigen::Vector3d::UnitX();
  y.normalize();
  g.rotation.col(0) = x;
  g.rotation.col(1) = y;
  g.rotation.col(2) = x.cross(y);
  if (c.grasp_orientation == "contact_plane")
    g.rotation = contact_plane_orientation(vec(mu.ci), vec(mu.cj), vec(eta.ci), vec(eta.cj));
  g.spread = 0.5 * (mu.spread + eta.spread);
  g.grasp_depth = 0.5 * (mu.depth + eta.depth);
  g.score = cand.score;
  g.angle = cand.angle;
  g.int_count = cand.int_count;
  g.ext_count = cand.ext_count;
  return g;
}

bool distinct(const RobustGrasp& a, const RobustGrasp& b, const PlannerConfig& c) {
  if ((a.position - b.position).norm() >= c.distinct_distance) return true;
  const double cos_max = std::cos(c.distinct_angle_deg * std::numbers::pi / 180.0);
  return std::abs(a.rotation.col(1).dot(b.rotation.col(1))) <= cos_max;
}

}  // namespace

std::vector<RobustGrasp> find_robust_grasps(const PlanningImage& img,
                                            const std::vector<AnglePlanarGrasps>& angles,
                                            const PlannerConfig& c, int max_count, SamplingStats* stats,
                                            const Eigen::Vector3d* table_normal,
                                            WorkSharing* sharing) {
  SamplingStats total;
  std::vector<RobustGrasp> result;
  Sampler sampler(img, angles, c);
  if (sampler.empty()) {
    if (stats) *stats = total;
    return result;
  }
  const int blocks = (c.iterations + kBlock - 1) / kBlock;
  std::vector<std::vector<Candidate>> found(blocks);
  std::vector<SamplingStats> block_stats(blocks);
  WorkSharing own;
  (sharing ? *sharing : own).parallel_for(blocks, c.threads, [&](int b) {
    const int n = std::min(kBlock, c.iterations - b * kBlock);
    sampler.run_block(b, n, &found[b], &block_stats[b]);
  });

  std::vector<Candidate> all;
  for (int b = 0; b < blocks; ++b) {
    all.insert(all.end(), found[b].begin(), found[b].end());
    total.samples += block_stats[b].samples;
    total.no_partner += block_stats[b].no_partner;
    total.infeasible += block_stats[b].infeasible;
    total.scored += block_stats[b].scored;
  }
  std::stable_sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  std::vector<RobustGrasp> ordered;
  ordered.reserve(all.size());
  for (const Candidate& cand : all) ordered.push_back(make_grasp(angles, cand, c));
  if (table_normal) {
    // |closing . n| = sin(tilt out of the table plane).
    const double max_sin = std::sin(c.max_closing_tilt_deg * std::numbers::pi / 180.0);
    for (RobustGrasp& g : ordered) g.closing_level = std::abs(g.rotation.col(1).dot(*table_normal)) <= max_sin + 1e-12;
    std::stable_partition(ordered.begin(), ordered.end(), [](const RobustGrasp& g) { return g.closing_level; });
  }
  for (const RobustGrasp& g : ordered) {
    bool keep = true;
    for (const RobustGrasp& r : result) keep = keep && distinct(g, r, c);
    if (!keep) continue;
    result.push_back(g);
    if (static_cast<int>(result.size()) >= max_count) break;
  }
  if (stats) *stats = total;
  return result;
}

}  // namespace checkout::grasp_klingbeil
