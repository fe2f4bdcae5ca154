// Deliberately broken plugins, one per refusal the host must name. Which flaw a
// library has is chosen by the FAKE_FLAW compile definition (see CMakeLists.txt).
#include <stdexcept>

#include "checkout/plugin.h"
#include "checkout/plugin_guard.h"

#if FAKE_FLAW == FLAW_UNRESOLVED
// Never defined anywhere: dlopen(RTLD_NOW) must fail naming it.
extern "C" void checkout_fake_symbol_that_does_not_exist();
#endif

namespace {

struct FakePlanner : checkout::sdk::Instance {
  explicit FakePlanner(const char* /*config*/) {
#if FAKE_FLAW == FLAW_CREATE_FAILS
    throw std::runtime_error("fake: create refused on purpose");
#endif
  }
};

checkout_status plan(void* self, const checkout_depth_frame*, checkout_grasp*, uint32_t, uint32_t* count) {
  return checkout::sdk::guard(self, [&]() -> checkout_status {
#if FAKE_FLAW == FLAW_THROWS
    throw std::logic_error("fake: plan threw on purpose");
#endif
#if FAKE_FLAW == FLAW_UNRESOLVED
    checkout_fake_symbol_that_does_not_exist();
#endif
    *count = 0;
    return CHECKOUT_OK;
  });
}

const checkout_grasp_planner_ops kOps = {plan};

checkout_plugin make_descriptor() {
  checkout_plugin d{};
  d.abi_major = CHECKOUT_ABI_MAJOR;
  d.abi_minor = CHECKOUT_ABI_MINOR;
  d.struct_size = sizeof(checkout_plugin);
  d.kind = CHECKOUT_KIND_GRASP_PLANNER;
  d.name = FAKE_NAME;
  d.version = "0.0.0";
  d.create = checkout::sdk::create_guarded<FakePlanner>;
  d.destroy = checkout::sdk::destroy_instance;
  d.last_error = checkout::sdk::last_error_of;
  d.last_report = checkout::sdk::last_report_of;
  d.grasp_planner = &kOps;
#if FAKE_FLAW == FLAW_WRONG_ABI
  d.abi_major = 99;
#endif
  return d;
}

const checkout_plugin kDescriptor = make_descriptor();

}  // namespace

#if FAKE_FLAW == FLAW_NO_ENTRY
extern "C" CHECKOUT_EXPORT int checkout_plugin_entry_misspelled() { return 0; }
#else
extern "C" CHECKOUT_EXPORT const checkout_plugin* checkout_plugin_entry(uint32_t) {
#if FAKE_FLAW == FLAW_NULL_ENTRY
  return nullptr;
#else
  return &kDescriptor;
#endif
}
#endif
