#include "acceptance.h"

#include <algorithm>
#include <map>
#include <utility>

namespace checkout::barcode_retail {
namespace {

struct Box {
  float u0, v0, u1, v1;
};

Box padded_box(const std::array<Point, 4>& c) {
  Box b{c[0].u, c[0].v, c[0].u, c[0].v};
  for (const Point& p : c) b.u0 = std::min(b.u0, p.u), b.u1 = std::max(b.u1, p.u), b.v0 = std::min(b.v0, p.v), b.v1 = std::max(b.v1, p.v);
  // Linear decoders may report a single scan line: pad by a share of the length.
  const float pad = 4 + 0.1f * std::max(b.u1 - b.u0, b.v1 - b.v0);
  return {b.u0 - pad, b.v0 - pad, b.u1 + pad, b.v1 + pad};
}

// zbar 0.23 ignores Code 128's FNC4 (shift to Latin-1 upper half): it returns
// each such character minus 0x80. This is ZXing's UTF-8 text folded that way, or
// "" when the text has no such characters.
std::string fnc4_folded(const std::string& utf8) {
  std::string out;
  bool folded = false;
  for (size_t i = 0; i < utf8.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(utf8[i]);
    if ((c == 0xC2 || c == 0xC3) && i + 1 < utf8.size()) {
      const unsigned code = ((c & 0x1Fu) << 6) | (static_cast<unsigned char>(utf8[++i]) & 0x3Fu);
      out += static_cast<char>(code - 0x80);
      folded = true;
    } else if (c >= 0x80) {
      return "";  // beyond Latin-1: not a Code 128 FNC4 text
    } else {
      out += static_cast<char>(c);
    }
  }
  return folded ? out : "";
}

// A zbar Code 128 read that equals an overlapping ZXing read with FNC4 folded
// supports that ZXing read (the difference is zbar's known defect, not a misread).
std::vector<Observation> reconcile_fnc4(std::vector<Observation> obs) {
  for (const Observation& z : obs) {
    if (z.decoder != Decoder::kZxing || z.read.symbology != "Code128") continue;
    const std::string folded = fnc4_folded(z.read.text);
    if (folded.empty()) continue;
    for (Observation& o : obs)
      if (o.decoder == Decoder::kZbar && o.read.symbology == "Code128" && o.read.text == folded &&
          outlines_overlap(o.corners, z.corners))
        o.read.text = o.read.main_text = z.read.text;
  }
  return obs;
}

enum class Loser { kFirst, kSecond, kBoth };

// The length (longest side of the bounding box) of a reading's outlines and its centre.
struct Span {
  Box box;
  float length;
};
Span span_of(const Judged& j, const std::vector<Observation>& obs) {
  Box b{1e30f, 1e30f, -1e30f, -1e30f};
  for (int i : j.observations)
    for (const Point& p : obs[i].corners)
      b.u0 = std::min(b.u0, p.u), b.u1 = std::max(b.u1, p.u), b.v0 = std::min(b.v0, p.v), b.v1 = std::max(b.v1, p.v);
  return {b, std::max(b.u1 - b.u0, b.v1 - b.v0)};
}

// `a` lies inside `b` and is clearly shorter: a part of b's symbol.
bool nested_in(const Span& a, const Span& b) {
  const float cu = 0.5f * (a.box.u0 + a.box.u1), cv = 0.5f * (a.box.v0 + a.box.v1);
  return a.length < 0.8f * b.length && cu >= b.box.u0 && cu <= b.box.u1 && cv >= b.box.v0 && cv <= b.box.v1;
}

// Which of two overlapping, different readings is marked CONFLICT.
Loser resolve(const Judged& a, const Judged& b) {
  // A plain ITF read inside a longer checked one is a short scan of it (ITF has
  // no length field), not a second opinion.
  if (!a.read.has_check && b.read.has_check && b.read.text.find(a.read.text) != std::string::npos) return Loser::kFirst;
  if (!b.read.has_check && a.read.has_check && a.read.text.find(b.read.text) != std::string::npos) return Loser::kSecond;
  // Of two plain ITF reads one inside the other, the shorter is the short scan.
  if (!a.read.has_check && !b.read.has_check && a.read.text.size() != b.read.text.size()) {
    const Judged& shorter = a.read.text.size() < b.read.text.size() ? a : b;
    const Judged& longer = &shorter == &a ? b : a;
    if (longer.read.text.find(shorter.read.text) != std::string::npos) return &shorter == &a ? Loser::kFirst : Loser::kSecond;
  }
  // A lone read against one that both decoders made in several views is
  // outvoted: it is reported as a conflict and does not veto the other.
  auto strong = [](const Judged& j) { return j.views >= kOutvoteMin && j.decoders >= 2; };
  // Without a check digit a single read carries no evidence of its own.
  if (!b.read.has_check && b.views == 1 && a.views >= 2) return Loser::kSecond;
  if (!a.read.has_check && a.views == 1 && b.views >= 2) return Loser::kFirst;
  // Both decoders agreeing beats one decoder repeating itself: a decoder's
  // misread of a label tends to recur in every view of it.
  auto outvotes = [&](const Judged& x, const Judged& y) {
    return strong(x) && (y.views == 1 || (y.decoders == 1 && y.views < x.views));
  };
  if (outvotes(a, b)) return Loser::kSecond;
  if (outvotes(b, a)) return Loser::kFirst;
  return Loser::kBoth;
}

}  // namespace

bool is_weak_symbology(const std::string& s) {
  return s == "UPC-E" || s == "EAN-8" || s == "ITF" || s == "ITF-14" || s == "DataBarLimited";
}

bool outlines_overlap(const std::array<Point, 4>& a, const std::array<Point, 4>& b) {
  const Box x = padded_box(a), y = padded_box(b);
  return x.u0 <= y.u1 && y.u0 <= x.u1 && x.v0 <= y.v1 && y.v0 <= x.v1;
}

std::vector<Judged> judge(const std::vector<Observation>& observations, const std::set<std::string>& catalogue,
                          OneDecoder one_decoder, const std::set<size_t>& itf_lengths) {
  const std::vector<Observation> obs = reconcile_fnc4(observations);
  std::vector<Judged> out;
  std::map<std::string, size_t> group_of;  // main text -> index in out
  std::map<std::string, size_t> bad_of;
  for (size_t i = 0; i < obs.size(); ++i) {
    const NormalisedRead& r = obs[i].read;
    auto& index = r.check_ok ? group_of : bad_of;
    auto [it, fresh] = index.try_emplace(r.main_text, out.size());
    if (fresh) {
      Judged j;
      j.read = r;
      j.read.addon.clear();
      j.read.text = r.main_text;
      j.verdict = r.check_ok ? CHECKOUT_READ_UNCONFIRMED : CHECKOUT_READ_BAD_CHECK;
      out.push_back(std::move(j));
    }
    out[it->second].observations.push_back(static_cast<int>(i));
  }
  for (Judged& j : out) {
    if (j.verdict == CHECKOUT_READ_BAD_CHECK) continue;
    std::set<std::pair<int, int>> sources;
    std::set<int> decoders;
    std::map<std::string, std::set<std::pair<int, int>>> addon_sources;
    bool all_deconvolved = true;
    for (int i : j.observations) {
      j.partial = j.partial || obs[i].partial;
      all_deconvolved = all_deconvolved && obs[i].deconvolved;
      const auto src = std::make_pair(static_cast<int>(obs[i].decoder), obs[i].view);
      sources.insert(src);
      decoders.insert(src.first);
      if (!obs[i].read.addon.empty()) addon_sources[obs[i].read.addon].insert(src);
    }
    j.views = static_cast<int>(sources.size());
    j.decoders = static_cast<int>(decoders.size());
    j.confirmations = j.decoders;
    for (const auto& [addon, srcs] : addon_sources)
      if (srcs.size() >= 2 && j.read.addon.empty()) attach_addon(j.read, addon);
    j.in_catalogue = !j.read.gtin14.empty() && catalogue.count(j.read.gtin14) > 0;
    // zbar 0.23 drops Code 128's FNC4 without a trace, so its plain Code 128
    // text can be another string than the symbol's, however often it repeats
    // (code128-1/6.png scaled 1.5x: "ssss1234ssabszz" in two zbar views, ZXing
    // silent). Such text counts only with ZXing among the sources. GS1-128
    // cannot carry FNC4 characters.
    const bool zbar_only_code128 =
        j.read.symbology == "Code128" && decoders.count(static_cast<int>(Decoder::kZxing)) == 0;
    // Both decoders are two pieces of evidence; one decoder in several views
    // is one (it filters noise, not a decoder's systematic misread), enough
    // only for a strong symbology with a check. Weak ones need both.
    // DataBar Limited has one decoder, ours: its repeats are all it can get in
    // a frame (one piece); the runner then needs a second frame for it.
    // UPC-E and EAN-8 (what parts of longer symbols decode as) and plain ITF
    // (no check digit) need both decoders; ITF-14 (check digit, fixed length)
    // and DataBar Limited (one decoder exists) take one decoder's repeats as
    // one piece, and the runner then wants a second frame for them.
    const std::string& sym = j.read.symbology;
    // Deconvolution rings at sharp steps: next to an occluder's edge it draws
    // the thin bar an end guard needs. One decoder's reading of such pixels
    // is not a piece of evidence on its own.
    const bool needs_both = sym == "UPC-E" || sym == "EAN-8" || !j.read.has_check || all_deconvolved;
    // A plain ITF of a length not in use is what a short scan of a cut or
    // covered one decodes as, and nothing in its pixels tells it apart.
    const bool one_decoder_may =
        one_decoder == OneDecoder::kAny ||
        (one_decoder == OneDecoder::kZxingOnly && decoders.count(static_cast<int>(Decoder::kZxing)) > 0);
    const bool unlisted_itf = sym == "ITF" && itf_lengths.count(j.read.main_text.size()) == 0;
    const bool confirmed = !zbar_only_code128 && !unlisted_itf &&
                           (j.decoders >= 2 || (one_decoder_may && !needs_both && j.views >= 2));
    j.verdict = j.partial ? CHECKOUT_READ_CONFLICT : confirmed ? CHECKOUT_READ_ACCEPTED : CHECKOUT_READ_UNCONFIRMED;
  }
  // Different valid readings of overlapping outlines: one label read two ways.
  std::vector<bool> conflict(out.size(), false);
  for (size_t a = 0; a < out.size(); ++a)
    for (size_t b = a + 1; b < out.size(); ++b) {
      if (out[a].verdict == CHECKOUT_READ_BAD_CHECK || out[b].verdict == CHECKOUT_READ_BAD_CHECK) continue;
      bool overlap = false;
      for (int i : out[a].observations)
        for (int k : out[b].observations) overlap = overlap || outlines_overlap(obs[i].corners, obs[k].corners);
      if (!overlap) continue;
      // A partial reading is rejected on its own; it still vetoes an
      // overlapping reading that only one decoder made (should the test have
      // been wrong, a misread beside a right read must not win by it).
      if (out[a].partial || out[b].partial) {
        const Judged& other = out[a].partial ? out[b] : out[a];
        if (!other.partial && other.decoders < 2) conflict[out[a].partial ? b : a] = true;
        continue;
      }
      // A reading inside a longer one's region is a part of that symbol read
      // as another; the longer one survives it only with both decoders.
      const Span sa = span_of(out[a], obs), sb = span_of(out[b], obs);
      // Only across symbologies or lengths: two readings of one kind are a
      // disagreement (resolve), not a part inside a whole.
      const bool other_kind = out[a].read.symbology != out[b].read.symbology ||
                              out[a].read.main_text.size() != out[b].read.main_text.size();
      const bool a_in_b = other_kind && nested_in(sa, sb), b_in_a = other_kind && !a_in_b && nested_in(sb, sa);
      if (a_in_b || b_in_a) {
        Judged& inner = a_in_b ? out[a] : out[b];
        const Judged& outer = a_in_b ? out[b] : out[a];
        inner.nested = true;
        conflict[a_in_b ? a : b] = true;
        if (outer.decoders < 2) conflict[a_in_b ? b : a] = true;
        continue;
      }
      switch (resolve(out[a], out[b])) {
        case Loser::kFirst: conflict[a] = true; break;
        case Loser::kSecond: conflict[b] = true; break;
        case Loser::kBoth: conflict[a] = conflict[b] = true; break;
      }
    }
  for (size_t a = 0; a < out.size(); ++a)
    if (conflict[a]) out[a].verdict = CHECKOUT_READ_CONFLICT;
  return out;
}

}  // namespace checkout::barcode_retail
