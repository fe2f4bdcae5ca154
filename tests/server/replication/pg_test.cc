// libpq errors: a refused connection is a lost link, and never shows the string.
#include "replication/pg.h"

#include <gtest/gtest.h>

namespace checkout::replication {
namespace {

TEST(Pg, AFailedConnectNamesTheReasonButNotTheConnectionString) {
  try {
    PgConnection c(
        "host=127.0.0.1 port=1 user=u password=s3cret-value dbname=chain connect_timeout=2",
        "test");
    FAIL() << "connected to port 1";
  } catch (const PgError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cannot connect to the central database"), std::string::npos) << what;
    EXPECT_EQ(what.find("s3cret-value"), std::string::npos) << what;
    EXPECT_TRUE(e.sqlstate().empty());
    EXPECT_FALSE(e.refused());
  }
}

TEST(Pg, ServerRefusalsAreToldApartFromLostLinks) {
  const PgError unique_violation("x", "23505"), link_failure("x", "08006"),
      admin_shutdown("x", "57P01"), no_answer("x", "");
  EXPECT_TRUE(unique_violation.refused());
  EXPECT_FALSE(link_failure.refused());
  EXPECT_FALSE(admin_shutdown.refused());
  EXPECT_FALSE(no_answer.refused());
}

}  // namespace
}  // namespace checkout::replication
