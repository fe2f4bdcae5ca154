// The steps every integration test takes against a running checkoutd: start a
// checkout, wait for a state, look at a lane. One copy, so that a change of the
// API is followed in one place.
#ifndef CHECKOUT_TESTS_INTEGRATION_API_STEPS_H_
#define CHECKOUT_TESTS_INTEGRATION_API_STEPS_H_

#include <chrono>
#include <initializer_list>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "integration/checkoutd_process.h"
#include "server/http/test_client.h"

namespace checkout::integration {

/// A scene item for the scripted fake driver.
inline nlohmann::json item(const std::string& gtin,
                           nlohmann::json extra = nlohmann::json::object()) {
  extra["gtin"] = gtin;
  return extra;
}

/// POST /v1/checkouts with `body` under Idempotency-Key `key`.
inline http::testing::Reply start(http::testing::Client& c, const nlohmann::json& body,
                                  const std::string& key, const std::string& token = kPosToken) {
  return c.request(boost::beast::http::verb::post, "/v1/checkouts", token, body.dump(),
                   {{"Idempotency-Key", key}});
}

/// Polls the checkout until its state is one of `states`, for at most `limit`;
/// returns the last resource seen either way (the caller asserts the state).
inline nlohmann::json wait_state(http::testing::Client& c, const std::string& id,
                                 std::initializer_list<const char*> states,
                                 std::chrono::milliseconds limit = std::chrono::seconds(60)) {
  nlohmann::json co;
  const auto end = std::chrono::steady_clock::now() + limit;
  do {
    co = c.get("/v1/checkouts/" + id, kReadToken).json();
    for (const char* s : states)
      if (co["state"] == s) return co;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (std::chrono::steady_clock::now() < end);
  return co;
}

/// The lane's entry of GET /v1/lanes, or null.
inline nlohmann::json lane(http::testing::Client& c, const std::string& name) {
  const nlohmann::json lanes = c.get("/v1/lanes", kReadToken).json();
  for (const auto& l : lanes["lanes"])
    if (l["name"] == name) return l;
  return nullptr;
}

}  // namespace checkout::integration

#endif  // CHECKOUT_TESTS_INTEGRATION_API_STEPS_H_
