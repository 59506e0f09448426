// SPDX-License-Identifier: MIT
// The samples' JSON reader and writer (samples/common/json.h): a document reads back as it was
// written, and malformed, truncated and bit-flipped text gives an error that says where, never a
// crash or a value.
#include <doctest/doctest.h>

#include <cstdint>
#include <string>

#include "common/json.h"

using sample_files::json_parse;
using sample_files::json_serialize;
using sample_files::JsonValue;

namespace {

const char* const kDocument =
    "{\"asset\":{\"version\":\"2.0\",\"generator\":\"t\\u00e9st \\ud83d\\ude00\"},"
    "\"nodes\":[{\"name\":\"Z_UP\",\"children\":[1],\"matrix\":[1,0,0,0,0,0,-1,0,0,1,0,0,0,0,0,1]},"
    "{\"name\":\"q\\\"uote\\\\\",\"rotation\":[0,-0.0378035344183445,0,-0.9992852210998536],"
    "\"translation\":[1.5e-08,-2.5E+3,0.679]}],\"flag\":true,\"none\":null,\"off\":false}";

std::string parse_error(const std::string& text) {
  JsonValue v;
  const std::string error = json_parse(text, v);
  CHECK_MESSAGE(v.is_null(), "a failed parse leaves the value null: " << text);
  return error;
}

}  // namespace

TEST_SUITE("sample json") {
  TEST_CASE("a document reads, keeps its order and values, and writes back to the same value") {
    JsonValue doc;
    REQUIRE(json_parse(kDocument, doc).empty());
    REQUIRE(doc.is_object());
    CHECK(doc.keys().front() == "asset");
    CHECK(doc.find("asset")->find("generator")->string() == "t\xC3\xA9st \xF0\x9F\x98\x80");
    const JsonValue& nodes = *doc.find("nodes");
    CHECK(nodes[1].find("name")->string() == "q\"uote\\");
    CHECK(nodes[1].find("rotation")->items()[3].number() == -0.9992852210998536);
    CHECK(nodes[1].find("translation")->items()[1].number() == -2500.0);
    CHECK(doc.find("flag")->boolean());
    CHECK(doc.find("none")->is_null());
    const std::string written = json_serialize(doc);
    JsonValue again;
    REQUIRE(json_parse(written, again).empty());
    CHECK(json_serialize(again) == written);
    CHECK(written.find("[1,0,0,0,0,0,-1,0") != std::string::npos);  // integers stay integers
  }

  TEST_CASE("a float is written as the shortest decimal that reads back as it") {
    const float value = 0.1f;
    const std::string text = json_serialize(JsonValue::from_float(value));
    CHECK(text == "0.1");
    JsonValue back;
    REQUIRE(json_parse(text, back).empty());
    CHECK(static_cast<float>(back.number()) == value);
  }

  TEST_CASE("malformed text is refused, naming what was expected and where") {
    CHECK(parse_error("{\"a\":1,}").find("line 1, column 8 (byte 7): expected a member name") == 0);
    CHECK(parse_error("[1 2]").find("expected ',' or ']' after an element, found '2'") !=
          std::string::npos);
    CHECK(parse_error("{\"a\":1}\n x").find("line 2, column 2") == 0);
    CHECK(parse_error("{\"a\":1,\"a\":2}").find("\"a\" is") != std::string::npos);
    CHECK(parse_error("[01]").find("expected ',' or ']'") != std::string::npos);
    CHECK(parse_error("[1e999]").find("within double's range") != std::string::npos);
    CHECK(parse_error("[-]").find("expected a value") != std::string::npos);
    CHECK(parse_error("[tru]").find("expected a value") != std::string::npos);
    CHECK(parse_error("[\"a\tb\"]").find("control character") != std::string::npos);
    CHECK(parse_error("[\"\\x\"]").find("after a backslash") != std::string::npos);
    CHECK(parse_error("[\"\\ud83d\"]").find("low surrogate") != std::string::npos);
    CHECK(parse_error("[\"\xC0\xAF\"]").find("valid UTF-8") != std::string::npos);
    CHECK(parse_error("").find("expected a value, found the end of the text") != std::string::npos);
    CHECK(parse_error(std::string(300, '[') + std::string(300, ']')).find("deeper than 256") !=
          std::string::npos);
  }

  TEST_CASE("every truncation of a document is refused as truncated") {
    const std::string text = kDocument;
    for (size_t length = 0; length < text.size(); ++length) {
      const std::string error = parse_error(text.substr(0, length));
      REQUIRE_MESSAGE(!error.empty(), "a prefix of " << length << " bytes was accepted");
      CHECK_MESSAGE(error.find("found the end of the text") != std::string::npos,
                    length << ": " << error);
    }
  }

  TEST_CASE("every single-bit flip of a document is read or refused, never a crash") {
    const std::string text = kDocument;
    int refused = 0, read = 0;
    for (size_t byte = 0; byte < text.size(); ++byte) {
      for (int bit = 0; bit < 8; ++bit) {
        std::string flipped = text;
        flipped[byte] = static_cast<char>(flipped[byte] ^ (1 << bit));
        JsonValue v;
        const std::string error = json_parse(flipped, v);
        // Either an error naming the place, or a value (a digit turned into another digit).
        if (!error.empty()) {
          CHECK(error.find("line ") == 0);
          CHECK(v.is_null());
          ++refused;
        } else {
          CHECK(v.is_object());
          ++read;
        }
      }
    }
    CHECK(refused > read);  // most flips break the grammar
    CHECK(read > 0);        // some only change a digit or a letter in a string
  }
}
