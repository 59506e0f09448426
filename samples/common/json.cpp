// SPDX-License-Identifier: MIT
#include "common/json.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <system_error>

namespace sample_files {

JsonValue JsonValue::from_float(float v) {
  char buffer[32];
  const auto written = std::to_chars(buffer, buffer + sizeof buffer, v);
  double d = static_cast<double>(v);
  std::from_chars(buffer, written.ptr, d);
  return JsonValue(d);
}

const JsonValue* JsonValue::find(std::string_view key) const {
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) return &items_[i];
  }
  return nullptr;
}

JsonValue* JsonValue::find(std::string_view key) {
  return const_cast<JsonValue*>(static_cast<const JsonValue*>(this)->find(key));
}

JsonValue& JsonValue::set(std::string_view key, JsonValue value) {
  if (JsonValue* existing = find(key)) return *existing = std::move(value);
  keys_.emplace_back(key);
  items_.push_back(std::move(value));
  return items_.back();
}

void JsonValue::erase(std::string_view key) {
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] != key) continue;
    keys_.erase(keys_.begin() + static_cast<std::ptrdiff_t>(i));
    items_.erase(items_.begin() + static_cast<std::ptrdiff_t>(i));
    return;
  }
}

JsonValue& JsonValue::push_back(JsonValue value) {
  items_.push_back(std::move(value));
  return items_.back();
}

namespace {

constexpr int kMaxDepth = 256;

/// Recursive descent over the text; the first problem stops it and is kept with its place.
class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  std::string parse(JsonValue& out) {
    skip_space();
    if (!value(out, 0)) return error_;
    skip_space();
    if (pos_ < text_.size()) fail("the end of the text after the value");
    return error_;
  }

