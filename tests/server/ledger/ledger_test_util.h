// A fresh ledger file per test, removed afterwards.
#ifndef CHECKOUT_TESTS_SERVER_LEDGER_LEDGER_TEST_UTIL_H_
#define CHECKOUT_TESTS_SERVER_LEDGER_LEDGER_TEST_UTIL_H_

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>

namespace checkout::ledger::testing {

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
