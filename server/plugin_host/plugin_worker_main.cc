// checkout-plugin-worker LIBRARY KIND PARENT_PID: runs one plugin instance for
// checkoutd in its own process, so that a segfault, an abort or an endless loop
// in the plugin ends or stalls this process only. Serves one request at a time
// on fd 3 (SOCK_SEQPACKET, worker_protocol.h); frames and images lie in the
// shared arena on fd 4. Dies with the thread that started it (PR_SET_PDEATHSIG).
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "plugin_host/plugin_host.h"
#include "plugin_host/worker_protocol.h"

namespace {

using namespace checkout::host;
using wire::Op;
using wire::Outcome;

struct Arena {
  char* base = nullptr;
  size_t size = 0;
  bool inside(uint64_t offset, uint64_t n) const { return offset <= size && n <= size - offset; }
};

class Worker {
 public:
  Worker(std::shared_ptr<PluginLibrary> lib, Arena arena)
      : lib_(std::move(lib)), d_(lib_->descriptor()), arena_(arena) {}
  ~Worker() {
    if (self_ != nullptr) d_.destroy(self_);
  }

  // One request in, one reply out.
  std::vector<char> serve(const std::vector<char>& request) {
    wire::Reader in(request.data(), request.size());
    const auto h = in.header();
    if (!h || h->magic != wire::kRequestMagic) return {};
    op_ = static_cast<Op>(h->op);
    seq_ = h->seq;
    if (op_ == Op::create) return create(in);
    if (self_ == nullptr) return fail("no instance: create was not called or failed");
    switch (op_) {
      case Op::plan:
        return plan(in);
      case Op::read:
        return read(in);
      default:
        return drive(in);
    }
  }

 private:
  std::vector<char> create(wire::Reader& in) {
    std::string config;
    if (!in.str(config)) return fail("create: bad request");
    char error[512] = {0};
    self_ = d_.create(config.c_str(), error, sizeof error);
    if (self_ == nullptr)
      return fail(std::string("create failed: ") + (error[0] ? error : "no reason given"));
    const bool signals = d_.kind == CHECKOUT_KIND_ROBOT_DRIVER && d_.abi_minor >= 1 &&
                         d_.robot_driver->gripper_signals != nullptr;
    const bool push = d_.kind == CHECKOUT_KIND_ROBOT_DRIVER && d_.abi_minor >= 2 &&
                      d_.robot_driver->push != nullptr;
    const bool grip = d_.kind == CHECKOUT_KIND_ROBOT_DRIVER && d_.abi_minor >= 4 &&
                      d_.robot_driver->set_grip_force != nullptr;
    wire::Writer w = reply(Outcome::ok, CHECKOUT_OK);
    w.str(d_.name)
        .str(d_.version)
        .pod(static_cast<uint32_t>(d_.abi_minor))
        .pod(static_cast<uint32_t>(signals))
        .pod(static_cast<uint32_t>(push))
        .pod(static_cast<uint32_t>(grip));
    return w.buffer();
  }

  wire::Writer reply(Outcome o, int32_t status) {
    wire::Writer w(wire::kReplyMagic, op_, seq_, o, status);
    const char* e = status == CHECKOUT_OK || self_ == nullptr ? "" : d_.last_error(self_);
    const char* r = self_ == nullptr ? "{}" : d_.last_report(self_);
    w.str(e ? e : "").str(r ? r : "{}");
    return w;
  }

  std::vector<char> fail(const std::string& why, Outcome o = Outcome::plugin_status) {
    wire::Writer w(wire::kReplyMagic, op_, seq_, o, CHECKOUT_ERR_INTERNAL);
    w.str(why).str("{}");
    return w.buffer();
  }

  // A result that cannot be passed on: the host kills this worker.
  std::vector<char> garbage(const std::string& why) { return fail(why, Outcome::garbage); }

  std::vector<char> plan(wire::Reader& in) {
    wire::FrameRef ref{};
    uint32_t capacity = 0;
    if (!in.pod(ref) || !in.pod(capacity)) return fail("plan: bad request");
    checkout_depth_frame f{};
    if (!frame_from(ref, f)) return fail("plan: the frame does not lie in the shared arena");
    capacity = std::min(capacity, wire::kMaxResults);
    std::vector<checkout_grasp> out(capacity);
    uint32_t count = 0;
    const checkout_status s = d_.grasp_planner->plan(self_, &f, out.data(), capacity, &count);
    wire::Writer w = reply(s == CHECKOUT_OK ? Outcome::ok : Outcome::plugin_status, s);
    // The raw count goes back: more than the capacity is the host's to refuse.
    w.pod(count);
    for (uint32_t i = 0; s == CHECKOUT_OK && i < std::min(count, capacity); ++i) w.pod(out[i]);
    return w.buffer();
  }

