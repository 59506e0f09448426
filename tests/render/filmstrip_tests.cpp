// SPDX-License-Identifier: MIT
#if FLINCH_HAVE_TOOLS
#include "editor_tools/lib/render/filmstrip.h"

// cairo is a private dependency of libflinch_tools, so its include folder is not ours; the
// header is reached through its parent folder instead (it includes its siblings with quotes).
#include <cairo/cairo.h>
#include <doctest/doctest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "runtime/anim/humanoid.h"

namespace flinch::tools {
namespace {

namespace fs = std::filesystem;

Skeleton canonical() { return make_canonical_skeleton(default_canonical_offsets()).value(); }

Quat about(const Vec3& axis, float angle) { return Quat(Eigen::AngleAxisf(angle, axis)); }

// Arms down, the spine and chest bending forward to `bend` radians at the middle frame and back;
// the pelvis moves along +X at `slide` m/s, so with slide > 0 both feet slide.
RawClip bending_clip(int frames, float bend, float slide) {
  const Skeleton s = canonical();
  RawClip c;
  c.name = "trunk/front duck:1";
  c.tags.region = Region::kTrunk;
  c.tags.direction = Direction::kFront;
  c.tags.intensity = Intensity::kMild;
  c.tags.action = "duck";
  c.tags.apex_time = 0.5f * static_cast<float>(frames - 1) / c.frame_rate;
  for (int f = 0; f < frames; ++f) {
    const float u = static_cast<float>(f) / static_cast<float>(frames - 1);
    const float a = bend * std::sin(3.14159265f * u);
    const float t = static_cast<float>(f) / c.frame_rate;
    c.root_translations.push_back(s.bind_local(0).translation + Vec3(slide * t, 0.0f, 0.0f));
    for (Role r : all_roles()) {
      Quat q = Quat::Identity();
      if (r == Role::kSpine || r == Role::kChest) q = about(kAxisLeft, 0.5f * a);
      if (r == Role::kUpperArmL) q = about(kForward, -1.35f);
      if (r == Role::kUpperArmR) q = about(kForward, 1.35f);
      c.rotations.push_back(q);
    }
  }
  return c;
}

Clip build(const RawClip& raw) { return Clip::build(raw, kRoleCount).value(); }

// One folder per process, so that two builds' tests running at once do not share files.
fs::path temp_dir() {
  const fs::path dir =
      fs::temp_directory_path() / ("flinch_render_tests_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::vector<unsigned char> file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

uint32_t big_endian(const std::vector<unsigned char>& b, size_t at) {
  return (uint32_t{b[at]} << 24) | (uint32_t{b[at + 1]} << 16) | (uint32_t{b[at + 2]} << 8) |
         uint32_t{b[at + 3]};
}

// Width and height from the IHDR chunk, which a PNG must start with after its signature.
std::array<uint32_t, 2> png_size(const fs::path& p) {
  const std::vector<unsigned char> b = file_bytes(p);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  REQUIRE(b.size() > 24);
  REQUIRE(std::memcmp(b.data(), signature, 8) == 0);
  REQUIRE(std::memcmp(b.data() + 12, "IHDR", 4) == 0);
  return {big_endian(b, 16), big_endian(b, 20)};
}

// The PNG decoded back, pixel colours as 0xRRGGBB.
struct Image {
  int width = 0, height = 0;
  std::vector<uint32_t> pixels;
  uint32_t at(int x, int y) const { return pixels[static_cast<size_t>(y * width + x)]; }
};

Image load(const fs::path& p) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(p.string().c_str());
  REQUIRE(cairo_surface_status(s) == CAIRO_STATUS_SUCCESS);
  Image img{cairo_image_surface_get_width(s), cairo_image_surface_get_height(s), {}};
  const unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      uint32_t v = 0;
      std::memcpy(&v, data + y * stride + 4 * x, 4);
      img.pixels.push_back(v & 0xffffffu);
    }
  }
  cairo_surface_destroy(s);
  return img;
}

bool near_colour(uint32_t pixel, const Rgb& c) {
  auto channel = [](uint32_t v, int shift) { return static_cast<int>((v >> shift) & 0xffu); };
  auto expect = [](double x) { return static_cast<int>(std::lround(x * 255.0)); };
  return std::abs(channel(pixel, 16) - expect(c.r)) <= 2 &&
         std::abs(channel(pixel, 8) - expect(c.g)) <= 2 &&
         std::abs(channel(pixel, 0) - expect(c.b)) <= 2;
}

// Pixels of colour `c` below the title band (the legend there holds every colour).
int count_in_cells(const Image& img, const FilmstripStyle& style, const Rgb& c) {
  int n = 0;
  for (int y = style.title_height_px; y < img.height; ++y) {
    for (int x = style.label_width_px; x < img.width; ++x) n += near_colour(img.at(x, y), c);
  }
  return n;
}

}  // namespace

