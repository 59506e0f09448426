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

#include "editor_tools/lib/common/cli.h"
#include "editor_tools/lib/common/file_io.h"
#include "editor_tools/lib/import/start_state.h"
#include "editor_tools/lib/quality/transition_metrics.h"
#include "editor_tools/lib/render/filmstrip.h"
#include "runtime/io/library_archive.h"
#include "runtime/synthesis/transition.h"

namespace flinch::tools {
namespace {

namespace cli = flinch::tools::cli;

constexpr float kFps = 60.0f;

struct Args {
  std::string library, clip, from = "idle", output;
  float start = 0.0f;
  float apex_at = -1.0f;
};

// A finite number of seconds from option `name`; a UsageError naming it otherwise.
float seconds(const cxxopts::ParseResult& args, const std::string& name, float fallback) {
  if (!args.count(name)) return fallback;
  const float v = args[name].as<float>();
  if (!std::isfinite(v)) throw cli::UsageError("--" + name + " must be a finite number of seconds");
  return v;
}

Args parse(const cxxopts::ParseResult& args) {
  Args a;
  a.library = cli::required(args, "library");
  a.clip = cli::required(args, "clip");
  a.output = cli::required(args, "output");
  a.from = args["from"].as<std::string>();
  a.start = seconds(args, "start", 0.0f);
  a.apex_at = seconds(args, "apex-at", -1.0f);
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
  namespace cli = flinch::tools::cli;
  cxxopts::Options options = cli::make_options(
      "flinch-synth",
      "Synthesise the transition from a start state into one clip and draw it beside the naive "
      "blend, with the quality measures of both");
  // clang-format off
  options.add_options()
      ("library", "the clip library (.flib)", cxxopts::value<std::string>(), "FILE")
      ("clip", "the clip to transition into, by name", cxxopts::value<std::string>(), "NAME")
      ("from", "start state: the library's idle, or a captured stance (a mocap file)",
       cxxopts::value<std::string>()->default_value("idle"), "idle|FILE")
      ("start", "time in the start state where the transition begins [s]",
       cxxopts::value<float>(), "S")
      ("apex-at", "retime the clip so its apex falls this long after the start [s]",
       cxxopts::value<float>(), "S")
      ("o,output", "the filmstrip to write (.png)", cxxopts::value<std::string>(), "FILE");
  // clang-format on
  return cli::run(options, argc, argv, [](const cxxopts::ParseResult& args) {
    return flinch::tools::run(flinch::tools::parse(args));
  });
}
