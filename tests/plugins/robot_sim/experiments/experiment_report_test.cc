#include "experiment_report.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace checkout::robot_sim {
namespace {

namespace fs = std::filesystem;

template <class Index>
std::string printed(const Index& index) {
  std::FILE* f = std::tmpfile();
  index.print(f, 2);
  std::rewind(f);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f)) out += buf;
  std::fclose(f);
  return out;
}

TEST(LabelScanIndex, SortsUnreadScansByWhatTheCameraCouldSee) {
  LabelScanIndex index;
  auto scan = [](const char* item, double row, double px, const char* ended) {
    return nlohmann::json{{"item", item},
                          {"labelled", true},
                          {"best_row", row},
                          {"px_per_module", px},
                          {"ended", ended}};
  };
  index.add("single #0", scan("soap_bar", 1.0, 2.5, "place_back"));
  index.add("single #0", scan("soap_bar", 1.0, 2.2, "drop_in_bag"));
  index.add("single #1", scan("tums", 0.4, 0.0, "place_back"));
  nlohmann::json palm = scan("tums", 0.0, 0.0, "place_back");
  palm["hidden_by"] = "palm";
  index.add("single #2", palm);
  index.add("single #3", palm);
  index.add("single #4", scan("glue", 0.0, 0.0, "slipped"));
  index.add("single #5", {{"item", "plain"}, {"labelled", false}, {"ended", "place_back"}});
  EXPECT_EQ(LabelScanIndex::sight(scan("x", 1.0, 2, "")), "whole");
  EXPECT_EQ(LabelScanIndex::sight(scan("x", 0.95, 2, "")), "part");
  const std::string out = printed(index);
  EXPECT_NE(out.find("in its best view (simulator truth): 5\n"), std::string::npos) << out;
  EXPECT_NE(out.find("(the reader missed)      1, median 2.5 px/module: soap_bar 1; single #0\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("2 (hidden by palm 2): tums 2; single #2, single #3\n"), std::string::npos)
      << out;
  EXPECT_NE(out.find("no label on the item"), std::string::npos) << out;
  EXPECT_NE(out.find("(scans bagged: 1, the label whole in view in 1 of them)"), std::string::npos)
      << out;
  EXPECT_EQ(out.find("glue"), std::string::npos) << "a slip is no unread scan\n" << out;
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
