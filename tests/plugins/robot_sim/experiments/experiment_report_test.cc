#include "experiment_report.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace checkout::robot_sim {
namespace {

namespace fs = std::filesystem;

std::string printed(const FailureIndex& index) {
  std::FILE* f = std::tmpfile();
  index.print(f, 2);
  std::rewind(f);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  std::fclose(f);
  return out;
}

TEST(FailureIndex, SaysPerClassHowOftenAndInWhichTrials) {
  const fs::path dir = fs::temp_directory_path() / "experiment_report_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "co_1");
  fs::create_directories(dir / "co_3");
  FailureIndex index;
  index.add("cluttered #0", {"barcode_not_found", "barcode_not_found", "slipped"}, "completed",
            true, (dir / "co_1").string());
  index.add("cluttered #1", {}, "completed", true, "");
  index.add("cluttered #2", {"barcode_not_found"}, "needs_attention (barcode_not_found)", false,
            (dir / "co_3").string());
  index.add("cluttered #3", {"barcode_not_found"}, "completed", true, "");
  const std::string out = printed(index);
  // Three failures in three trials; only the first two trial ids, then "...".
  EXPECT_NE(
      out.find("barcode_not_found          4  in   3 trials: cluttered #0, cluttered #2, ..."),
      std::string::npos)
      << out;
  EXPECT_NE(out.find("slipped                    1  in   1 trials: cluttered #0\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("needs_attention (barcode_not_found)"), std::string::npos) << out;
  index.write_links(dir.string());
  EXPECT_TRUE(fs::is_symlink(dir / "failures" / "barcode_not_found" / "cluttered-2"));
  EXPECT_TRUE(fs::exists(dir / "failures" / "barcode_not_found" / "cluttered-2"));
  EXPECT_TRUE(
      fs::is_symlink(dir / "failures" / "ended-needs_attention-barcode_not_found" / "cluttered-2"));
  EXPECT_FALSE(fs::exists(dir / "failures" / "slipped" / "cluttered-1"));
  std::ifstream tsv(dir / "failures" / "index.tsv");
  std::stringstream all;
  all << tsv.rdbuf();
  EXPECT_NE(all.str().find(
                "cluttered #2\tno\tneeds_attention (barcode_not_found)\tbarcode_not_foundx1\t"),
            std::string::npos)
      << all.str();
}

}  // namespace
}  // namespace checkout::robot_sim
