#include "scoring.h"

#include <cstdio>

#include "gtin.h"

namespace checkout::barcode_retail {

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kCorrect: return "correct";
    case Outcome::kWrong: return "WRONG";
    case Outcome::kAddonMissing: return "addon-missing";
    case Outcome::kMissed: return "missed";
  }
  return "?";
}

Outcome score_image(const std::string& expected, const std::vector<std::string>& accepted) {
  bool hit = false, partial = false, wrong = false;
  const bool ean = all_digits(expected) && (expected.size() == 13 || expected.size() == 8);
  for (const std::string& a : accepted) {
    // A real add-on beside an EAN/UPC whose expected file lists the main number only.
    const bool extra_addon = ean && (a.size() == expected.size() + 2 || a.size() == expected.size() + 5) &&
                             a.compare(0, expected.size(), expected) == 0;
    if (a == expected || extra_addon) hit = true;
    else if ((a.size() == 13 || a.size() == 8) && expected.size() > a.size() &&
             (expected.size() - a.size() == 2 || expected.size() - a.size() == 5) &&
             expected.compare(0, a.size(), a) == 0)
      partial = true;
    else
      wrong = true;
  }
  if (wrong) return Outcome::kWrong;
  if (hit) return Outcome::kCorrect;
  return partial ? Outcome::kAddonMissing : Outcome::kMissed;
}

void Tally::add(Outcome o) {
  ++images;
  switch (o) {
    case Outcome::kCorrect: ++correct; break;
    case Outcome::kWrong: ++wrong; break;
    case Outcome::kAddonMissing: ++addon_missing; break;
    case Outcome::kMissed: ++missed; break;
  }
}

Tally& Tally::operator+=(const Tally& t) {
  images += t.images, correct += t.correct, wrong += t.wrong, addon_missing += t.addon_missing;
  missed += t.missed, crashes_contained += t.crashes_contained, timeouts += t.timeouts;
  conflicts += t.conflicts, errors += t.errors, total_ms += t.total_ms;
  return *this;
}

std::string format_tallies(const std::map<std::string, Tally>& sets) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %6s %7s %5s %6s %6s %8s %8s %6s %9s\n", "set", "images", "correct", "wrong",
                "addon-", "missed", "conflict", "crashes", "errors", "ms/image");
  out += line;
  Tally total;
  auto row = [&](const std::string& name, const Tally& t) {
    std::snprintf(line, sizeof line, "%-22s %6d %7d %5d %6d %6d %8d %8d %6d %9.1f\n", name.c_str(), t.images, t.correct,
                  t.wrong, t.addon_missing, t.missed, t.conflicts, t.crashes_contained, t.errors,
                  t.images ? t.total_ms / t.images : 0.0);
    out += line;
  };
  for (const auto& [name, t] : sets) {
    row(name, t);
    total += t;
  }
  row("TOTAL", total);
  return out;
}

}  // namespace checkout::barcode_retail
