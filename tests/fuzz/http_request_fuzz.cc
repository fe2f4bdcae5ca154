// libFuzzer target: bytes off a connection -> Beast's request parser with the
// session's limits -> the real router, authenticator and API handlers over the
// in-memory FakeApiBackend, one request after another as a pipelining client
// would send them. The server context (and its backend) is renewed every
// kInputsPerContext inputs: often enough that state (checkouts, metrics) stays
// small, rarely enough that building it (a thread pool, the routes) does not
// dominate. A crash that needs earlier inputs shows as one that does not
// reproduce alone; replay the corpus in order then.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string_view>

#include <boost/asio/buffer.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "http/server_context.h"
#include "server/http/fake_api_backend.h"

namespace {

using namespace checkout::http;
namespace beast = boost::beast;

ServerConfig fuzz_config() {
  ServerConfig cfg;
  cfg.tokens = {{"pos-1", "pos-token-0123456789", Role::pos},
                {"operator-1", "operator-token-0123456789", Role::operator_role},
                {"reader-1", "read-token-0123456789", Role::read_only}};
  cfg.web_root = std::string(CHECKOUT_SOURCE_DIR) + "/web";
  cfg.handler_threads = 1;
  cfg.log = [](LogLevel, const std::string&) {};
  return cfg;
}

// Parses one request from the front of `rest`; nullopt when the bytes end or
// the parser refuses them (the session answers 4xx and closes there).
std::optional<Request> next_request(std::string_view& rest, const Limits& limits) {
  beast_http::request_parser<beast_http::string_body> parser;
  parser.body_limit(limits.body_bytes);
  parser.header_limit(limits.header_bytes);
  parser.eager(true);
  beast::error_code ec;
  while (!parser.is_done()) {
    if (rest.empty()) {
      parser.put_eof(ec);
      if (ec || !parser.is_done()) return std::nullopt;
      break;
    }
    const std::size_t n = parser.put(boost::asio::buffer(rest.data(), rest.size()), ec);
    rest.remove_prefix(n);
    if (ec == beast_http::error::need_more) {
      if (rest.empty() || n == 0) {
        // Nothing more will arrive: the peer closed mid-message.
        parser.put_eof(ec);
        if (ec || !parser.is_done()) return std::nullopt;
      }
      ec = {};
      continue;
    }
    if (ec) return std::nullopt;
  }
  return parser.release();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr int kInputsPerContext = 256;
  static boost::asio::io_context ioc;  // never run: handlers are called directly
  static std::shared_ptr<ServerContext> ctx;
  static int inputs = 0;
  if (!ctx || ++inputs % kInputsPerContext == 0) {
    ctx.reset();
    ctx = std::make_shared<ServerContext>(ioc, fuzz_config(),
                                          std::make_shared<testing::FakeApiBackend>());
  }
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  for (int i = 0; i < 16; ++i) {
    std::optional<Request> req = next_request(rest, ctx->config.limits);
    if (!req) break;
    if (beast::websocket::is_upgrade(*req)) {
      const UpgradeDecision d = ctx->decide_upgrade(*req);
      if (d.refusal) {
        Response res = *d.refusal;
        ctx->finish(res, *req);
      }
      continue;
    }
    Response res = ctx->handle(*req);
    ctx->finish(res, *req);
    std::ostringstream wire;
    wire << res;  // the serializer must accept whatever a handler built
    if (!res.keep_alive()) break;
  }
  return 0;
}
