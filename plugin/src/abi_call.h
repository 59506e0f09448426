// SPDX-License-Identifier: MIT
// The boundary every extern "C" function goes through: look the context up, run the body, and turn
// any C++ exception into a flinch_result with its message recorded, so none crosses into C.
#pragma once

#include <cstdint>
#include <cstring>
#include <exception>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "context.h"
#include "context_table.h"
#include "flinch/flinch.h"
#include "runtime/core/limits.h"
#include "runtime/core/result.h"
#include "runtime/physics/bullet_memory.h"

namespace flinch::capi {

/// One call into the ABI on a valid context: the context, and the function's name for messages.
/// While it lasts, the physics worlds made on this thread take their memory from the context's
/// allocator (ArenaMemoryScope).
class Call {
 public:
  Call(Context& context, const char* function)
      : context_(context), function_(function), arena_memory_(context.memory()) {}

  Context& context() { return context_; }
  const char* function() const { return function_; }
  flinch_result fail(flinch_result code, std::string_view detail) noexcept {
    return context_.fail(code, function_, detail);
  }

 private:
  Context& context_;
  const char* function_;
  ArenaMemoryScope arena_memory_;
};

/// The runtime's error codes in the ABI's terms.
flinch_result to_flinch_result(ErrorCode code);

/// An enum argument's bits, read without loading an enum value: a host may pass any integer, and
/// loading one outside the enumerators is undefined behaviour in C++ (UBSan reports it).
template <typename Enum>
uint32_t enum_bits(const Enum& value) {
  static_assert(std::is_enum_v<Enum> && sizeof(Enum) == sizeof(uint32_t));
  uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

/// Runs `body(Call&)` on the context `handle` names. An invalid handle gives
/// FLINCH_ERROR_INVALID_HANDLE with nothing recorded (there is no context to record it in).
template <typename Body>
flinch_result with_context(flinch_context handle, const char* function, Body&& body) noexcept {
  Context* context = nullptr;
  try {
    context = context_table().find(handle);
    if (context == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    Call call(*context, function);
    return body(call);
  } catch (const std::bad_alloc& e) {
    if (context == nullptr) return FLINCH_ERROR_OUT_OF_MEMORY;
    // A misaligned block has a message of its own; a plain bad_alloc only says "std::bad_alloc".
    const bool misaligned = dynamic_cast<const MisalignedAllocation*>(&e) != nullptr;
    return context->fail(FLINCH_ERROR_OUT_OF_MEMORY, function,
                         misaligned ? e.what() : "out of memory (an allocation returned NULL)");
  } catch (const std::exception& e) {
    if (context == nullptr) return FLINCH_ERROR_INTERNAL;
    return context->fail(FLINCH_ERROR_INTERNAL, function, e.what());
  } catch (...) {
    if (context == nullptr) return FLINCH_ERROR_INTERNAL;
    return context->fail(FLINCH_ERROR_INTERNAL, function, "unknown exception");
  }
}

/// Runs `body(Call&, World&)` on the world `handle` names, in the world's context. A handle whose
/// context is gone gives FLINCH_ERROR_INVALID_HANDLE with nothing recorded (no context to record
/// it in); a handle that its context does not know records why.
template <typename Body>
flinch_result with_world(const flinch_world& handle, const char* function, Body&& body) noexcept {
  const flinch_context owner{handle.index >> WorldTable::kSlotBits, handle.context_generation};
  return with_context(owner, function, [&](Call& call) -> flinch_result {
    World* world = call.context().worlds().find(handle);
    if (world == nullptr) {
      return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                       "world: " + call.context().worlds().describe_invalid(handle));
    }
    return body(call, *world);
  });
}

/// The outputs of a query that fills a host array and reports how large it must be, with their
/// argument names for messages. A capacity of 0 (with or without an array) asks only for the size.
struct QueryOutputs {
  const void* array;
  const char* array_name;
  size_t capacity;
  const char* capacity_name;
  const void* size;
  const char* size_name;
  const char* asks_for;  // What capacity 0 queries: "count", "length".
};

/// The checks such a query makes first: a NULL array with a non-zero capacity, and neither an
/// array nor a size to return anything in.
flinch_result check_query_outputs(Call& call, const QueryOutputs& outputs);

/// "NaN", "+inf" or "-inf" for a value that is not finite, nullptr for a finite one.
const char* non_finite_name(float value);

/// Success, or a message "<field>[i] is NaN" for the first value of `values` that is not finite
/// (or "<field> is NaN" when count is 1).
std::optional<std::string> first_non_finite(const float* values, size_t count,
                                            std::string_view field);

/// A float for a message: "%g".
std::string number_text(double value);

/// Nothing when `value` is within the runtime's `limit`; else "<argument> is NaN", or
/// "<argument> is 9 s; it must be within [0.05, 5] s". For a value the host passes in the
/// runtime's own unit (seconds, kilograms, a plain number); one in host lengths says both.
std::optional<std::string> outside_limit(float value, const FieldLimit& limit,
                                         std::string_view argument);

}  // namespace flinch::capi
