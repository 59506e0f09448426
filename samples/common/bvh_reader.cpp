// SPDX-License-Identifier: MIT
#include "common/bvh_reader.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

namespace sample_files {
namespace {

// Tokens with the line each starts on, for messages.
struct Tokens {
  std::vector<std::string> words;
  std::vector<int> lines;
  size_t next = 0;

  bool done() const { return next >= words.size(); }
  int line() const {
    return next < lines.size() ? lines[next] : (lines.empty() ? 0 : lines.back());
  }
  const std::string& peek() const {
    static const std::string kEnd;
    return done() ? kEnd : words[next];
  }
  std::string take() { return done() ? std::string() : words[next++]; }
};

Tokens tokenize(const std::string& text) {
  Tokens t;
  int line = 1;
  std::string word;
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      if (!word.empty()) {
        t.words.push_back(word);
        t.lines.push_back(line);
        word.clear();
      }
      if (c == '\n') ++line;
    } else {
      word.push_back(c);
    }
  }
  if (!word.empty()) {
    t.words.push_back(word);
    t.lines.push_back(line);
  }
  return t;
}

bool number(Tokens& t, float& out, std::string& error, const char* what) {
  const int line = t.line();
  const std::string w = t.take();
  char* end = nullptr;
  out = std::strtof(w.c_str(), &end);
  if (w.empty() || end == w.c_str() || *end != '\0' || !std::isfinite(out)) {
    error = "line " + std::to_string(line) + ": " + what + " is '" + w + "', not a finite number";
    return false;
  }
  return true;
}

bool expect(Tokens& t, const char* word, std::string& error) {
  const int line = t.line();
  const std::string w = t.take();
  if (w != word) {
    error = "line " + std::to_string(line) + ": expected '" + word + "', found '" +
            (w.empty() ? "end of file" : w) + "'";
    return false;
  }
  return true;
}

enum class Channel { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

struct Reader {
  Tokens t;
  float scale = 1.0f;
  MocapClip* out = nullptr;
  std::vector<std::vector<Channel>> channels;  // per joint
  std::string error;

  bool joint(int parent) {
    const int line = t.line();
    std::string name = t.take();
    if (name.empty()) return fail(line, "a joint has no name");
    const int index = out->skeleton.joint_count();
    if (index >= 1024) return fail(line, "more than 1024 joints");
    out->skeleton.names.push_back(name);
    out->skeleton.parents.push_back(parent);
    out->skeleton.bind_local.push_back({});
    channels.emplace_back();
    if (!expect(t, "{", error)) return false;
    if (!expect(t, "OFFSET", error)) return false;
    Vec3& offset = out->skeleton.bind_local.back().translation;
    if (!number(t, offset.x, error, "OFFSET x") || !number(t, offset.y, error, "OFFSET y") ||
        !number(t, offset.z, error, "OFFSET z")) {
      return false;
    }
    offset = scale * offset;
    if (t.peek() == "CHANNELS") {
      t.take();
      float count = 0.0f;
      if (!number(t, count, error, "CHANNELS count")) return false;
      if (count < 0.0f || count > 6.0f || count != std::floor(count)) {
        return fail(t.line(), "joint '" + name + "' has " + std::to_string(count) + " channels");
      }
      for (int c = 0; c < static_cast<int>(count); ++c) {
        const int channel_line = t.line();
        const std::string w = t.take();
        Channel ch;
        if (w == "Xposition")
          ch = Channel::kXpos;
        else if (w == "Yposition")
          ch = Channel::kYpos;
        else if (w == "Zposition")
          ch = Channel::kZpos;
        else if (w == "Xrotation")
          ch = Channel::kXrot;
        else if (w == "Yrotation")
          ch = Channel::kYrot;
        else if (w == "Zrotation")
          ch = Channel::kZrot;
        else
          return fail(channel_line, "unknown channel '" + w + "'");
        channels[static_cast<size_t>(index)].push_back(ch);
      }
    }
    while (!t.done() && t.peek() != "}") {
      const int child_line = t.line();
      const std::string w = t.take();
      if (w == "JOINT") {
        if (!joint(index)) return false;
      } else if (w == "End") {
        // An end site: an offset only, no joint of the animation.
        if (!expect(t, "Site", error) || !expect(t, "{", error) || !expect(t, "OFFSET", error)) {
          return false;
        }
        float ignored = 0.0f;
        for (int k = 0; k < 3; ++k) {
          if (!number(t, ignored, error, "End Site OFFSET")) return false;
        }
        if (!expect(t, "}", error)) return false;
      } else {
        return fail(child_line, "expected JOINT, End Site or '}', found '" + w + "'");
      }
    }
    return expect(t, "}", error);
  }

