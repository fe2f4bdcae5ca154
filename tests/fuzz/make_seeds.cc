// Writes the seed corpora of every fuzz target into OUT/<target>/: requests,
// configs, frames and worker frames built with the real writers (OpenCV for
// PNG/TIFF, the worker protocol's own send functions), so seeds follow the code
// and nothing from ../shared/data is copied into the repository.
//
//   fuzz_make_seeds OUT

#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "worker_protocol.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::string request(const std::string& method, const std::string& target, const std::string& token,
                    const std::string& body = "", const std::string& extra = "") {
  std::string r = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n";
  if (!token.empty()) r += "Authorization: Bearer " + token + "\r\n";
  r += extra;
  if (!body.empty() || method == "POST") {
    r +=
        "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  return r + "\r\n" + body;
}

void http_seeds(const fs::path& dir) {
  const std::string pos = "pos-token-0123456789", op = "operator-token-0123456789",
                    rd = "read-token-0123456789";
  const std::string start = R"({"lane":"lane-1","scene":{"items":[{"gtin":"05012345678900"}]}})";
  int n = 0;
  auto add = [&](const std::string& bytes) { write(dir, "req-" + std::to_string(++n), bytes); };
  add(request("GET", "/v1/health", ""));
  add(request("GET", "/metrics", ""));
  add(request("GET", "/openapi.json", ""));
  add(request("GET", "/", ""));
  add(request("GET", "/app.js", ""));
  add(request("GET", "/v1/lanes", rd));
  add(request("GET", "/v1/plugins", rd));
  add(request("GET", "/v1/checkouts?lane=lane-1&state=completed&limit=5", rd));
  add(request("POST", "/v1/checkouts", pos, start, "Idempotency-Key: key-1\r\n") +
      request("GET", "/v1/checkouts/co-1", rd) +
      request("GET", "/v1/checkouts/co-1/events?after_seq=0", rd) +
      request("GET", "/v1/checkouts/co-1/receipt", rd) +
      request("POST", "/v1/checkouts/co-1:cancel", pos) +
      request("POST", "/v1/checkouts/co-1:resume", op));
  add(request("POST", "/v1/checkouts", pos, start, "Idempotency-Key: key-1\r\n") +
      request("POST", "/v1/checkouts", pos, R"({"lane":"lane-2"})", "Idempotency-Key: key-1\r\n"));
  add(request("GET", "/v1/checkouts/co-1/artifacts/grasp-0001.png", rd));
  add(request("GET", "/v1/ledger/items?since=2026-12-01&until=2026-12-31T00:00:00Z&limit=10", rd));
  add(request("GET", "/v1/ledger/failures?needs_person=true&checkout_id=co-1", rd));
  add(request("GET", "/v1/ledger/totals?by=day&lane=lane-1", rd));
  add(request("GET", "/v1/lanes/lane-1/stream", rd, "",
              "Connection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\n"
              "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"));
  add(request("GET", "/v1/checkouts/co-1/stream?after_seq=3", rd, "",
              "Connection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\n"
              "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"));
  add("POST /v1/checkouts HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + pos +
      "\r\nIdempotency-Key: k2\r\nTransfer-Encoding: chunked\r\n\r\n5;ext=1\r\n{\"lan\r\n"
      "0e\r\ne\":\"lane-1\"}  \r\n0\r\nX-Trailer: 1\r\n\r\n");
  add(request("DELETE", "/v1/checkouts/co-1", pos));
  add(request("GET", "/v1/checkouts/%2e%2e/x%00", rd));
  add(request("GET", "/../../etc/passwd", ""));
  add("GET /v1/health HTTP/1.0\r\n\r\n");
}

std::string nul_joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : std::string(1, '\0')) + p;
  return out;
}

void config_seeds(const fs::path& dir) {
  const json tokens =
      json::array({{{"name", "pos-1"}, {"role", "pos"}, {"secret", "it-pos-token-0123456789"}},
                   {{"name", "op"}, {"role", "operator"}, {"secret", "it-operator-token-01234"}}});
  const json full = {
      {"listen", "127.0.0.1:8080"},
      {"ledger", "/tmp/ledger.db"},
      {"artifacts_dir", "/tmp/artifacts"},
      {"plugins",
       {{"robot_driver", {{"name", "robot_sim"}, {"config", {{"grip_force_n", 40}}}}},
        {"grasp_planner", {{"name", "grasp_klingbeil"}, {"config", json::object()}}},
        {"barcode_reader", {{"name", "barcode_retail"}, {"config", json::object()}}}}},
      {"lanes", {{{"name", "lane-1"}}, {{"name", "lane-2"}}}},
      {"tokens", tokens},
      {"limits", {{"body_bytes", 16384}, {"header_bytes", 4096}}},
      {"runner", {{"max_regrasps", 1}, {"wrist_step_deg", 90}, {"flip", false}}},
      {"log_level", "info"},
  };
  write(dir, "full.json", full.dump(2));
  write(dir, "empty.json", "{}");
  write(dir, "tokens-only.json", json{{"tokens", tokens}}.dump());
  // A file, then flags over it (NUL-separated, see config_fuzz.cc).
  write(dir, "flags",
        nul_joined({full.dump(), "--lanes", "3", "--listen", "127.0.0.1:0", "--check-config"}));
  write(dir, "flags-log", nul_joined({"{}", "--log-level", "debug", "--ledger", "/tmp/x.db"}));
  std::ifstream example(fs::path(CHECKOUT_SOURCE_DIR) / "deploy/checkoutd.example.json");
  if (example)
    write(dir, "example.json", std::string((std::istreambuf_iterator<char>(example)), {}));
}

