// SPDX-License-Identifier: MIT
// A context: the host's hooks, its last error, and the objects created in it. The context object
// itself lives in memory from the host's alloc hook, like everything it owns.
#pragma once

#include <cstdint>
#include <string_view>

#include "classifier_table.h"
#include "flinch/flinch.h"
#include "host_memory.h"
#include "library_table.h"
#include "runtime/core/containers.h"
#include "world.h"

namespace flinch::capi {

class Context {
 public:
  /// Allocates and constructs a context with the def's hooks. `def` has been validated. Throws
  /// std::bad_alloc when the host's allocator gives no memory.
  static Context* create(const flinch_context_def& def);
  /// Destroys the context and everything it owns, then frees its own memory through its hooks.
  static void destroy(Context* context) noexcept;

  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  /// Called once the context is in the handle table: its objects' handles carry its slot.
  void bind_handle(flinch_context handle);
  flinch_context handle() const { return handle_; }

  /// Records "<function>: <detail>" as the last error, logs it at FLINCH_LOG_ERROR and returns
  /// `code`, so that a failing path reads `return context.fail(...)`.
  flinch_result fail(flinch_result code, const char* function, std::string_view detail) noexcept;
  const char* last_error() const noexcept;
  /// Sends `message` to the host's log callback when `level` reaches the context's log level.
  void log(flinch_log_level level, const char* message) const noexcept;

  std::pmr::memory_resource* memory() { return &memory_; }
  LibraryTable& libraries() { return libraries_; }
  ClassifierTable& classifiers() { return classifiers_; }
  WorldTable& worlds() { return worlds_; }

 private:
  Context(const flinch_context_def& def, const HostHooks& hooks);
  ~Context() = default;

  // Declaration order is destruction order reversed: the worlds go first (their characters use
  // the libraries and classifiers), then the classifiers and libraries, then the error text, all
  // back to the host's allocator while memory_ still exists.
  HostHooks hooks_;
  HostMemoryResource memory_;
  flinch_log_fn log_;
  flinch_log_level log_level_;
  void* user_data_;
  // For reading def fields added in later minor versions (none has been added yet).
  [[maybe_unused]] uint32_t caller_api_version_;
  String last_error_;
  bool last_error_lost_ = false;  // The last error's text could not be stored (out of memory).
  flinch_context handle_{};
  LibraryTable libraries_;
  ClassifierTable classifiers_;
  WorldTable worlds_;
};

}  // namespace flinch::capi