  std::vector<char> read(wire::Reader& in) {
    wire::ImageRef ref{};
    if (!in.pod(ref)) return fail("read: bad request");
    checkout_color_image img{};
    if (!image_from(ref, img)) return fail("read: the image does not lie in the shared arena");
    std::vector<checkout_barcode> out(16);
    uint32_t count = 0;
    checkout_status s = d_.barcode_reader->read(self_, &img, out.data(), out.size(), &count);
    if (s == CHECKOUT_ERR_CAPACITY && count > out.size() && count <= wire::kMaxResults) {
      out.resize(count);
      s = d_.barcode_reader->read(self_, &img, out.data(), out.size(), &count);
    }
    wire::Writer w = reply(s == CHECKOUT_OK ? Outcome::ok : Outcome::plugin_status, s);
    w.pod(count);
    for (uint32_t i = 0; s == CHECKOUT_OK && i < std::min<size_t>(count, out.size()); ++i)
      w.pod(out[i]);
    return w.buffer();
  }

  bool frame_from(const wire::FrameRef& r, checkout_depth_frame& f) const {
    const uint64_t n = uint64_t{r.width} * r.height;
    if (n == 0 || !arena_.inside(r.xyz_offset, n * 12)) return false;
    if (r.intensity_offset != wire::kNone && !arena_.inside(r.intensity_offset, n)) return false;
    if (r.rgb_offset != wire::kNone && !arena_.inside(r.rgb_offset, n * 3)) return false;
    f.width = r.width;
    f.height = r.height;
    f.xyz = reinterpret_cast<const float*>(arena_.base + r.xyz_offset);
    f.intensity = r.intensity_offset == wire::kNone
                      ? nullptr
                      : reinterpret_cast<const uint8_t*>(arena_.base + r.intensity_offset);
    f.rgb = r.rgb_offset == wire::kNone
                ? nullptr
                : reinterpret_cast<const uint8_t*>(arena_.base + r.rgb_offset);
    f.intrinsics = r.intrinsics;
    f.camera_pose = r.camera_pose;
    f.stamp_ns = r.stamp_ns;
    return true;
  }

  bool image_from(const wire::ImageRef& r, checkout_color_image& img) const {
    if (r.width == 0 || r.height == 0 ||
        (r.format != CHECKOUT_PIXEL_GRAY8 && r.format != CHECKOUT_PIXEL_RGB8))
      return false;
    if (uint64_t{r.stride} < uint64_t{r.width} * r.format) return false;
    if (!arena_.inside(r.offset, uint64_t{r.stride} * r.height)) return false;
    img = {r.width, r.height, r.stride, static_cast<checkout_pixel_format>(r.format),
           reinterpret_cast<const uint8_t*>(arena_.base + r.offset)};
    return true;
  }

  // Copies the driver's frame into `region`; false (with `why`) when it does not fit.
  bool frame_to(const checkout_depth_frame& f, const wire::Region& region, wire::FrameRef& ref,
                std::string& why) {
    if (f.xyz == nullptr || f.width == 0 || f.height == 0) {
      why = "returned an empty frame";
      return false;
    }
    const uint64_t n = uint64_t{f.width} * f.height;
    const uint64_t need = n * 12 + (f.intensity ? n : 0) + (f.rgb ? n * 3 : 0) + 16;
    if (n > (uint64_t{1} << 32) || need > region.size ||
        !arena_.inside(region.offset, region.size)) {
      why = "returned a " + std::to_string(f.width) + "x" + std::to_string(f.height) + " frame (" +
            std::to_string(need) + " bytes), larger than the shared arena's region of " +
            std::to_string(region.size);
      return false;
    }
    uint64_t at = region.offset;
    ref = {f.width,      f.height,      at,        wire::kNone, wire::kNone,
           f.intrinsics, f.camera_pose, f.stamp_ns};
    std::memcpy(arena_.base + at, f.xyz, n * 12);
    at += n * 12;
    if (f.intensity) {
      ref.intensity_offset = at;
      std::memcpy(arena_.base + at, f.intensity, n);
      at += n;
    }
    if (f.rgb) {
      ref.rgb_offset = at;
      std::memcpy(arena_.base + at, f.rgb, n * 3);
    }
    return true;
  }