 private:
  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return text_[pos_]; }

  void skip_space() {
    while (!at_end() && (peek() == ' ' || peek() == '\t' || peek() == '\n' || peek() == '\r')) {
      ++pos_;
    }
  }

  /// Records "expected `what`, found ..." at the current place; returns false for `return`.
  bool fail(const std::string& what) {
    if (!error_.empty()) return false;
    size_t line = 1, column = 1;
    for (size_t i = 0; i < pos_ && i < text_.size(); ++i) {
      if (text_[i] == '\n')
        ++line, column = 1;
      else
        ++column;
    }
    std::string found = "the end of the text (truncated?)";
    if (!at_end()) {
      const unsigned char c = static_cast<unsigned char>(peek());
      char shown[24];
      if (c >= 0x20 && c < 0x7F)
        std::snprintf(shown, sizeof shown, "'%c'", c);
      else
        std::snprintf(shown, sizeof shown, "byte 0x%02X", c);
      found = shown;
    }
    error_ = "line " + std::to_string(line) + ", column " + std::to_string(column) + " (byte " +
             std::to_string(pos_) + "): expected " + what + ", found " + found;
    return false;
  }

  bool literal(std::string_view word, JsonValue v, JsonValue& out) {
    // Letter by letter, so that a truncated word is reported where the text ends.
    for (size_t i = 0; i < word.size(); ++i, ++pos_) {
      if (at_end() || peek() != word[i]) return fail("a value (" + std::string(word) + ")");
    }
    out = std::move(v);
    return true;
  }

  bool value(JsonValue& out, int depth) {
    if (depth > kMaxDepth) return fail("nesting no deeper than 256");
    if (at_end()) return fail("a value");
    switch (peek()) {
      case '{':
        return object(out, depth);
      case '[':
        return array(out, depth);
      case '"': {
        std::string s;
        if (!string(s)) return false;
        out = JsonValue(std::move(s));
        return true;
      }
      case 't':
        return literal("true", JsonValue(true), out);
      case 'f':
        return literal("false", JsonValue(false), out);
      case 'n':
        return literal("null", JsonValue(), out);
      default:
        return number(out);
    }
  }

  bool object(JsonValue& out, int depth) {
    ++pos_;  // '{'
    out = JsonValue::object();
    skip_space();
    if (!at_end() && peek() == '}') return ++pos_, true;
    for (;;) {
      skip_space();
      if (at_end() || peek() != '"') return fail("a member name in quotes");
      const size_t key_at = pos_;
      std::string key;
      if (!string(key)) return false;
      if (out.find(key) != nullptr) {
        pos_ = key_at;
        return fail("a member name not used before in this object (\"" + key + "\" is)");
      }
      skip_space();
      if (at_end() || peek() != ':') return fail("':' after a member name");
      ++pos_;
      skip_space();
      JsonValue member;
      if (!value(member, depth + 1)) return false;
      out.set(key, std::move(member));
      skip_space();
      if (at_end()) return fail("',' or '}' after a member");
      if (peek() == '}') return ++pos_, true;
      if (peek() != ',') return fail("',' or '}' after a member");
      ++pos_;
    }
  }

  bool array(JsonValue& out, int depth) {
    ++pos_;  // '['
    out = JsonValue::array();
    skip_space();
    if (!at_end() && peek() == ']') return ++pos_, true;
    for (;;) {
      skip_space();
      JsonValue element;
      if (!value(element, depth + 1)) return false;
      out.push_back(std::move(element));
      skip_space();
      if (at_end()) return fail("',' or ']' after an element");
      if (peek() == ']') return ++pos_, true;
      if (peek() != ',') return fail("',' or ']' after an element");
      ++pos_;
    }
  }

  bool digits() {
    const size_t start = pos_;
    while (!at_end() && peek() >= '0' && peek() <= '9') ++pos_;
    return pos_ > start || fail("a digit");
  }

  // The grammar is checked here; std::from_chars then converts exactly that span.
  bool number(JsonValue& out) {
    const size_t start = pos_;
    if (peek() == '-') ++pos_;
    if (at_end() || !(peek() >= '0' && peek() <= '9')) return fail("a value");
    if (peek() == '0')
      ++pos_;
    else if (!digits())
      return false;
    if (!at_end() && peek() == '.') {
      ++pos_;
      if (!digits()) return false;
    }
    if (!at_end() && (peek() == 'e' || peek() == 'E')) {
      ++pos_;
      if (!at_end() && (peek() == '+' || peek() == '-')) ++pos_;
      if (!digits()) return false;
    }
    double v = 0.0;
    const auto [end, ec] = std::from_chars(text_.data() + start, text_.data() + pos_, v);
    if (ec != std::errc() || end != text_.data() + pos_ || !std::isfinite(v)) {
      pos_ = start;
      return fail("a number within double's range");
    }
    out = JsonValue(v);
    return true;
  }

  bool hex4(uint32_t& code) {
    code = 0;
    for (int i = 0; i < 4; ++i, ++pos_) {
      if (at_end()) return fail("four hex digits after \\u");
      const char c = peek();
      int v = -1;
      if (c >= '0' && c <= '9') v = c - '0';
      if (c >= 'a' && c <= 'f') v = c - 'a' + 10;
      if (c >= 'A' && c <= 'F') v = c - 'A' + 10;
      if (v < 0) return fail("four hex digits after \\u");
      code = code << 4 | static_cast<uint32_t>(v);
    }
    return true;
  }

  static void append_utf8(uint32_t code, std::string& s) {
    if (code < 0x80) {
      s += static_cast<char>(code);
    } else if (code < 0x800) {
      s += static_cast<char>(0xC0 | code >> 6);
      s += static_cast<char>(0x80 | (code & 0x3F));
    } else if (code < 0x10000) {
      s += static_cast<char>(0xE0 | code >> 12);
      s += static_cast<char>(0x80 | (code >> 6 & 0x3F));
      s += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      s += static_cast<char>(0xF0 | code >> 18);
      s += static_cast<char>(0x80 | (code >> 12 & 0x3F));
      s += static_cast<char>(0x80 | (code >> 6 & 0x3F));
      s += static_cast<char>(0x80 | (code & 0x3F));
    }
  }

  /// A \u escape (pos_ on the 'u'), a surrogate pair taken whole.
  bool unicode_escape(std::string& s) {
    ++pos_;
    uint32_t code = 0;
    if (!hex4(code)) return false;
    if (code >= 0xDC00 && code <= 0xDFFF) return fail("a high surrogate before a low one");
    if (code >= 0xD800 && code <= 0xDBFF) {
      for (const char c : {'\\', 'u'}) {
        if (at_end() || peek() != c) return fail("the low surrogate of a pair (\\uDC00..)");
        ++pos_;
      }
      uint32_t low = 0;
      if (!hex4(low)) return false;
      if (low < 0xDC00 || low > 0xDFFF) return fail("a low surrogate (\\uDC00..\\uDFFF)");
      code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
    }
    append_utf8(code, s);
    return true;
  }

  bool escape(std::string& s) {
    ++pos_;  // '\'
    if (at_end()) return fail("an escaped character");
    const char c = peek();
    const char* simple = "\"\\/bfnrt";
    const char* meaning = "\"\\/\b\f\n\r\t";
    for (int i = 0; simple[i] != '\0'; ++i) {
      if (c == simple[i]) return s += meaning[i], ++pos_, true;
    }
    if (c == 'u') return unicode_escape(s);
    return fail("one of \" \\ / b f n r t u after a backslash");
  }

  /// One UTF-8 sequence of 2..4 bytes, checked for overlong forms and surrogates.
  bool utf8_sequence(std::string& s) {
    const auto byte = [this](size_t i) { return static_cast<unsigned char>(text_[i]); };
    const unsigned char lead = byte(pos_);
    const int length = lead >= 0xF0 && lead <= 0xF4 ? 4 : lead >= 0xE0 ? 3 : lead >= 0xC2 ? 2 : 0;
    if (length == 0 || lead > 0xF4) return fail("valid UTF-8");
    if (pos_ + static_cast<size_t>(length) > text_.size()) return fail("valid UTF-8");
    uint32_t code = lead & (0xFFu >> (length + 1));
    for (int k = 1; k < length; ++k) {
      const unsigned char next = byte(pos_ + static_cast<size_t>(k));
      if ((next & 0xC0) != 0x80) return fail("valid UTF-8");
      code = code << 6 | (next & 0x3Fu);
    }
    const uint32_t smallest[] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < smallest[length] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) {
      return fail("valid UTF-8");
    }
    s.append(text_.substr(pos_, static_cast<size_t>(length)));
    pos_ += static_cast<size_t>(length);
    return true;
  }

  bool string(std::string& s) {
    ++pos_;  // '"'
    for (;;) {
      if (at_end()) return fail("'\"' closing the string");
      const unsigned char c = static_cast<unsigned char>(peek());
      if (c == '"') return ++pos_, true;
      if (c < 0x20) return fail("no control character inside a string (escape it)");
      if (c == '\\') {
        if (!escape(s)) return false;
      } else if (c >= 0x80) {
        if (!utf8_sequence(s)) return false;
      } else {
        s += static_cast<char>(c);
        ++pos_;
      }
    }
  }

  std::string_view text_;
  size_t pos_ = 0;
  std::string error_;
};