TEST_SUITE("render") {
  TEST_CASE("clip filmstrip is a PNG of two rows of frame_count cells") {
    const Skeleton s = canonical();
    const Clip clip = build(bending_clip(25, 0.9f, 0.0f));
    const FilmstripStyle style;
    const fs::path png = temp_dir() / "bend.png";
    fs::remove(png);
    REQUIRE(render_clip_filmstrip(s, clip, style, png).ok());
    const auto size = png_size(png);
    CHECK(size[0] == static_cast<uint32_t>(style.label_width_px + 8 * style.cell_width_px));
    CHECK(size[1] == static_cast<uint32_t>(style.title_height_px + 2 * style.cell_height_px));
    // The apex cell (one per row) has a 4 px highlight frame around its perimeter 2 (w + h):
    // about 8 (w + h) pixels per row, a little less at the corners; nothing else uses the colour.
    const int framed = count_in_cells(load(png), style, style.highlight);
    const int perimeter = 2 * (style.cell_width_px + style.cell_height_px);
    CHECK_MESSAGE(framed > 2 * 4 * perimeter * 9 / 10, "highlight pixels: ", framed);
    CHECK_MESSAGE(framed < 2 * 4 * perimeter * 11 / 10, "highlight pixels: ", framed);
  }

  TEST_CASE("the ground line is the documented pixel row of every cell") {
    const Skeleton s = canonical();
    FilmstripStyle style;
    style.frame_count = 5;
    const fs::path png = temp_dir() / "ground.png";
    REQUIRE(render_clip_filmstrip(s, build(bending_clip(25, 0.9f, 0.0f)), style, png).ok());
    const Image img = load(png);
    for (int row = 0; row < 2; ++row) {
      const int ground =
          style.title_height_px + (row + 1) * style.cell_height_px - style.ground_margin_px;
      // The figure stands in the middle of each cell; its sides show the bare line (clear of
      // the thicker frame of the apex cell).
      int on_line = 0, checked = 0;
      for (int cell = 0; cell < style.frame_count; ++cell) {
        const int x0 = style.label_width_px + cell * style.cell_width_px;
        for (int dx = 6; dx < 24; ++dx) {
          for (int x : {x0 + dx, x0 + style.cell_width_px - 1 - dx}) {
            on_line += near_colour(img.at(x, ground), style.ground);
            on_line += near_colour(img.at(x, ground + 1), style.ground);
            checked += 2;
          }
        }
      }
      CHECK(on_line == checked);
      const int x = style.label_width_px + 6;
      CHECK(near_colour(img.at(x, ground + 2), style.ground) == false);
      CHECK(near_colour(img.at(x, ground - 1), style.background));
    }
  }

  TEST_CASE("still feet are marked planted, sliding feet are not") {
    const Skeleton s = canonical();
    const FilmstripStyle style;
    const fs::path still = temp_dir() / "still.png";
    const fs::path sliding = temp_dir() / "sliding.png";
    REQUIRE(render_clip_filmstrip(s, build(bending_clip(25, 0.5f, 0.0f)), style, still).ok());
    REQUIRE(render_clip_filmstrip(s, build(bending_clip(25, 0.5f, 0.3f)), style, sliding).ok());
    const Image a = load(still);
    const Image b = load(sliding);
    CHECK(count_in_cells(a, style, style.planted) > 100);
    CHECK(count_in_cells(a, style, style.sliding) < count_in_cells(b, style, style.sliding));
    CHECK(count_in_cells(b, style, style.planted) == 0);
  }

  TEST_CASE("pose and comparison filmstrips draw markers and one row per view per sequence") {
    const Skeleton s = canonical();
    const Clip clip = build(bending_clip(13, 0.6f, 0.0f));
    std::vector<Pose> poses;
    std::vector<float> times;
    std::vector<PoseMarker> balls;
    for (int f = 0; f < clip.frame_count(); ++f) {
      clip.frame_pose(f, poses.emplace_back(kRoleCount));
      times.push_back(static_cast<float>(f) / clip.frame_rate());
      balls.push_back({Vec3(0.0f, 1.5f, 1.2f - 0.1f * static_cast<float>(f)), 0.11f});
    }
    FilmstripStyle style;
    style.frame_count = 4;
    style.title = "throw";
    const fs::path one = temp_dir() / "throw.png";
    REQUIRE(render_pose_filmstrip(s, poses, times, style, one, balls).ok());
    CHECK(count_in_cells(load(one), style, style.marker) > 50);
    const fs::path two = temp_dir() / "compare.png";
    const PoseSequence naive{"", poses, times, {}};
    const PoseSequence ours{"", poses, times, balls};
    REQUIRE(render_comparison_filmstrip(s, naive, ours, style, two).ok());
    CHECK(png_size(two)[1] ==
          static_cast<uint32_t>(style.title_height_px + 4 * style.cell_height_px));
  }

  TEST_CASE("library overview has a cell per clip") {
    RawLibrary raw{canonical().to_raw(), {}};
    for (int i = 0; i < 3; ++i) {
      raw.clips.push_back(bending_clip(20, 0.3f * static_cast<float>(i + 1), 0.0f));
      raw.clips.back().name = "clip_" + std::to_string(i);
    }
    const Library lib = Library::build(raw).value();
    const fs::path png = temp_dir() / "overview.png";
    REQUIRE(render_library_overview(lib, png, 2).ok());
    const auto size = png_size(png);
    CHECK(size[0] == 2u * 160u);
    CHECK(size[1] > 2u * 200u);
  }

  TEST_CASE("unsafe clip names are sanitised") {
    CHECK(sanitize_file_name("trunk/front duck:1") == "trunk_front_duck_1");
    CHECK(sanitize_file_name("../etc") == "_._etc");
    CHECK(sanitize_file_name("a\\b*?") == "a_b__");
    CHECK(sanitize_file_name("") == "_");
    CHECK(sanitize_file_name("head_left-2.v1") == "head_left-2.v1");
  }

  TEST_CASE("bad input and unwritable paths are refused with an error naming them") {
    const Skeleton s = canonical();
    const Clip clip = build(bending_clip(10, 0.5f, 0.0f));
    const fs::path blocker = temp_dir() / "not_a_folder";
    std::ofstream(blocker) << "x";
    const fs::path png = blocker / "out.png";
    const Status st = render_clip_filmstrip(s, clip, FilmstripStyle{}, png);
    REQUIRE(!st.ok());
    CHECK(st.error().message.find(png.string()) != std::string::npos);

    const std::vector<Pose> none;
    const std::vector<float> no_times;
    CHECK(!render_pose_filmstrip(s, none, no_times, FilmstripStyle{}, temp_dir() / "x.png").ok());
    const std::vector<Pose> one(1, Pose(kRoleCount));
    CHECK(!render_pose_filmstrip(s, one, no_times, FilmstripStyle{}, temp_dir() / "x.png").ok());
    std::vector<Pose> bad(1, Pose(kRoleCount));
    bad[0].root_translation.y() = std::nanf("");
    const std::vector<float> zero(1, 0.0f);
    CHECK(!render_pose_filmstrip(s, bad, zero, FilmstripStyle{}, temp_dir() / "x.png").ok());
    FilmstripStyle no_views;
    no_views.front_view = no_views.side_view = false;
    CHECK(!render_clip_filmstrip(s, clip, no_views, temp_dir() / "x.png").ok());
  }
}

}  // namespace flinch::tools
#endif  // FLINCH_HAVE_TOOLS
