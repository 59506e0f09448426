// SPDX-License-Identifier: MIT
#include "context.h"

#include <new>

namespace flinch::capi {

Context::Context(const flinch_context_def& def, const HostHooks& hooks)
    : hooks_(hooks),
      memory_(hooks),
      log_(def.log),
      log_level_(def.log_level),
      user_data_(def.user_data),
      caller_api_version_(def.api_version),
      last_error_(&memory_),
      libraries_(&memory_, kLibraryNames),
      classifiers_(&memory_, kClassifierNames),
      worlds_(&memory_, kWorldNames, kMaxWorldsPerContext) {}

void Context::bind_handle(flinch_context handle) {
  handle_ = handle;
  libraries_.bind_owner(handle.index);
  classifiers_.bind_owner(handle.index);
  worlds_.bind_owner(handle.index);
}

Context* Context::create(const flinch_context_def& def) {
  const HostHooks hooks = HostHooks::from_def(def);
  void* memory = hooks.allocate(sizeof(Context), alignof(Context));
  try {
    return new (memory) Context(def, hooks);
  } catch (...) {
    hooks.deallocate(memory, sizeof(Context), alignof(Context));
    throw;
  }
}

void Context::destroy(Context* context) noexcept {
  // The hooks are copied out first: the context that holds them is gone before its memory is.
  const HostHooks hooks = context->hooks_;
  context->~Context();
  hooks.deallocate(context, sizeof(Context), alignof(Context));
}

flinch_result Context::fail(flinch_result code, const char* function,
                            std::string_view detail) noexcept {
  try {
    last_error_.assign(function);
    last_error_.append(": ");
    last_error_.append(detail);
    last_error_lost_ = false;
  } catch (...) {
    // Out of memory while recording an error: keep the code, say that the text was lost.
    last_error_lost_ = true;
  }
  log(FLINCH_LOG_ERROR, last_error());
  return code;
}

const char* Context::last_error() const noexcept {
  return last_error_lost_ ? "out of memory while recording the error message" : last_error_.c_str();
}

void Context::log(flinch_log_level level, const char* message) const noexcept {
  if (log_ == nullptr || level < log_level_) return;
  log_(user_data_, level, message);
}

}  // namespace flinch::capi
