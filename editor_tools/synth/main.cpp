// SPDX-License-Identifier: MIT
// flinch-synth: synthesise the transition from a start state into one clip of a library and
// render it as a filmstrip beside the naive blend (root-aligned slerp, no balance step), with
// the quality measures of both, so that a person can see what the balance adjustment buys.
//
//   flinch-synth --library assets/default.flib --clip side_step_legs_left_mild
//                [--from idle|<mocap file>] [--start 0.0] [--apex-at 0.5] -o out.png
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/import/start_state.h"
#include "editor_tools/lib/quality/transition_metrics.h"
#include "editor_tools/lib/render/filmstrip.h"
#include "runtime/io/library_archive.h"
#include "runtime/synthesis/transition.h"

namespace flinch::tools {
namespace {

constexpr float kFps = 60.0f;

struct Args {
  std::string library, clip, from = "idle", output;
  float start = 0.0f;
  float apex_at = -1.0f;
};

int usage(const char* why) {
  if (why != nullptr) std::fprintf(stderr, "flinch-synth: %s\n", why);
  std::fprintf(
      stderr,
      "usage: flinch-synth --library <file.flib> --clip <name> [--from idle|<mocap file>]\n"
      "                    [--start <s>] [--apex-at <s>] -o <file.png>\n"
      "  --from     start state: the library's idle (default) or a captured stance\n"
      "  --start    time in the start state where the transition begins [s]\n"
      "  --apex-at  retime the clip so its apex falls this long after the start [s]\n");
  return 2;
}

std::optional<float> number(const char* text) {
  char* end = nullptr;
  const float v = std::strtof(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<Args> parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) return std::nullopt;
    const char* value = argv[++i];
    if (flag == "--library") {
      a.library = value;
    } else if (flag == "--clip") {
      a.clip = value;
    } else if (flag == "--from") {
      a.from = value;
    } else if (flag == "-o" || flag == "--output") {
      a.output = value;
    } else if (flag == "--start" || flag == "--apex-at") {
      const auto v = number(value);
      if (!v) return std::nullopt;
      (flag == "--start" ? a.start : a.apex_at) = *v;
    } else {
      return std::nullopt;
    }
  }
  if (a.library.empty() || a.clip.empty() || a.output.empty()) return std::nullopt;
  return a;
}

void print_quality(const char* label, const TransitionQuality& q) {
  std::printf(
      "  %-6s support skate %5.1f mm  other skate %5.1f mm  penetration %5.1f mm  "
      "COM outside support %5.1f cm\n",
      label, 1000.0 * static_cast<double>(q.support_skate_m),
      1000.0 * static_cast<double>(q.other_skate_m), 1000.0 * static_cast<double>(q.penetration_m),
      100.0 * static_cast<double>(q.com_outside_m));
}

int run(const Args& a) {
  auto bytes = read_file_bytes(a.library);
  if (!bytes.ok())
    return std::fprintf(stderr, "flinch-synth: %s\n", bytes.error().message.c_str()), 1;
  auto library = load_library(*bytes);
  if (!library.ok()) {
    std::fprintf(stderr, "flinch-synth: %s: %s\n", a.library.c_str(),
                 library.error().message.c_str());
    return 1;
  }
  const Skeleton& skeleton = library->skeleton();
  const Clip* example = nullptr;
  for (const Clip& c : library->clips()) {
    if (c.name() == a.clip) example = &c;
  }
  if (example == nullptr) {
    std::fprintf(stderr, "flinch-synth: %s has no clip '%s'\n", a.library.c_str(), a.clip.c_str());
    return 1;
  }
  std::optional<Clip> captured;
  const Clip* source = library->idle_index() >= 0 ? &library->clip(library->idle_index()) : nullptr;
  if (a.from != "idle") {
    auto raw = import_start_state(a.from, skeleton, "start");
    if (!raw.ok())
      return std::fprintf(stderr, "flinch-synth: %s\n", raw.error().message.c_str()), 1;
    auto clip = Clip::build(*raw, skeleton.joint_count());
    if (!clip.ok())
      return std::fprintf(stderr, "flinch-synth: %s\n", clip.error().message.c_str()), 1;
    captured.emplace(std::move(clip).value());
    source = &*captured;
  }
  if (source == nullptr) {
    std::fprintf(stderr, "flinch-synth: %s has no idle to start from\n", a.library.c_str());
    return 1;
  }
  auto body = BodyModel::build(skeleton);
  if (!body.ok())
    return std::fprintf(stderr, "flinch-synth: %s\n", body.error().message.c_str()), 1;
  const SynthesisRig rig{&skeleton, &*body};
  const ClipPlayback from{source, a.start, 1.0f, Transform::identity()};
  TransitionTiming timing;
  timing.apex_at = a.apex_at;
  SynthesisScratch scratch(skeleton.joint_count());
  auto tr = Transition::plan(rig, from, *example, 0.0f, timing, scratch);
  if (!tr.ok()) return std::fprintf(stderr, "flinch-synth: %s\n", tr.error().message.c_str()), 1;

  // Through the blend and a little past the apex.
  const float until = std::max(tr->blend_end(), tr->apex_time()) + 0.2f;
  std::vector<Pose> ours, naive;
  std::vector<float> times;
  Pose pose(skeleton.joint_count());
  for (int f = 0; static_cast<float>(f) / kFps <= until; ++f) {
    const float t = static_cast<float>(f) / kFps;
    tr->evaluate(t, scratch, pose);
    ours.push_back(pose);
    naive_blend(rig, from, *example, 0.0f, timing, t, scratch, pose);
    naive.push_back(pose);
    times.push_back(t);
  }
  FilmstripStyle style;
  style.title = "transition into " + a.clip + " from " + (a.from == "idle" ? "the idle" : a.from);
  char subtitle[256];
  std::snprintf(subtitle, sizeof subtitle,
                "support foot %s, balance %.2f s, blend to %.2f s, time scale %.2f, apex at %.2f s",
                tr->support().side == 0 ? "left" : "right", static_cast<double>(tr->blend_start()),
                static_cast<double>(tr->blend_end()), static_cast<double>(tr->time_scale()),
                static_cast<double>(tr->apex_time()));
  style.subtitle = subtitle;
  style.highlight_time = tr->apex_time();
  const PoseSequence naive_rows{"naive", naive, times, {}};
  const PoseSequence our_rows{"ours", ours, times, {}};
  if (Status s = render_comparison_filmstrip(skeleton, naive_rows, our_rows, style, a.output);
      !s.ok()) {
    std::fprintf(stderr, "flinch-synth: %s\n", s.error().message.c_str());
    return 1;
  }
  const SoleModel sole = sole_model_for(skeleton);
  const int none[] = {0};
  std::printf("%s\n%s\n", style.title.c_str(), subtitle);
  print_quality("ours", measure_transition(*body, sole, model_frames(skeleton, ours), 1.0f / kFps,
                                           tr->support().side, none));
  print_quality("naive", measure_transition(*body, sole, model_frames(skeleton, naive), 1.0f / kFps,
                                            tr->support().side, none));
  std::printf("wrote %s\n", a.output.c_str());
  return 0;
}

}  // namespace
}  // namespace flinch::tools

int main(int argc, char** argv) {
  const auto args = flinch::tools::parse(argc, argv);
  if (!args) return flinch::tools::usage(argc > 1 ? "bad arguments" : nullptr);
  return flinch::tools::run(*args);
}
