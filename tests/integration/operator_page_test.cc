// The operator page in headless Chromium (DevTools protocol, driven by Node):
// a checkout started from the page shows its items, pictures and end state.

#include <cstdio>

#include <gtest/gtest.h>

#include "integration/checkoutd_process.h"

namespace checkout::integration {
namespace {

using nlohmann::json;

std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  ::pclose(p);
  return out;
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

TEST(OperatorPage, StartsACheckoutAndShowsItemsAsTheyCome) {
  const char* chromium = std::getenv("CHROMIUM") ? std::getenv("CHROMIUM") : "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << "no Chromium at " << chromium << " (deploy/install-deps.sh installs it)";
  if (run("command -v node").empty()) GTEST_SKIP() << "no node on PATH (deploy/install-deps.sh installs it)";

  TempDir dir;
  CheckoutdProcess server(dir.path, fake_config(dir.path));
  const json scene = {{"delay_ms", 40},
                      {"items",
                       {{{"gtin", "05012345678900"}},
                        {{"gtin", "04006381333931"}, {"lifts", {"slipped"}}},
                        {{"gtin", "08712345678906"}, {"readable_after_regrasps", 1}},
                        {{"gtin", "05012345678900"}}}}};
  const fs::path shot = fs::path(CHECKOUT_BINARY_DIR) / "tests" / "integration" / "operator_page.png";
  fs::create_directories(shot.parent_path());
  fs::remove(shot);
  const std::string url = "http://127.0.0.1:" + std::to_string(server.endpoint.port()) + "/";
  const std::string out = run("node --experimental-websocket --no-warnings " +
                              quote(std::string(CHECKOUT_SOURCE_DIR) + "/tests/integration/operator_page_browser.mjs") +
                              " " + quote(url) + " " + quote(kOperatorToken) + " " + quote(scene.dump()) + " " +
                              quote(shot.string()) + " 2>&1");
  const std::size_t brace = out.rfind("{\"ok\"");
  ASSERT_NE(brace, std::string::npos) << out;
  const json seen = json::parse(out.substr(brace));
  ASSERT_TRUE(seen["ok"].get<bool>()) << seen.dump(2) << "\nserver log:\n" << server.log_text();
  EXPECT_EQ(seen["items"].size(), 4u) << seen.dump(2);
  EXPECT_EQ(seen["state"], "completed");
  EXPECT_EQ(seen["total"], "10.12 EUR");  // 3.49 + 0.99 + 2.15 + 3.49
  EXPECT_EQ(seen["stream"], "live");
  EXPECT_GE(seen["ledger_rows"], 1);
  EXPECT_NE(seen["items"][0].get<std::string>().find("Tea 80 bags"), std::string::npos);
  ASSERT_TRUE(fs::exists(shot));
  EXPECT_GT(fs::file_size(shot), 10000u);
  std::printf("screenshot: %s\n%s\n", shot.c_str(), seen.dump(1).c_str());
}

}  // namespace
}  // namespace checkout::integration
