// libFuzzer target: checkoutd's configuration loader. The input is a config
// file, then NUL-separated command-line flags applied over it, exactly as
// `checkoutd --config FILE FLAGS...` reads them. A bad file or flag must be a
// ConfigError naming what is wrong; anything else escaping is a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "app/config.h"

namespace {
// One scratch file per fuzzing process, removed when it exits (left behind, one
// per ctest run piled up in /tmp).
struct ScratchFile {
  std::string path = "/tmp/checkout-config-fuzz-" + std::to_string(::getpid()) + ".json";
  ~ScratchFile() { std::remove(path.c_str()); }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ScratchFile scratch;
  const std::string& path = scratch.path;
  const std::string in(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = in.find('\0');
  std::ofstream(path, std::ios::binary | std::ios::trunc) << in.substr(0, nul);

  std::vector<std::string> args = {"checkoutd", "--config", path};
  for (std::size_t at = nul; at != std::string::npos && args.size() < 16;) {
    const std::size_t next = in.find('\0', at + 1);
    args.push_back(
        in.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1));
    at = next;
  }
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  argv.push_back(nullptr);
  try {
    const checkout::app::Invocation inv =
        checkout::app::parse_command_line(static_cast<int>(args.size()), argv.data());
    (void)checkout::app::describe(inv.config).dump();
  } catch (const checkout::app::ConfigError&) {
  }
  return 0;
}
