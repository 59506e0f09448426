// SPDX-License-Identifier: MIT
// Result<T>: a value or an error message. Runtime code reports bad input through this instead of
// throwing, so the C ABI can turn every failure into a flinch_result code and a message.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace flinch {

/// What went wrong, in words that name the input and the problem.
enum class ErrorCode {
  kInvalidArgument,  ///< A caller-supplied value is out of range, NaN or null.
  kCorruptData,      ///< A file or buffer failed a structural, range or checksum check.
  kWrongVersion,     ///< A format or API version this build does not read.
  kNotFound,         ///< A file, joint, clip or role does not exist.
  kUnsupported,      ///< A format or feature this build does not handle.
  kOutOfMemory,
  kInternal,
};

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;
};

inline Error make_error(ErrorCode code, std::string message) {
  return Error{code, std::move(message)};
}

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : state_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  T& value() & { return std::get<T>(state_); }
  const T& value() const& { return std::get<T>(state_); }
  T&& value() && { return std::get<T>(std::move(state_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { return std::get<Error>(state_); }

 private:
  std::variant<T, Error> state_;
};

/// Result of an operation that produces nothing but may fail.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT: implicit by design
  static Status success() { return Status(); }
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace flinch