  bool image_to(const checkout_color_image& img, const wire::Region& region, wire::ImageRef& ref,
                std::string& why) {
    const uint64_t bytes = uint64_t{img.stride} * img.height;
    if (img.data == nullptr || img.width == 0 || img.height == 0 ||
        (img.format != CHECKOUT_PIXEL_GRAY8 && img.format != CHECKOUT_PIXEL_RGB8) ||
        uint64_t{img.stride} < uint64_t{img.width} * img.format) {
      why = "returned a malformed image (" + std::to_string(img.width) + "x" +
            std::to_string(img.height) + ", stride " + std::to_string(img.stride) + ", format " +
            std::to_string(img.format) + ")";
      return false;
    }
    if (bytes > region.size || !arena_.inside(region.offset, region.size)) {
      why = "returned an image of " + std::to_string(bytes) +
            " bytes, larger than the shared arena's region of " + std::to_string(region.size);
      return false;
    }
    ref = {img.width, img.height, img.stride, img.format, region.offset};
    std::memcpy(arena_.base + region.offset, img.data, bytes);
    return true;
  }

  std::vector<char> drive(wire::Reader& in) {
    const checkout_robot_driver_ops& ops = *d_.robot_driver;
    auto missing = [&] {
      return fail(std::string(wire::op_name(op_)) + ": not provided by this driver");
    };
    auto status_only = [&](checkout_status s) {
      return reply(s == CHECKOUT_OK ? Outcome::ok : Outcome::plugin_status, s).buffer();
    };
    auto outcome_reply = [&](checkout_status s, const checkout_grasp_outcome& o) {
      wire::Writer w = reply(s == CHECKOUT_OK ? Outcome::ok : Outcome::plugin_status, s);
      w.pod(o);
      return w.buffer();
    };
    switch (op_) {
      case Op::capture_scene: {
        wire::Region region{};
        if (!in.pod(region)) return fail("capture_scene: bad request");
        if (!ops.capture_scene) return missing();
        checkout_depth_frame f{};
        const checkout_status s = ops.capture_scene(self_, &f);
        if (s != CHECKOUT_OK) return status_only(s);
        wire::FrameRef ref{};
        std::string why;
        if (!frame_to(f, region, ref, why)) return garbage(why);
        wire::Writer w = reply(Outcome::ok, s);
        w.pod(ref);
        return w.buffer();
      }
      case Op::execute_grasp: {
        checkout_grasp g{};
        if (!in.pod(g)) return fail("execute_grasp: bad request");
        if (!ops.execute_grasp) return missing();
        checkout_grasp_outcome o{};
        return outcome_reply(ops.execute_grasp(self_, &g, &o), o);
      }
      case Op::lift:
      case Op::place_back: {
        auto fn = op_ == Op::lift ? ops.lift : ops.place_back;
        if (!fn) return missing();
        checkout_grasp_outcome o{};
        return outcome_reply(fn(self_, &o), o);
      }
      case Op::present: {
        double wrist = 0;
        int32_t flipped = 0;
        wire::Region region{};
        if (!in.pod(wrist) || !in.pod(flipped) || !in.pod(region))
          return fail("present: bad request");
        if (!ops.present) return missing();
        checkout_color_image img{};
        checkout_grasp_outcome held{};
        const checkout_status s = ops.present(self_, wrist, flipped, &img, &held);
        if (s != CHECKOUT_OK) return status_only(s);
        wire::ImageRef ref{};
        std::string why;
        if (!image_to(img, region, ref, why)) return garbage(why);
        wire::Writer w = reply(Outcome::ok, s);
        w.pod(ref).pod(held);
        return w.buffer();
      }
      case Op::drop_in_bag:
        if (!ops.drop_in_bag) return missing();
        return status_only(ops.drop_in_bag(self_));
      case Op::push: {
        checkout_push p{};
        if (!in.pod(p)) return fail("push: bad request");
        // An older minor's ops end before push: never read the field.
        if (d_.abi_minor < 2 || !ops.push) return missing();
        return status_only(ops.push(self_, &p));
      }
      case Op::set_grip_force: {
        double newtons = 0;
        if (!in.pod(newtons)) return fail("set_grip_force: bad request");
        if (d_.abi_minor < 4 || !ops.set_grip_force) return missing();
        double applied = 0;
        const checkout_status s = ops.set_grip_force(self_, newtons, &applied);
        if (s != CHECKOUT_OK) return status_only(s);
        wire::Writer w = reply(Outcome::ok, s);
        w.pod(applied);
        return w.buffer();
      }
      case Op::table_empty: {
        if (!ops.table_empty) return missing();
        int32_t empty = 0;
        const checkout_status s = ops.table_empty(self_, &empty);
        wire::Writer w = reply(s == CHECKOUT_OK ? Outcome::ok : Outcome::plugin_status, s);
        w.pod(empty);
        return w.buffer();
      }
      case Op::gripper_signals: {
        if (d_.abi_minor < 1 || !ops.gripper_signals) return missing();
        checkout_gripper_signals sig{};
        const checkout_status s = ops.gripper_signals(self_, &sig);
        wire::Writer w = reply(s == CHECKOUT_OK ? Outcome::ok : Outcome::plugin_status, s);
        w.pod(sig);
        return w.buffer();
      }
      case Op::reset_scene: {
        std::string scene;
        if (!in.str(scene)) return fail("reset_scene: bad request");
        if (!ops.reset_scene) return missing();
        return status_only(ops.reset_scene(self_, scene.c_str()));
      }
      case Op::status_json: {
        const char* j = ops.status_json ? ops.status_json(self_) : "{}";
        wire::Writer w = reply(Outcome::ok, CHECKOUT_OK);
        w.str(j ? j : "{}");
        return w.buffer();
      }
      default:
        return fail("unknown operation " + std::to_string(static_cast<uint32_t>(op_)));
    }
  }

