// SPDX-License-Identifier: MIT
// A small JSON value with a checked parser and a serializer, for the glTF files the samples read
// and write. The samples build where Flinch's tools do not (no nlohmann_json there), and a model
// file is untrusted input: any malformed, truncated or bit-flipped text gives an error that says
// what was expected and where (line, column, byte), never a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sample_files {

class JsonValue {
 public:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };

  JsonValue() = default;
  JsonValue(bool b) : kind_(Kind::kBool), bool_(b) {}         // NOLINT: implicit on purpose
  JsonValue(double n) : kind_(Kind::kNumber), number_(n) {}   // NOLINT
  JsonValue(int n) : JsonValue(static_cast<double>(n)) {}     // NOLINT
  JsonValue(size_t n) : JsonValue(static_cast<double>(n)) {}  // NOLINT
  JsonValue(std::string s) : kind_(Kind::kString), string_(std::move(s)) {}  // NOLINT
  JsonValue(const char* s) : JsonValue(std::string(s)) {}                    // NOLINT
  static JsonValue array() { return JsonValue(Kind::kArray); }
  static JsonValue object() { return JsonValue(Kind::kObject); }
  /// A float as the shortest decimal that reads back as it, so a document of floats stays short.
  static JsonValue from_float(float v);

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::kNull; }
  bool is_bool() const { return kind_ == Kind::kBool; }
  bool is_number() const { return kind_ == Kind::kNumber; }
  bool is_string() const { return kind_ == Kind::kString; }
  bool is_array() const { return kind_ == Kind::kArray; }
  bool is_object() const { return kind_ == Kind::kObject; }

  bool boolean() const { return bool_; }
  double number() const { return number_; }
  const std::string& string() const { return string_; }

  /// Array elements, or object values (in the order of keys()).
  const std::vector<JsonValue>& items() const { return items_; }
  std::vector<JsonValue>& items() { return items_; }
  /// Object keys, in document order; empty for anything but an object.
  const std::vector<std::string>& keys() const { return keys_; }
  size_t size() const { return items_.size(); }

  /// An array's element; precondition: is_array() and i < size().
  const JsonValue& operator[](size_t i) const { return items_[i]; }
  JsonValue& operator[](size_t i) { return items_[i]; }
  /// An object's member, or nullptr when it has none of that name (or is not an object).
  const JsonValue* find(std::string_view key) const;
  JsonValue* find(std::string_view key);
  /// Sets (replacing) or adds an object's member; precondition: is_object().
  JsonValue& set(std::string_view key, JsonValue value);
  /// Removes an object's member if it has one.
  void erase(std::string_view key);
  /// Appends an array element; precondition: is_array().
  JsonValue& push_back(JsonValue value);

 private:
  explicit JsonValue(Kind kind) : kind_(kind) {}

  Kind kind_ = Kind::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<JsonValue> items_;
  std::vector<std::string> keys_;
};

/// Parses `text` (RFC 8259: UTF-8, one value, white space around it) into `out`. Returns an empty
/// string on success, else the first problem and where it is, e.g. "line 3, column 14 (byte 52):
/// expected ',' or '}' after a member, found 'x'". Refused besides the grammar: nesting deeper
/// than 256, a key twice in one object, a number out of double's range, invalid UTF-8, unpaired
/// surrogates. `out` is left null on failure.
std::string json_parse(std::string_view text, JsonValue& out);

/// Compact JSON text of `value`. Integers within 2^53 are written without a fraction, other
/// numbers as the shortest decimal that reads back as the same double; a NaN or infinity, which
/// JSON cannot hold, is written as null.
std::string json_serialize(const JsonValue& value);

}  // namespace sample_files
