#include "databar_limited.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <stdexcept>

#include "gtin.h"

namespace checkout::barcode_retail {
namespace {

// ISO/IEC 24724:2011, GS1 DataBar Limited: the seven character groups (value
// offset, combinations of the even elements, modules and widest element of the
// odd and the even elements), the 28 checksum weights and the 89 check
// characters (element widths, 18 modules each).
constexpr int kGSum[8] = {0, 183064, 820064, 1000776, 1491021, 1979845, 1996939, 2013571};
constexpr int kTEven[7] = {28, 728, 6454, 203, 2408, 1, 16632};
constexpr int kOddModules[7] = {17, 13, 9, 15, 11, 19, 7};
constexpr int kEvenModules[7] = {9, 13, 17, 11, 15, 7, 19};
constexpr int kOddWidest[7] = {6, 5, 3, 5, 4, 8, 1};
constexpr int kEvenWidest[7] = {3, 4, 6, 4, 5, 1, 8};
constexpr int kWeights[28] = {1,  3,  9, 27, 81, 65, 17, 51, 64, 14, 42, 37, 22, 66,
                              20, 60, 2, 6,  18, 54, 73, 41, 34, 13, 39, 28, 84, 74};
constexpr const char* kCheckChars[89] = {
    "11111111113311", "11111111123211", "11111111133111", "11111112113211", "11111112123111",
    "11111113113111", "11111211113211", "11111211123111", "11111212113111", "11111311113111",
    "11121111113211", "11121111123111", "11121112113111", "11121211113111", "11131111113111",
    "12111111113211", "12111111123111", "12111112113111", "12111211113111", "12121111113111",
    "13111111113111", "11111111212311", "11111111222211", "11111111232111", "11111112212211",
    "11111112222111", "11111113212111", "11111211212211", "11111211222111", "11111212212111",
    "11111311212111", "11121111212211", "11121111222111", "11121112212111", "11121211212111",
    "11131111212111", "12111111212211", "12111111222111", "12111112212111", "12111211212111",
    "12121111212111", "13111111212111", "11111111311311", "11111111321211", "11111112311211",
    "11121111311211", "12111111311211", "11111121112311", "11111121122211", "11111121132111",
    "11111122112211", "11121121112211", "11121121122111", "11121122112111", "11121221112111",
    "11131121112111", "12111121112211", "12111121122111", "12121121112111", "11112111112311",
    "11112111122211", "11112111132111", "11112112112211", "11112112122111", "11112211112211",
    "12112111112211", "12112111122111", "12112112112111", "12112211112111", "12122111112111",
    "13112111112111", "11211111112311", "11211111122211", "11211111132111", "11211112112211",
    "11211112122111", "11211113112111", "11211211112211", "11211211122111", "11221111112211",
    "21111111122211", "21111111132111", "21111112112211", "21111112122111", "21111113112111",
    "21111211122111", "21111212112111", "21121111122111", "21111111221211"};
constexpr int64_t kPairBase = 2013571;
constexpr int64_t kLinkage = 2015133531096;  // added to the value when a 2-D component is linked

int64_t combins(int n, int r) {
  if (r < 0 || n < r) return 0;
  int64_t v = 1;
  for (int i = 1; i <= r; ++i) v = v * (n - r + i) / i;
  return v;
}

// The number of width patterns that a first element of width `w` at position
// `bar` excludes from those before it (the spec's RSS width enumeration).
int64_t sub_value(int n, int w, int bar, int elements, int max_width, bool no_narrow,
                  int narrow_mask) {
  int64_t sub = combins(n - w - 1, elements - bar - 2);
  if (!no_narrow && narrow_mask == 0 && n - w - (elements - bar - 1) >= elements - bar - 1)
    sub -= combins(n - w - (elements - bar), elements - bar - 2);
  if (elements - bar - 1 > 1) {
    int64_t less = 0;
    for (int mxw = n - w - (elements - bar - 2); mxw > max_width; --mxw)
      less += combins(n - w - mxw - 1, elements - bar - 3);
    sub -= less * (elements - 1 - bar);
  } else if (n - w > max_width) {
    --sub;
  }
  return sub;
}

// Value -> widths of `elements` elements over `n` modules, none wider than
// `max_width`; with !no_narrow at least one element is 1 module.
std::array<int, 7> rss_widths(int64_t val, int n, int max_width, bool no_narrow) {
  constexpr int elements = 7;
  std::array<int, 7> w{};
  int narrow_mask = 0;
  int bar = 0;
  for (; bar < elements - 1; ++bar) {
    int width = 1;
    narrow_mask |= 1 << bar;
    int64_t sub = 0;
    for (;; ++width, narrow_mask &= ~(1 << bar)) {
      sub = sub_value(n, width, bar, elements, max_width, no_narrow, narrow_mask);
      val -= sub;
      if (val < 0) break;
    }
    val += sub;
    n -= width;
    w[bar] = width;
  }
  w[bar] = n;
  return w;
}

int64_t rss_value(const std::array<int, 7>& widths, int max_width, bool no_narrow) {
  constexpr int elements = 7;
  int n = std::accumulate(widths.begin(), widths.end(), 0);
  int64_t val = 0;
  int narrow_mask = 0;
  for (int bar = 0; bar < elements - 1; ++bar) {
    int width = 1;
    for (narrow_mask |= 1 << bar; width < widths[bar]; ++width, narrow_mask &= ~(1 << bar))
      val += sub_value(n, width, bar, elements, max_width, no_narrow, narrow_mask);
    n -= width;
  }
  return val;
}

std::array<int, 14> encode_character(int64_t value) {
  int g = 0;
  while (value >= kGSum[g + 1]) ++g;
  const int64_t v = value - kGSum[g];
  const auto odd = rss_widths(v / kTEven[g], kOddModules[g], kOddWidest[g], true);
  const auto even = rss_widths(v % kTEven[g], kEvenModules[g], kEvenWidest[g], false);
  std::array<int, 14> out{};
  for (int i = 0; i < 7; ++i) out[2 * i] = odd[i], out[2 * i + 1] = even[i];
  return out;
}

// 14 measured widths -> integer modules summing to `modules`; nearest first,
// then the total corrected where rounding was least sure.
std::array<int, 14> quantise(const double* px, int modules) {
  double sum = 0;
  for (int i = 0; i < 14; ++i) sum += px[i];
  std::array<double, 14> e{};
  std::array<int, 14> r{};
  int total = 0;
  for (int i = 0; i < 14; ++i) {
    e[i] = px[i] * modules / sum;
    r[i] = std::max(1, static_cast<int>(std::lround(e[i])));
    total += r[i];
  }
  while (total != modules) {
    int best = -1;
    double best_err = 1e9;
    for (int i = 0; i < 14; ++i) {
      if (total > modules && r[i] <= 1) continue;
      const double err = total < modules ? r[i] + 1 - e[i] : e[i] - (r[i] - 1);
      if (err < best_err) best_err = err, best = i;
    }
    if (best < 0) break;
    r[best] += total < modules ? 1 : -1;
    total += total < modules ? 1 : -1;
  }
  return r;
}

// A data character's value from its widths, or -1. All groups' odd module
// sums are odd: a character whose rounding put one module on the wrong side
// gets the cheapest single move between an odd and an even element.
int64_t decode_character(const double* px, std::array<int, 14>& widths) {
  widths = quantise(px, 26);
  int odd_sum = 0;
  for (int i = 0; i < 14; i += 2) odd_sum += widths[i];
  if (odd_sum % 2 == 0) {
    double sum = 0;
    for (int i = 0; i < 14; ++i) sum += px[i];
    double best = 1e9;
    int bi = -1, bj = -1, bd = 0;
    for (int i = 0; i < 14; i += 2)
      for (int j = 1; j < 14; j += 2)
        for (int d : {1, -1}) {  // odd element i gains d, even element j loses d
          if (widths[i] + d < 1 || widths[j] - d < 1) continue;
          const double ei = px[i] * 26 / sum, ej = px[j] * 26 / sum;
          const double cost = std::fabs(widths[i] + d - ei) + std::fabs(widths[j] - d - ej);
          if (cost < best) best = cost, bi = i, bj = j, bd = d;
        }
    if (bi < 0) return -1;
    widths[bi] += bd, widths[bj] -= bd;
    odd_sum += bd;
  }
  int g = -1;
  for (int k = 0; k < 7; ++k)
    if (kOddModules[k] == odd_sum) g = k;
  if (g < 0) return -1;
  std::array<int, 7> odd{}, even{};
  for (int i = 0; i < 7; ++i) {
    odd[i] = widths[2 * i], even[i] = widths[2 * i + 1];
    if (odd[i] > kOddWidest[g] || even[i] > kEvenWidest[g]) return -1;
  }
  // The even elements of a group with !no_narrow need one narrow element.
  if (*std::min_element(even.begin(), even.end()) > 1) return -1;
  const int64_t vo = rss_value(odd, kOddWidest[g], true),
                ve = rss_value(even, kEvenWidest[g], false);
  if (ve >= kTEven[g] || vo * kTEven[g] + ve >= kGSum[g + 1] - kGSum[g]) return -1;
  return kGSum[g] + vo * kTEven[g] + ve;
}

// Sub-pixel edges of one grey line against its local mean; runs between them,
// each with whether it is dark.
// `origin` is the first edge's position.
void runs_of_line(const float* p, const float* t, int n, std::vector<double>& runs,
                  std::vector<bool>& dark, double& origin) {
  runs.clear();
  dark.clear();
  double last = -1;
  origin = 0;
  for (int i = 1; i < n; ++i) {
    const double a = p[i - 1] - t[i - 1], b = p[i] - t[i];
    if ((a < 0) == (b < 0)) continue;
    const double x = i - 1 + a / (a - b);
    if (last >= 0) {
      runs.push_back(x - last);
      dark.push_back(a < 0);  // the run that just ended was dark
    } else {
      origin = x;
    }
    last = x;
  }
}

}  // namespace

std::array<int, kLimitedElements> encode_databar_limited(const std::string& gtin14) {
  if (gtin14.size() != 14 || !is_valid_gtin(gtin14) || (gtin14[0] != '0' && gtin14[0] != '1'))
    throw std::invalid_argument(
        "DataBar Limited encodes a valid GTIN-14 with indicator 0 or 1, not '" + gtin14 + "'");
  const int64_t value = std::stoll(gtin14.substr(0, 13));
  const auto left = encode_character(value / kPairBase),
             right = encode_character(value % kPairBase);
  int checksum = 0;
  for (int i = 0; i < 14; ++i) checksum += kWeights[i] * left[i] + kWeights[i + 14] * right[i];
  checksum %= 89;
  std::array<int, kLimitedElements> out{};
  out[0] = out[1] = out[44] = out[45] = 1;
  for (int i = 0; i < 14; ++i) {
    out[2 + i] = left[i];
    out[16 + i] = kCheckChars[checksum][i] - '0';
    out[30 + i] = right[i];
  }
  return out;
}

std::optional<std::string> decode_databar_limited_runs(const double* r) {
  double total = 0;
  for (int i = 0; i < 45; ++i) total += r[i];
  const double m = total / (kLimitedModules - 1);
  // Guards: single-module elements (generous: print gain, blur).
  for (int i : {0, 43, 44})
    if (r[i] < 0.4 * m || r[i] > 1.9 * m) return std::nullopt;
  std::array<int, 14> lw{}, rw{};
  const int64_t left = decode_character(r + 1, lw);
  if (left < 0) return std::nullopt;
  const int64_t right = decode_character(r + 29, rw);
  if (right < 0) return std::nullopt;
  const std::array<int, 14> cw = quantise(r + 15, 18);
  int check = -1;
  for (int k = 0; k < 89 && check < 0; ++k) {
    bool same = true;
    for (int i = 0; i < 14 && same; ++i) same = kCheckChars[k][i] - '0' == cw[i];
    if (same) check = k;
  }
  if (check < 0) return std::nullopt;
  int checksum = 0;
  for (int i = 0; i < 14; ++i) checksum += kWeights[i] * lw[i] + kWeights[i + 14] * rw[i];
  if (checksum % 89 != check) return std::nullopt;
  int64_t value = left * kPairBase + right;
  if (value >= kLinkage) value -= kLinkage;  // linked to a 2-D component: the GTIN is the same
  if (value >= 2000000000000) return std::nullopt;  // indicator digit 0 or 1 only
  char digits[14];
  std::snprintf(digits, sizeof digits, "%013lld", static_cast<long long>(value));
  std::string g(digits);
  return g + gs1_check_digit(g);
}

// Rows each side of a scan line that are filtered with it (>= the Gaussian's
// 3 plus the mean's 1).
constexpr int kStripHalf = 8;

RawReads read_databar_limited(const cv::Mat& gray, bool aligned) {
  RawReads out;
  if (gray.empty() || gray.type() != CV_8UC1) return out;
  struct Seen {
    int rows = 0;
    float u0 = 1e9f, u1 = -1e9f, v0 = 1e9f, v1 = -1e9f;
  };
  for (int pass = 0; pass < (aligned ? 1 : 2); ++pass) {
    cv::Mat img;
    if (pass == 0)
      img = gray;
    else
      cv::transpose(gray, img);
    if (img.cols < kLimitedModules) continue;
    const int win = std::max(15, img.cols / 6) | 1;
    std::map<std::string, Seen> seen;
    std::vector<double> runs;
    std::vector<bool> dark;
    const int lines = 24;
    for (int k = 1; k < lines; ++k) {
      const int y = img.rows * k / lines;
      // Only a strip around the scan line is filtered (the whole 2 MP frame
      // cost ~200 ms per view): the Gaussian reaches 3 rows, the mean 1 more,
      // so the line's values equal those of filtering the whole image.
      const int y0 = std::max(0, y - kStripHalf), y1 = std::min(img.rows, y + kStripHalf + 1);
      cv::Mat strip, smooth, mean;
      img.rowRange(y0, y1).convertTo(strip, CV_32F);
      cv::GaussianBlur(strip, smooth, {0, 0}, 0.7, 0.7);
      // The local mean over a window a few characters long is the threshold.
      cv::blur(smooth, mean, cv::Size(win, 3));
      double origin = 0;
      runs_of_line(smooth.ptr<float>(y - y0), mean.ptr<float>(y - y0), img.cols, runs, dark,
                   origin);
      if (runs.size() < 45) continue;
      // At each bar: the symbol as printed, or mirrored (guard bar and space
      // first, the characters reversed): the same runs read backwards.
      double start = 0;
      for (size_t s = 0; s + 45 <= runs.size(); start += runs[s], ++s) {
        if (!dark[s]) continue;
        std::optional<std::string> g = decode_databar_limited_runs(runs.data() + s);
        if (!g) {
          double back[45];
          std::reverse_copy(runs.begin() + s, runs.begin() + s + 45, back);
          g = decode_databar_limited_runs(back);
        }
        if (!g) continue;
        const double len = std::accumulate(runs.begin() + s, runs.begin() + s + 45, 0.0);
        Seen& e = seen[*g];
        const float a = static_cast<float>(origin + start);
        e.rows++;
        e.u0 = std::min(e.u0, a), e.u1 = std::max(e.u1, a + static_cast<float>(len));
        e.v0 = std::min(e.v0, static_cast<float>(y)), e.v1 = std::max(e.v1, static_cast<float>(y));
      }
    }
    for (const auto& [g, e] : seen) {
      if (e.rows < 2) continue;
      RawRead r;
      r.decoder = Decoder::kOwnLimited;
      r.format = "DataBarLimited";
      r.text = "01" + g;
      r.gs1 = true;
      std::array<Point, 4> c = {Point{e.u0, e.v0}, Point{e.u1, e.v0}, Point{e.u1, e.v1},
                                Point{e.u0, e.v1}};
      if (pass == 1)
        for (Point& p : c) std::swap(p.u, p.v);
      r.corners = c;
      out.push_back(r);
    }
  }
  return out;
}

cv::Mat render_databar_limited(const std::string& gtin14, int module_px, int height, int quiet) {
  const auto w = encode_databar_limited(gtin14);
  cv::Mat img(height + 2 * quiet * module_px, (kLimitedModules + 2 * quiet) * module_px, CV_8UC1,
              cv::Scalar(220));
  int x = quiet * module_px;
  for (int i = 0; i < kLimitedElements; ++i) {
    if (i % 2 == 1)
      cv::rectangle(img, cv::Rect(x, quiet * module_px, w[i] * module_px, height), cv::Scalar(30),
                    cv::FILLED);
    x += w[i] * module_px;
  }
  return img;
}

}  // namespace checkout::barcode_retail