// A 16x16 organized cloud of a tilted plane 0.6 m away, as PCL writes ASCII PCD.
std::string pcd(bool rgb) {
  std::ostringstream o;
  o << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z"
    << (rgb ? " rgb" : "") << "\nSIZE 4 4 4" << (rgb ? " 4" : "") << "\nTYPE F F F"
    << (rgb ? " U" : "") << "\nCOUNT 1 1 1" << (rgb ? " 1" : "")
    << "\nWIDTH 16\nHEIGHT 16\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 256\nDATA ascii\n";
  for (int v = 0; v < 16; ++v) {
    for (int u = 0; u < 16; ++u) {
      const double z = 0.6 + 0.002 * u;
      o << (u - 7.5) / 525 * z << ' ' << (v - 7.5) / 525 * z << ' ' << z;
      if (rgb) o << ' ' << (0x804020u + u);
      o << '\n';
    }
  }
  return o.str();
}

std::string encoded(const cv::Mat& img, const std::string& ext) {
  std::vector<uchar> bytes;
  cv::imencode(ext, img, bytes);
  return {bytes.begin(), bytes.end()};
}

void frame_seeds(const fs::path& dir) {
  // Byte 0: 0 .pcd, 1 .png, 2 .tif; byte 1: 1 = intrinsics given.
  write(dir, "plane.pcd", std::string("\0\0", 2) + pcd(false));
  write(dir, "plane-k.pcd", std::string("\0\1", 2) + pcd(false));
  write(dir, "plane-rgb.pcd", std::string("\0\0", 2) + pcd(true));
  cv::Mat mm(16, 16, CV_16U);
  cv::Mat m(16, 16, CV_32F);
  for (int v = 0; v < 16; ++v) {
    for (int u = 0; u < 16; ++u) {
      mm.at<uint16_t>(v, u) = static_cast<uint16_t>(600 + 3 * u + (u == v ? 0 : v));
      m.at<float>(v, u) = (u + v) % 7 == 0 ? NAN : 0.6f + 0.001f * u;
    }
  }
  write(dir, "depth.png", std::string("\1\1", 2) + encoded(mm, ".png"));
  write(dir, "depth.tif", std::string("\2\1", 2) + encoded(m, ".tiff"));
  write(dir, "depth16.tif", std::string("\2\1", 2) + encoded(mm, ".tiff"));
  write(dir, "depth-nok.png", std::string("\1\0", 2) + encoded(mm, ".png"));
}

// What the protocol's own senders put on the wire.
template <typename Send>
std::string wire(Send send) {
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) throw std::runtime_error("socketpair failed");
  send(sv[1]);
  ::shutdown(sv[1], SHUT_WR);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::read(sv[0], buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  ::close(sv[0]);
  ::close(sv[1]);
  return out;
}

void worker_seeds(const fs::path& dir) {
  using namespace checkout::barcode_retail;
  std::vector<uint8_t> px(24 * 8);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<uint8_t>(i * 37);
  const GrayView img{px.data(), 24, 8, 24};
  write(dir, "request", "\0" + wire([&](int fd) { send_request(fd, Decoder::kZbar, true, img); }));
  write(dir, "requests", "\0" + wire([&](int fd) {
                           send_request(fd, Decoder::kZxing, false, img);
                           send_request(fd, Decoder::kZbar, true, img);
                         }));
  RawReads reads(2);
  reads[0].format = "EAN-13";
  reads[0].text = "5012345678900";
  reads[1].decoder = Decoder::kZbar;
  reads[1].format = "DataBar";
  reads[1].text = "0109501101530008";
  reads[1].gs1 = true;
  reads[1].corners = {{{1, 2}, {3, 4}, {5, 6}, {7, 8}}};
  write(dir, "reply", "\1" + wire([&](int fd) { send_reply(fd, reads); }));
  write(dir, "reply-empty", "\1" + wire([&](int fd) { send_reply(fd, {}); }));
}

void gs1_seeds(const fs::path& dir) {
  // Byte 0: format index (see gs1_fuzz.cc) + 0x40 gs1 flag + 0x80 zbar.
  const std::vector<std::pair<int, std::string>> seeds = {
      {0, "5012345678900"},
      {1, "96385074"},
      {2, "036000291452"},
      {3, "04252614"},
      {4, "0109501101530008"},
      {5 | 0x40, "(01)09501101530008(17)201231(10)AB-123"},
      {6 | 0x80,
       "0109501101530008\x1d"
       "10ABC\x1d"
       "21123"},
      {7, "15012345678907"},
      {8 | 0x80, "12345670"},
      {9, "HELLO-128"},
      {9 | 0x40, "00123456789012345675"},
      {10 | 0x80,
       "0104012345678901"
       "3103000150"},
      {11 | 0x80, "12"},
      {12 | 0x80, "52495"},
      {13, "https://example.org"},
      {0,
       "9771234567003"
       "12"},
  };
  int n = 0;
  for (const auto& [b, text] : seeds)
    write(dir, "read-" + std::to_string(++n), std::string(1, char(b)) + text);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT\n");
    return 2;
  }
  const fs::path out = argv[1];
  http_seeds(out / "http_request_fuzz");
  config_seeds(out / "config_fuzz");
  frame_seeds(out / "frame_io_fuzz");
  worker_seeds(out / "worker_protocol_fuzz");
  gs1_seeds(out / "gs1_fuzz");
  std::printf("seeds written to %s\n", out.c_str());
  return 0;
}