  std::shared_ptr<PluginLibrary> lib_;
  const checkout_plugin& d_;
  Arena arena_;
  void* self_ = nullptr;
  Op op_ = Op::create;
  uint64_t seq_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--help") == 0) {
    std::puts(
        "checkout-plugin-worker LIBRARY KIND PARENT_PID: started by checkoutd; serves one plugin "
        "on fd 3");
    return 0;
  }
  if (argc != 4) {
    std::fprintf(stderr, "usage: checkout-plugin-worker LIBRARY KIND PARENT_PID\n");
    return 2;
  }
  // Die with the thread that started us, and not outlive a parent already gone.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (std::to_string(::getppid()) != argv[3]) return 3;
  // Nothing of checkoutd's (its listening socket, the ledger) is the plugin's.
  ::close_range(wire::kArenaFd + 1, ~0U, 0);

  Arena arena;
  struct stat st {};
  if (::fstat(wire::kArenaFd, &st) == 0 && st.st_size > 0) {
    void* p = ::mmap(nullptr, static_cast<size_t>(st.st_size), PROT_READ | PROT_WRITE, MAP_SHARED,
                     wire::kArenaFd, 0);
    if (p != MAP_FAILED) arena = {static_cast<char*>(p), static_cast<size_t>(st.st_size)};
  }
  std::unique_ptr<Worker> worker;
  std::string load_error;
  try {
    worker = std::make_unique<Worker>(PluginLibrary::open(argv[1], kind_from_name(argv[2])), arena);
  } catch (const std::exception& e) {
    load_error = e.what();
  }
  if (arena.base == nullptr && load_error.empty())
    load_error = "the shared arena (fd 4) cannot be mapped";
  std::vector<char> request;
  while (wire::receive_message(wire::kSocketFd, request, -1) == wire::Received::message) {
    std::vector<char> reply;
    if (!load_error.empty()) {
      wire::Reader in(request.data(), request.size());
      const auto h = in.header();
      if (!h) return 4;
      wire::Writer w(wire::kReplyMagic, static_cast<Op>(h->op), h->seq, Outcome::plugin_status,
                     CHECKOUT_ERR_INTERNAL);
      w.str(load_error).str("{}");
      reply = w.buffer();
    } else {
      reply = worker->serve(request);
    }
    if (reply.empty() || !wire::send_message(wire::kSocketFd, reply)) return 4;
  }
  return 0;
}
