// SPDX-License-Identifier: MIT
#include "abi_call.h"

#include <cmath>
#include <cstdio>

namespace flinch::capi {

flinch_result to_flinch_result(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return FLINCH_ERROR_INVALID_ARGUMENT;
    case ErrorCode::kCorruptData:
      return FLINCH_ERROR_CORRUPT_DATA;
    case ErrorCode::kWrongVersion:
      return FLINCH_ERROR_WRONG_VERSION;
    // The ABI has no "unsupported" code: data that needs a feature this build lacks (unknown
    // flags, a newer layout) is, to the host, data of a version this library does not read.
    case ErrorCode::kUnsupported:
      return FLINCH_ERROR_WRONG_VERSION;
    case ErrorCode::kNotFound:
      return FLINCH_ERROR_NOT_FOUND;
    case ErrorCode::kOutOfMemory:
      return FLINCH_ERROR_OUT_OF_MEMORY;
    case ErrorCode::kInternal:
      return FLINCH_ERROR_INTERNAL;
  }
  return FLINCH_ERROR_INTERNAL;
}

flinch_result check_query_outputs(Call& call, const QueryOutputs& outputs) {
  if (outputs.array == nullptr && outputs.capacity != 0) {
    return call.fail(FLINCH_ERROR_NULL_POINTER,
                     std::string(outputs.array_name) + " is NULL but " + outputs.capacity_name +
                         " is " + std::to_string(outputs.capacity) + "; pass " +
                         outputs.capacity_name + " 0 to query the " + outputs.asks_for);
  }
  if (outputs.array == nullptr && outputs.size == nullptr) {
    return call.fail(FLINCH_ERROR_NULL_POINTER,
                     std::string(outputs.array_name) + " and " + outputs.size_name +
                         " are both NULL; there is nowhere to return anything");
  }
  return FLINCH_OK;
}

const char* non_finite_name(float value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0.0f ? "+inf" : "-inf";
  return nullptr;
}

std::optional<std::string> first_non_finite(const float* values, size_t count,
                                            std::string_view field) {
  for (size_t i = 0; i < count; ++i) {
    if (const char* name = non_finite_name(values[i]); name != nullptr) {
      // Built with append: GCC 12 warns falsely (-Wrestrict) on string + literal chains here.
      std::string message(field);
      if (count > 1) {
        message.append("[").append(std::to_string(i)).append("]");
      }
      message.append(" is ").append(name);
      return message;
    }
  }
  return std::nullopt;
}

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

std::optional<std::string> outside_limit(float value, const FieldLimit& limit,
                                         std::string_view argument) {
  std::string message(argument);
  if (const char* name = non_finite_name(value); name != nullptr) {
    return message.append(" is ").append(name);
  }
  if (limit.admits(value)) return std::nullopt;
  message.append(" is ").append(number_text(value));
  if (!limit.unit.empty()) message.append(" ").append(limit.unit);
  return message.append("; it must be within ").append(limit.range_text());
}

}  // namespace flinch::capi
