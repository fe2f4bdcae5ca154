// C++ helpers for plugin authors: keep exceptions and STL on the plugin's side of
// the C boundary in plugin.h. Header-only; a plugin includes it, the host does not
// need it.
#ifndef CHECKOUT_PLUGIN_GUARD_H_
#define CHECKOUT_PLUGIN_GUARD_H_

#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>

#include "checkout/plugin.h"

namespace checkout::sdk {

/// Thrown by plugin code for bad input; guard() maps it to
/// CHECKOUT_ERR_INVALID_ARGUMENT. Any other exception maps to CHECKOUT_ERR_INTERNAL.
struct InvalidInput : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// Thrown by a driver when the robot faults; guard() maps it to CHECKOUT_ERR_FAULT.
struct Fault : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Base of every plugin instance: holds the strings last_error / last_report hand out.
struct Instance {
  virtual ~Instance() = default;
  std::string last_error;
  std::string last_report = "{}";
};

/// Copies `text` into a fixed C buffer, truncating, always NUL-terminated.
inline void copy_cstr(char* dst, size_t capacity, std::string_view text) noexcept {
  if (capacity == 0) return;
  const size_t n = text.size() < capacity - 1 ? text.size() : capacity - 1;
  std::memcpy(dst, text.data(), n);
  dst[n] = '\0';
}

/// Runs `body` (returning checkout_status) and turns any exception into a status
/// plus last_error, so nothing unwinds into the host.
template <class Body>
checkout_status guard(void* self, Body&& body) noexcept {
  auto* inst = static_cast<Instance*>(self);
  try {
    inst->last_error.clear();
    return body();
  } catch (const InvalidInput& e) {
    inst->last_error = e.what();
    return CHECKOUT_ERR_INVALID_ARGUMENT;
  } catch (const Fault& e) {
    inst->last_error = e.what();
    return CHECKOUT_ERR_FAULT;
  } catch (const std::exception& e) {
    inst->last_error = std::string("internal error: ") + e.what();
    return CHECKOUT_ERR_INTERNAL;
  } catch (...) {
    inst->last_error = "internal error: unknown exception";
    return CHECKOUT_ERR_INTERNAL;
  }
}

/// Implements checkout_plugin::create for an Instance subclass T constructed from
/// the config JSON text; failures become NULL plus a message.
template <class T>
void* create_guarded(const char* config_json, char* error, size_t error_capacity) noexcept {
  try {
    return static_cast<Instance*>(new T(config_json ? config_json : "{}"));
  } catch (const std::exception& e) {
    copy_cstr(error, error_capacity, e.what());
  } catch (...) {
    copy_cstr(error, error_capacity, "unknown exception in create");
  }
  return nullptr;
}

/// The instance behind a `self` that create_guarded<T> made.
template <class T>
T& self_as(void* self) noexcept {
  return *static_cast<T*>(static_cast<Instance*>(self));
}

inline void destroy_instance(void* self) noexcept { delete static_cast<Instance*>(self); }
inline const char* last_error_of(void* self) noexcept {
  return static_cast<Instance*>(self)->last_error.c_str();
}
inline const char* last_report_of(void* self) noexcept {
  return static_cast<Instance*>(self)->last_report.c_str();
}

}  // namespace checkout::sdk

#endif  // CHECKOUT_PLUGIN_GUARD_H_
