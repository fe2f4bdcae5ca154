// The reader's JSON settings: every key checked, an unknown one named.
#include <nlohmann/json.hpp>

#include <stdexcept>

#include "gtin.h"
#include "reader.h"

namespace checkout::barcode_retail {

ReaderConfig parse_config(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.empty() ? "{}" : text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("barcode_retail config: not JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument("barcode_retail config: must be a JSON object");
  ReaderConfig c;
  for (const auto& [key, value] : j.items()) {
    if (key == "mode") {
      if (!value.is_string() || (value != "fast" && value != "sweep"))
        throw std::invalid_argument(
            "barcode_retail config: \"mode\" must be \"fast\" or \"sweep\"");
      c.mode = value == "fast" ? Mode::kFast : Mode::kSweep;
    } else if (key == "threads") {
      if (!value.is_number_integer() || value.get<int>() < 1 || value.get<int>() > 16)
        throw std::invalid_argument("barcode_retail config: \"threads\" must be an integer 1..16");
      c.threads = value.get<int>();
    } else if (key == "timeout_ms") {
      if (!value.is_number_integer() || value.get<int>() < 100)
        throw std::invalid_argument(
            "barcode_retail config: \"timeout_ms\" must be an integer >= 100");
      c.timeout_ms = value.get<int>();
    } else if (key == "worker_path") {
      if (!value.is_string())
        throw std::invalid_argument("barcode_retail config: \"worker_path\" must be a string");
      c.worker_path = value.get<std::string>();
    } else if (key == "catalogue") {
      if (!value.is_array())
        throw std::invalid_argument(
            "barcode_retail config: \"catalogue\" must be an array of GTINs");
      for (const auto& g : value) {
        const auto g14 = g.is_string() ? to_gtin14(g.get<std::string>()) : std::nullopt;
        if (!g14)
          throw std::invalid_argument("barcode_retail config: catalogue entry " + g.dump() +
                                      " is not a valid GTIN");
        c.catalogue.insert(*g14);
      }
    } else if (key == "itf_lengths") {
      if (!value.is_array())
        throw std::invalid_argument(
            "barcode_retail config: \"itf_lengths\" must be an array of even digit counts");
      c.itf_lengths.clear();
      for (const auto& n : value) {
        if (!n.is_number_integer() || n.get<int>() < 2 || n.get<int>() > 30 ||
            n.get<int>() % 2 != 0)
          throw std::invalid_argument("barcode_retail config: itf_lengths entry " + n.dump() +
                                      " is not an even digit count 2..30");
        c.itf_lengths.insert(static_cast<size_t>(n.get<int>()));
      }
    } else if (key == "enhance_min_bar_edges") {
      if (!value.is_number_integer() || value.get<int>() < 0 || value.get<int>() > 200)
        throw std::invalid_argument(
            "barcode_retail config: \"enhance_min_bar_edges\" must be an integer 0..200");
      c.enhance_min_bar_edges = value.get<int>();
    } else if (key == "zbar_rows") {
      if (!value.is_string() || (value != "photo" && value != "every"))
        throw std::invalid_argument(
            "barcode_retail config: \"zbar_rows\" must be \"photo\" or \"every\"");
      c.zbar_rows = value == "photo" ? ZbarRows::kPhoto : ZbarRows::kEvery;
    } else {
      throw std::invalid_argument("barcode_retail config: unknown key \"" + key + "\"");
    }
  }
  return c;
}

}  // namespace checkout::barcode_retail
