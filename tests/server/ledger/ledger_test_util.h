// A fresh ledger file per test, removed afterwards.
#ifndef CHECKOUT_TESTS_SERVER_LEDGER_LEDGER_TEST_UTIL_H_
#define CHECKOUT_TESTS_SERVER_LEDGER_LEDGER_TEST_UTIL_H_

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

#include "ledger/ledger.h"

namespace checkout::ledger::testing {

/// An EAN-13 line item of `gtin` (14 digits), priced or not.
inline LineItemInput item(const std::string& gtin, std::optional<int64_t> price) {
  LineItemInput li;
  li.gtin14 = gtin;
  li.symbology = "EAN-13";
  li.raw_text = gtin.substr(1);
  li.price_cents = price;
  return li;
}

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> n{0};
    path_ = std::filesystem::temp_directory_path() /
            ("checkout_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace checkout::ledger::testing

#endif  // CHECKOUT_TESTS_SERVER_LEDGER_LEDGER_TEST_UTIL_H_