void serialize_string(const std::string& s, std::string& out) {
  out += '"';
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(c));
      out += escape;
    } else {
      out += ch;
    }
  }
  out += '"';
}

void serialize_number(double v, std::string& out) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buffer[40];
  constexpr double kExactIntegers = 9007199254740992.0;  // 2^53
  std::to_chars_result written;
  if (v == std::floor(v) && std::abs(v) < kExactIntegers) {
    written = std::to_chars(buffer, buffer + sizeof buffer, static_cast<int64_t>(v));
  } else {
    written = std::to_chars(buffer, buffer + sizeof buffer, v);
  }
  out.append(buffer, written.ptr);
}

void serialize(const JsonValue& v, std::string& out) {
  switch (v.kind()) {
    case JsonValue::Kind::kNull:
      out += "null";
      return;
    case JsonValue::Kind::kBool:
      out += v.boolean() ? "true" : "false";
      return;
    case JsonValue::Kind::kNumber:
      serialize_number(v.number(), out);
      return;
    case JsonValue::Kind::kString:
      serialize_string(v.string(), out);
      return;
    case JsonValue::Kind::kArray:
      out += '[';
      for (size_t i = 0; i < v.size(); ++i) {
        if (i > 0) out += ',';
        serialize(v[i], out);
      }
      out += ']';
      return;
    case JsonValue::Kind::kObject:
      out += '{';
      for (size_t i = 0; i < v.size(); ++i) {
        if (i > 0) out += ',';
        serialize_string(v.keys()[i], out);
        out += ':';
        serialize(v.items()[i], out);
      }
      out += '}';
      return;
  }
}

}  // namespace

std::string json_parse(std::string_view text, JsonValue& out) {
  out = JsonValue();
  std::string error = Parser(text).parse(out);
  if (!error.empty()) out = JsonValue();
  return error;
}

std::string json_serialize(const JsonValue& value) {
  std::string out;
  serialize(value, out);
  return out;
}

}  // namespace sample_files
