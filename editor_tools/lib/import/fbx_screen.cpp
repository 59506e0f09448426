// SPDX-License-Identifier: MIT
#include "editor_tools/lib/import/fbx_screen.h"

#include <zlib.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace flinch::tools {
namespace {

// The binary format: a 27-byte header (magic, 0x1A 0x00, the version), then node records whose
// offsets, counts and lengths are 32-bit before version 7500 and 64-bit from it.
constexpr std::string_view kBinaryMagic("Kaydara FBX Binary  \0", 21);
constexpr size_t kHeaderBytes = 27;
constexpr int kMaxDepth = 64;
// zlib cannot inflate more than about 1,032 bytes from one; an array that declares more is
// corrupt, and Assimp would allocate what it declares before finding out.
constexpr double kZlibMaxRatio = 1032.0;
constexpr uint64_t kMaxArrayBytes = uint64_t{512} << 20;

std::string number(double v) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, v);
  return ec == std::errc() ? std::string(text, end) : std::string("?");
}

// What the curves add up to, and the first problem found.
class CurveTally {
 public:
  // One curve's values, in key order; `where` names it in a message.
  template <typename Value>
  void add(std::span<const Value> values, const std::string& where) {
    for (size_t i = 0; i < values.size() && problem_.ok(); ++i) {
      const double v = static_cast<double>(values[i]);
      if (!std::isfinite(v) || std::abs(v) > kMaxFbxCurveTravel) {
        problem_ = make_error(ErrorCode::kCorruptData, where + " has key value " + number(v) +
                                                           " at key " + std::to_string(i) +
                                                           ": not a motion (the file is corrupt)");
        return;
      }
      if (i > 0) travel_ += std::abs(v - static_cast<double>(values[i - 1]));
    }
    if (problem_.ok() && travel_ > kMaxFbxCurveTravel) {
      problem_ = make_error(ErrorCode::kCorruptData,
                            "the animation curves change by " + number(travel_) + " in total by " +
                                where + ", more than any capture (limit " +
                                number(kMaxFbxCurveTravel) + "): the file is corrupt");
    }
  }
  void fail(Error error) {
    if (problem_.ok()) problem_ = std::move(error);
  }
  const Status& verdict() const { return problem_; }

 private:
  double travel_ = 0.0;
  Status problem_;
};

template <typename T>
T load(const std::byte* at) {
  T v;
  std::memcpy(&v, at, sizeof v);  // FBX is little-endian, as every platform the tools run on
  return v;
}

// Walks the node records; a record it cannot follow ends the walk (Assimp will report it).
class BinaryWalk {
 public:
  BinaryWalk(std::span<const std::byte> bytes, uint32_t version, CurveTally& tally)
      : bytes_(bytes), wide_(version >= 7500), tally_(tally) {}

  void nodes(size_t at, size_t end, int depth, std::string_view parent) {
    if (depth > kMaxDepth) return;
    const size_t header = wide_ ? 25 : 13;
    while (at + header <= end && tally_.verdict().ok()) {
      const uint64_t node_end = field(at, 0), property_bytes = field(at, 2);
      const size_t name_length = static_cast<size_t>(bytes_[at + header - 1]);
      if (node_end == 0) return;  // the null record closing a list
      const size_t properties = at + header + name_length;
      if (node_end <= at || node_end > end || properties > node_end ||
          property_bytes > node_end - properties) {
        return;
      }
      const std::string_view name(reinterpret_cast<const char*>(bytes_.data() + at + header),
                                  name_length);
      if (name == "KeyValueFloat" && parent == "AnimationCurve") {
        curve(properties, properties + static_cast<size_t>(property_bytes));
      }
      nodes(properties + static_cast<size_t>(property_bytes), static_cast<size_t>(node_end),
            depth + 1, name);
      at = static_cast<size_t>(node_end);
    }
  }

 private:
  // Field i of the record at `at`: end offset, property count, property bytes.
  uint64_t field(size_t at, int i) const {
    const std::byte* p = bytes_.data() + at;
    return wide_ ? load<uint64_t>(p + 8 * i) : load<uint32_t>(p + 4 * i);
  }