  bool motion() {
    if (!expect(t, "MOTION", error) || !expect(t, "Frames:", error)) return false;
    float frames = 0.0f;
    if (!number(t, frames, error, "Frames")) return false;
    if (frames < 1.0f || frames > 1e6f || frames != std::floor(frames)) {
      return fail(t.line(), "the frame count " + std::to_string(frames) + " is not 1..1000000");
    }
    if (!expect(t, "Frame", error) || !expect(t, "Time:", error)) return false;
    float frame_time = 0.0f;
    if (!number(t, frame_time, error, "Frame Time")) return false;
    if (!(frame_time > 1e-4f && frame_time < 1.0f)) {
      return fail(t.line(), "the frame time " + std::to_string(frame_time) + " s is not 0.0001..1");
    }
    out->frame_rate = 1.0f / frame_time;
    const auto n = static_cast<size_t>(frames);
    out->frames.assign(n, out->skeleton.bind_local);
    for (size_t f = 0; f < n; ++f) {
      for (size_t j = 0; j < channels.size(); ++j) {
        Rigid& local = out->frames[f][j];
        Quat rotation;
        for (Channel ch : channels[j]) {
          float v = 0.0f;
          if (!number(t, v, error, "a channel value")) {
            error += " (frame " + std::to_string(f) + ", joint '" + out->skeleton.names[j] + "')";
            return false;
          }
          const float half = 0.5f * v * std::numbers::pi_v<float> / 180.0f;
          const float s = std::sin(half);
          const float c = std::cos(half);
          switch (ch) {
            case Channel::kXpos:
              local.translation.x = scale * v;
              break;
            case Channel::kYpos:
              local.translation.y = scale * v;
              break;
            case Channel::kZpos:
              local.translation.z = scale * v;
              break;
            // Channels compose in their listed order (the BVH convention: R = R1 R2 R3).
            case Channel::kXrot:
              rotation = rotation * Quat{s, 0.0f, 0.0f, c};
              break;
            case Channel::kYrot:
              rotation = rotation * Quat{0.0f, s, 0.0f, c};
              break;
            case Channel::kZrot:
              rotation = rotation * Quat{0.0f, 0.0f, s, c};
              break;
          }
        }
        local.rotation = normalized(rotation);
      }
    }
    return true;
  }

  bool fail(int line, const std::string& what) {
    error = "line " + std::to_string(line) + ": " + what;
    return false;
  }
};

}  // namespace

bool read_bvh(const std::string& text, float metres_per_unit, MocapClip& out, std::string& error) {
  Reader r;
  r.t = tokenize(text);
  r.scale = metres_per_unit;
  MocapClip clip;
  r.out = &clip;
  if (!expect(r.t, "HIERARCHY", r.error) || !expect(r.t, "ROOT", r.error) || !r.joint(-1) ||
      !r.motion()) {
    error = "BVH: " + r.error;
    return false;
  }
  out = std::move(clip);
  return true;
}

bool read_bvh_file(const std::string& path, float metres_per_unit, MocapClip& out,
                   std::string& error) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    error = "BVH: cannot open '" + path + "'";
    return false;
  }
  std::stringstream text;
  text << file.rdbuf();
  if (!read_bvh(text.str(), metres_per_unit, out, error)) {
    error = path + ": " + error;
    return false;
  }
  return true;
}

}  // namespace sample_files

namespace sample_files {

Rigid ground_placement(const Rigid& root) {
  const Vec3 forward = rotate(root.rotation, Vec3{0.0f, 0.0f, 1.0f});
  const float yaw = std::atan2(forward.x, forward.z);
  Rigid out;
  out.rotation = Quat{0.0f, std::sin(0.5f * yaw), 0.0f, std::cos(0.5f * yaw)};
  out.translation = Vec3{root.translation.x, 0.0f, root.translation.z};
  return out;
}

Rigid relative_to(const Rigid& placement, const Rigid& root) {
  const Quat inverse = conjugate(placement.rotation);
  return {normalized(inverse * root.rotation),
          rotate(inverse, root.translation - placement.translation)};
}

}  // namespace sample_files
