// SPDX-License-Identifier: MIT
// .flib version 1, in the archive layout of runtime/io/archive.h:
//
//   "SKEL" (exactly one, first): joint count u32; per joint: name string, parent i32,
//          bind rotation quat (x, y, z, w), bind translation vec3.
//   "CLIP" (one per clip, in library order): name string, frame rate f32, flags u32 (bit 0:
//          looping; other bits must be 0), frame count u32, tags (region u8, direction u8,
//          intensity u8, action string, apex time f32, ends_at_stance bool, is_idle bool), then
//          frame count root translations (vec3), then frame count × joint count rotations (quat),
//          frame-major.
//
// Version 1 has no optional chunks, so any other tag is refused: silently skipping data we do
// not understand would load a library that is not the one that was baked. A later version that
// adds optional chunks will say so here and in LibraryFormatVersion.
#include "runtime/io/library_archive.h"

#include <array>
#include <cstdio>

#include "runtime/io/archive.h"

namespace flinch {
namespace {

constexpr FourCC kMagic("FLIB");
constexpr FourCC kSkeletonTag("SKEL");
constexpr FourCC kClipTag("CLIP");
constexpr std::array<FourCC, 2> kKnownTags = {kSkeletonTag, kClipTag};

constexpr uint32_t kClipLooping = 1u << 0;
constexpr size_t kVec3Bytes = 12;
constexpr size_t kQuatBytes = 16;
// Smallest joint record: an empty name (its u32 length), parent, rotation, translation.
constexpr size_t kMinJointBytes = 4 + 4 + kQuatBytes + kVec3Bytes;

Error with_prefix(const Error& e) {
  // Library::build reports a rule broken by caller data (kInvalidArgument); coming from a file,
  // the same fault is corrupt data.
  const ErrorCode code = e.code == ErrorCode::kInvalidArgument ? ErrorCode::kCorruptData : e.code;
  return make_error(code, "library archive: " + e.message);
}

Result<ArchiveReader> open_archive(std::span<const std::byte> bytes) {
  auto reader = ArchiveReader::open(bytes, kMagic, kLibraryVersionsRead);
  if (!reader.ok()) return with_prefix(reader.error());
  return reader;
}

// ---- writing ------------------------------------------------------------------------------------

void write_skeleton(ArchiveWriter& w, const Skeleton& skeleton) {
  w.begin_chunk(kSkeletonTag);
  w.put_u32(static_cast<uint32_t>(skeleton.joint_count()));
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    w.put_string(skeleton.name(j));
    w.put_i32(skeleton.parent(j));
    w.put_quat(skeleton.bind_local(j).rotation);
    w.put_vec3(skeleton.bind_local(j).translation);
  }
  w.end_chunk();
}

void write_tags(ArchiveWriter& w, const ClipTags& tags) {
  w.put_u8(static_cast<uint8_t>(tags.region));
  w.put_u8(static_cast<uint8_t>(tags.direction));
  w.put_u8(static_cast<uint8_t>(tags.intensity));
  w.put_string(tags.action);
  w.put_f32(tags.apex_time);
  w.put_bool(tags.ends_at_stance);
  w.put_bool(tags.is_idle);
}

void write_clip(ArchiveWriter& w, const Clip& clip) {
  w.begin_chunk(kClipTag);
  w.put_string(clip.name());
  w.put_f32(clip.frame_rate());
  w.put_u32(clip.looping() ? kClipLooping : 0u);
  w.put_u32(static_cast<uint32_t>(clip.frame_count()));
  write_tags(w, clip.tags());
  for (int f = 0; f < clip.frame_count(); ++f) w.put_vec3(clip.root_translation(f));
  for (int f = 0; f < clip.frame_count(); ++f) {
    for (const Quat& q : clip.frame_rotations(f)) w.put_quat(q);
  }
  w.end_chunk();
}

// ---- reading ------------------------------------------------------------------------------------
// Each reader fills raw data and returns false on the first bad field; the cursor holds the error.

bool read_joint(ChunkCursor& c, RawSkeleton& skeleton) {
  std::string name;
  int32_t parent = 0;
  Transform bind;
  if (!(c.get_string(name, "joint name") && c.get_i32(parent, "joint parent") &&
        c.get_quat(bind.rotation, "joint bind rotation") &&
        c.get_vec3(bind.translation, "joint bind translation"))) {
    return false;
  }
  skeleton.names.push_back(std::move(name));
  skeleton.parents.push_back(parent);
  skeleton.bind_local.push_back(bind);
  return true;
}

bool read_skeleton(ChunkCursor& c, RawSkeleton& skeleton) {
  uint32_t joint_count = 0;
  if (!c.get_count(joint_count, kMinJointBytes, "joint count")) return false;
  skeleton.names.reserve(joint_count);
  skeleton.parents.reserve(joint_count);
  skeleton.bind_local.reserve(joint_count);
  for (uint32_t j = 0; j < joint_count; ++j) {
    if (!read_joint(c, skeleton)) return false;
  }
  return c.expect_end();
}

bool read_tags(ChunkCursor& c, ClipTags& tags) {
  return c.get_enum(tags.region, kRegionCount, "region") &&
         c.get_enum(tags.direction, kDirectionCount, "direction") &&
         c.get_enum(tags.intensity, kIntensityCount, "intensity") &&
         c.get_string(tags.action, "action") && c.get_finite_f32(tags.apex_time, "apex time") &&
         c.get_bool(tags.ends_at_stance, "ends_at_stance") && c.get_bool(tags.is_idle, "is_idle");
}

bool read_clip_header(ChunkCursor& c, size_t joint_count, RawClip& clip, uint32_t& frames) {
  uint32_t flags = 0;
  if (!(c.get_string(clip.name, "clip name") &&
        c.get_finite_f32(clip.frame_rate, "clip frame rate") && c.get_u32(flags, "clip flags"))) {
    return false;
  }
  if ((flags & ~kClipLooping) != 0) {
    char text[16];
    std::snprintf(text, sizeof(text), "0x%08x", static_cast<unsigned>(flags & ~kClipLooping));
    return c.fail(std::string("unknown clip flags ") + text + " (version 1 defines only bit 0)");
  }
  clip.looping = (flags & kClipLooping) != 0;
  const size_t frame_bytes = kVec3Bytes + kQuatBytes * joint_count;
  return c.get_count(frames, frame_bytes, "clip frame count") && read_tags(c, clip.tags);
}

bool read_clip(ChunkCursor& c, size_t joint_count, RawClip& clip) {
  uint32_t frames = 0;
  if (!read_clip_header(c, joint_count, clip, frames)) return false;
  // get_count bounded frames × frame size by the chunk's bytes, so these sizes are safe.
  clip.root_translations.resize(frames);
  for (Vec3& p : clip.root_translations) {
    if (!c.get_vec3(p, "root translation")) return false;
  }
  clip.rotations.resize(static_cast<size_t>(frames) * joint_count);
  for (Quat& q : clip.rotations) {
    if (!c.get_quat(q, "rotation")) return false;
  }
  return c.expect_end();
}

Error chunk_order_error(const ArchiveChunk& chunk, std::string_view problem) {
  return make_error(ErrorCode::kCorruptData,
                    "byte " + std::to_string(chunk.offset - kChunkHeaderSize) + " (chunk " +
                        chunk.tag.to_string() + " #" + std::to_string(chunk.index) +
                        "): " + std::string(problem));
}

// The chunk order rules: exactly one SKEL, first (clips need its joint count), then clips.
Status check_chunk_order(const ArchiveReader& reader) {
  if (Status s = reader.refuse_unknown_tags(kKnownTags); !s) return s;
  const auto chunks = reader.chunks();
  if (chunks.empty()) {
    return make_error(ErrorCode::kCorruptData, "archive has no chunks; 'SKEL' must come first");
  }
  if (chunks.front().tag != kSkeletonTag) {
    return chunk_order_error(
        chunks.front(), "the first chunk must be 'SKEL', found " + chunks.front().tag.to_string());
  }
  for (const ArchiveChunk& chunk : chunks.subspan(1)) {
    if (chunk.tag == kSkeletonTag) return chunk_order_error(chunk, "a second 'SKEL' chunk");
  }
  return Status::success();
}

Result<RawLibrary> read_raw_library(const ArchiveReader& reader) {
  if (Status s = check_chunk_order(reader); !s) return s.error();
  RawLibrary raw;
  ChunkCursor skeleton_cursor(reader.chunks().front());
  if (!read_skeleton(skeleton_cursor, raw.skeleton)) return skeleton_cursor.error();
  const size_t joint_count = raw.skeleton.names.size();
  raw.clips.reserve(reader.chunks().size() - 1);
  for (const ArchiveChunk& chunk : reader.chunks().subspan(1)) {  // all clips: order was checked
    ChunkCursor cursor(chunk);
    RawClip& clip = raw.clips.emplace_back();
    if (!read_clip(cursor, joint_count, clip)) return cursor.error();
  }
  return raw;
}

}  // namespace

std::vector<std::byte> save_library(const Library& library) {
  ArchiveWriter w(kMagic, static_cast<uint32_t>(LibraryFormatVersion::kCurrent));
  write_skeleton(w, library.skeleton());
  for (const Clip& clip : library.clips()) write_clip(w, clip);
  return w.finish();
}

Result<Library> load_library(std::span<const std::byte> bytes, std::pmr::memory_resource* memory) {
  auto reader = open_archive(bytes);
  if (!reader.ok()) return reader.error();
  auto raw = read_raw_library(*reader);
  if (!raw.ok()) return with_prefix(raw.error());
  auto library = Library::build(*raw, memory);
  if (!library.ok()) return with_prefix(library.error());
  return library;
}

Result<uint64_t> library_checksum(std::span<const std::byte> bytes) {
  auto reader = open_archive(bytes);
  if (!reader.ok()) return reader.error();
  return reader->checksum();
}

}  // namespace flinch