  // The KeyValueFloat array: its first property, 'f' (float) or 'd' (double).
  void curve(size_t at, size_t end) {
    if (at + 13 > end) return;
    const char type = static_cast<char>(bytes_[at]);
    if (type != 'f' && type != 'd') return;
    const uint64_t count = load<uint32_t>(bytes_.data() + at + 1);
    const uint32_t encoding = load<uint32_t>(bytes_.data() + at + 5);
    const uint32_t stored = load<uint32_t>(bytes_.data() + at + 9);
    const size_t data = at + 13;
    if (stored > end - data) return;
    const uint64_t element = type == 'f' ? 4 : 8;
    const uint64_t bytes = count * element;
    const std::string where = "AnimationCurve KeyValueFloat at byte " + std::to_string(at);
    if (encoding == 0) {
      if (bytes != stored) return;
      values(type, bytes_.subspan(data, stored), where);
      return;
    }
    if (encoding != 1) return;
    if (static_cast<double>(bytes) > kZlibMaxRatio * static_cast<double>(stored) + 64.0 ||
        bytes > kMaxArrayBytes) {
      tally_.fail(make_error(ErrorCode::kCorruptData,
                             where + " declares " + std::to_string(count) + " values in " +
                                 std::to_string(stored) +
                                 " compressed bytes, more than zlib can inflate: the file is "
                                 "corrupt"));
      return;
    }
    std::vector<std::byte> inflated(static_cast<size_t>(bytes));
    uLongf length = static_cast<uLongf>(bytes);
    const int z = uncompress(reinterpret_cast<Bytef*>(inflated.data()), &length,
                             reinterpret_cast<const Bytef*>(bytes_.data() + data), stored);
    if (z != Z_OK || length != bytes) return;
    values(type, inflated, where);
  }

  void values(char type, std::span<const std::byte> raw, const std::string& where) {
    if (type == 'f') {
      std::vector<float> v(raw.size() / 4);
      std::memcpy(v.data(), raw.data(), v.size() * 4);
      tally_.add(std::span<const float>(v), where);
    } else {
      std::vector<double> v(raw.size() / 8);
      std::memcpy(v.data(), raw.data(), v.size() * 8);
      tally_.add(std::span<const double>(v), where);
    }
  }

 private:
  std::span<const std::byte> bytes_;
  bool wide_;
  CurveTally& tally_;
};

// The ASCII format: "KeyValueFloat: *N {\n a: v,v,...\n}".
void ascii_curves(std::string_view text, CurveTally& tally) {
  constexpr std::string_view kTag = "KeyValueFloat:";
  for (size_t at = text.find(kTag); at != std::string_view::npos && tally.verdict().ok();
       at = text.find(kTag, at + kTag.size())) {
    const size_t open = text.find('{', at);
    const size_t a = open == std::string_view::npos ? open : text.find("a:", open);
    const size_t close = a == std::string_view::npos ? a : text.find('}', a);
    if (close == std::string_view::npos) return;
    std::vector<double> values;
    const char* p = text.data() + a + 2;
    const char* stop = text.data() + close;
    while (p < stop) {
      while (p < stop && (*p == ',' || *p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
      if (p >= stop) break;
      double v = 0.0;
      const auto [next, ec] = std::from_chars(p, stop, v);
      if (ec != std::errc()) break;  // not a number: Assimp's parser reports it
      values.push_back(v);
      p = next;
    }
    tally.add(std::span<const double>(values),
              "AnimationCurve KeyValueFloat at byte " + std::to_string(at));
  }
}

}  // namespace

Status screen_fbx_curves(std::span<const std::byte> bytes) {
  CurveTally tally;
  const bool binary = bytes.size() >= kHeaderBytes &&
                      std::memcmp(bytes.data(), kBinaryMagic.data(), kBinaryMagic.size()) == 0;
  if (binary) {
    BinaryWalk walk(bytes, load<uint32_t>(bytes.data() + 23), tally);
    walk.nodes(kHeaderBytes, bytes.size(), 0, "");
  } else {
    ascii_curves(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                 tally);
  }
  return tally.verdict();
}

}  // namespace flinch::tools
