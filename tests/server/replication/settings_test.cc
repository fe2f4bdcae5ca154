#include "replication/settings.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

namespace checkout::replication {
namespace {

using nlohmann::json;

std::string error_of(const json& j) {
  try {
    parse_settings(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Settings, ReadsEveryFieldAndDescribesWithoutTheSecret) {
  const Settings s = parse_settings({{"store_id", "store-0042"},
                                     {"connection_file", "/etc/checkoutd/central"},
                                     {"batch_size", 250},
                                     {"poll_ms", 100},
                                     {"retry_min_ms", 250},
                                     {"retry_max_ms", 5000},
                                     {"lag_alert_events", 99},
                                     {"lag_alert_seconds", 60}});
  EXPECT_EQ(s.store_id, "store-0042");
  EXPECT_EQ(s.batch_size, 250);
  EXPECT_EQ(s.retry_max.count(), 5000);
  EXPECT_EQ(s.lag_alert_age.count(), 60);
  EXPECT_EQ(describe(s)["connection"], "from file /etc/checkoutd/central");
}

TEST(Settings, NamesTheFieldThatIsWrong) {
  EXPECT_NE(error_of(json::object()).find("store_id: missing"), std::string::npos);
  EXPECT_NE(error_of({{"store_id", "Store 1"}}).find("store_id"), std::string::npos);
  EXPECT_NE(error_of({{"store_id", "s"}, {"batch_size", 0}}).find("batch_size: must be between"),
            std::string::npos);
  EXPECT_NE(error_of({{"store_id", "s"}, {"batchsize", 5}}).find("batchsize: unknown field"),
            std::string::npos);
  EXPECT_NE(error_of({{"store_id", "s"}, {"retry_min_ms", 500}, {"retry_max_ms", 100}})
                .find("retry_max_ms"),
            std::string::npos);
  EXPECT_NE(error_of({{"store_id", "s"}, {"connection_file", "f"}, {"connection_env", "E"}})
                .find("not both"),
            std::string::npos);
}

TEST(Settings, ResolvesTheConnectionStringFromAFileOrTheEnvironment) {
  Settings s = parse_settings({{"store_id", "s"}, {"connection_env", "CHECKOUT_TEST_CENTRAL_DB"}});
  ::unsetenv("CHECKOUT_TEST_CENTRAL_DB");
  try {
    resolve_conninfo(s);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CHECKOUT_TEST_CENTRAL_DB is not set"), std::string::npos);
  }
  ::setenv("CHECKOUT_TEST_CENTRAL_DB", "host=db.example password=hunter2", 1);
  EXPECT_EQ(resolve_conninfo(s), "host=db.example password=hunter2");
  const auto file = std::filesystem::temp_directory_path() / "checkout-settings-test-conn";
  std::ofstream(file) << "postgresql://u:secret@db/chain\n";
  s.connection_file = file;
  EXPECT_EQ(resolve_conninfo(s), "postgresql://u:secret@db/chain");
  std::filesystem::remove(file);
  try {
    resolve_conninfo(s);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos);
  }
}

}  // namespace
}  // namespace checkout::replication
