// SPDX-License-Identifier: MIT
// The C ABI's clip library functions.
#include <cstddef>
#include <cstring>
#include <optional>
#include <span>
#include <string>

#include "abi_call.h"
#include "axes.h"
#include "flinch/flinch.h"
#include "runtime/io/library_archive.h"

namespace flinch::capi {
namespace {

const Library* find_library(Call& call, flinch_library handle) {
  const LibraryEntry* entry = call.context().libraries().find(handle);
  if (entry == nullptr) {
    call.fail(FLINCH_ERROR_INVALID_HANDLE, call.context().libraries().describe_invalid(handle));
    return nullptr;
  }
  return &entry->library;
}

// The clip at `index`, or nullptr (with the error recorded) when it is out of range.
const Clip* find_clip(Call& call, const Library& library, uint32_t index) {
  const auto count = static_cast<uint32_t>(library.clip_count());
  if (index >= count) {
    call.fail(FLINCH_ERROR_INVALID_ARGUMENT, "clip_index " + std::to_string(index) +
                                                 " is out of range: the library has " +
                                                 std::to_string(count) + " clips");
    return nullptr;
  }
  return &library.clip(static_cast<int>(index));
}

flinch_result load(Call& call, const void* bytes, size_t size, flinch_library* out_library) {
  if (out_library == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_library is NULL");
  *out_library = flinch_library{0, 0};
  if (bytes == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "bytes is NULL");
  if (size == 0) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, "size is 0; a .flib archive is never empty");
  }
  // The loader copies everything into the library, so the host may free `bytes` on return.
  Result<Library> library =
      load_library(std::span<const std::byte>(static_cast<const std::byte*>(bytes), size),
                   call.context().memory());
  if (!library.ok()) {
    return call.fail(to_flinch_result(library.error().code),
                     "cannot load the clip library archive: " + library.error().message);
  }
  // The checksum a classifier names its library by; the header passed every check already.
  const Result<uint64_t> checksum =
      library_checksum(std::span<const std::byte>(static_cast<const std::byte*>(bytes), size));
  if (!checksum.ok()) {
    return call.fail(
        to_flinch_result(checksum.error().code),
        "cannot read the clip library archive's checksum: " + checksum.error().message);
  }
  const int clip_count = library->clip_count();
  *out_library = call.context().libraries().emplace(std::move(library).value(), *checksum);
  const std::string message = std::string(call.function()) + ": loaded a library of " +
                              std::to_string(clip_count) + " clips";
  call.context().log(FLINCH_LOG_INFO, message.c_str());
  return FLINCH_OK;
}

// Where a name query returns its name: the host's buffer and the length output.
struct NameOutput {
  char* buffer;
  size_t buffer_size;
  size_t* out_length;

  // Checked before the index: buffer_size 0 (with or without a buffer) asks for the length only.
  flinch_result check(Call& call) const {
    return check_query_outputs(call, {.array = buffer,
                                      .array_name = "buffer",
                                      .capacity = buffer_size,
                                      .capacity_name = "buffer_size",
                                      .size = out_length,
                                      .size_name = "out_length",
                                      .asks_for = "length"});
  }

  // The name of `owner` ("clip 3"): its length, and the name and its NUL if the buffer has room.
  flinch_result write(Call& call, std::string_view name, const std::string& owner) const {
    if (out_length != nullptr) *out_length = name.size();
    if (buffer == nullptr) return FLINCH_OK;
    if (buffer_size <= name.size()) {
      // An empty string rather than a truncated name, which a host could mistake for the real one.
      if (buffer_size > 0) buffer[0] = '\0';
      return call.fail(FLINCH_ERROR_BUFFER_TOO_SMALL,
                       "buffer_size " + std::to_string(buffer_size) +
                           " is too small: the name of " + owner + " ('" + std::string(name) +
                           "') needs " + std::to_string(name.size() + 1) + " bytes with its NUL");
    }
    std::memcpy(buffer, name.data(), name.size());
    buffer[name.size()] = '\0';
    return FLINCH_OK;
  }
};

flinch_result clip_name(Call& call, flinch_library handle, uint32_t clip_index,
                        const NameOutput& out) {
  const Library* library = find_library(call, handle);
  if (library == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (const flinch_result r = out.check(call); r != FLINCH_OK) return r;
  const Clip* clip = find_clip(call, *library, clip_index);
  if (clip == nullptr) return FLINCH_ERROR_INVALID_ARGUMENT;
  return out.write(call, clip->name(), "clip " + std::to_string(clip_index));
}

flinch_result joint_name(Call& call, flinch_library handle, uint32_t joint_index,
                         const NameOutput& out) {
  const Library* library = find_library(call, handle);
  if (library == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  if (const flinch_result r = out.check(call); r != FLINCH_OK) return r;
  const Skeleton& skeleton = library->skeleton();
  const auto count = static_cast<uint32_t>(skeleton.joint_count());
  if (joint_index >= count) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                     "joint_index " + std::to_string(joint_index) +
                         " is out of range: the library's skeleton has " + std::to_string(count) +
                         " joints");
  }
  return out.write(call, skeleton.name(static_cast<int>(joint_index)),
                   "joint " + std::to_string(joint_index));
}

// `axes` holds the enum argument's bits (see enum_bits): never copied as an enum.
flinch_result skeleton(Call& call, flinch_library handle, uint32_t axes, int32_t* out_parents,
                       flinch_transform* out_bind_pose, uint32_t joint_capacity,
                       uint32_t* out_joint_count) {
  const Library* library = find_library(call, handle);
  if (library == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
  const std::optional<AxesConversion> conversion = AxesConversion::of(axes);
  if (!conversion) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, AxesConversion::refusal("axes", axes));
  }
  if (joint_capacity != 0 && (out_parents == nullptr || out_bind_pose == nullptr)) {
    return call.fail(FLINCH_ERROR_NULL_POINTER,
                     std::string(out_parents == nullptr ? "out_parents" : "out_bind_pose") +
                         " is NULL but joint_capacity is " + std::to_string(joint_capacity) +
                         "; pass joint_capacity 0 to query the count");
  }
  if (joint_capacity == 0 && out_joint_count == nullptr) {
    return call.fail(FLINCH_ERROR_NULL_POINTER,
                     "joint_capacity is 0 and out_joint_count is NULL; there is nowhere to return "
                     "anything");
  }
  const Skeleton& skel = library->skeleton();
  const auto count = static_cast<uint32_t>(skel.joint_count());
  if (out_joint_count != nullptr) *out_joint_count = count;
  if (joint_capacity == 0) return FLINCH_OK;
  if (joint_capacity < count) {
    return call.fail(FLINCH_ERROR_BUFFER_TOO_SMALL,
                     "joint_capacity " + std::to_string(joint_capacity) +
                         " is too small: the library's skeleton has " + std::to_string(count) +
                         " joints");
  }
  for (uint32_t j = 0; j < count; ++j) {
    out_parents[j] = skel.parent(static_cast<int>(j));
    conversion->to_host(skel.bind_local(static_cast<int>(j)), out_bind_pose[j]);
  }
  return FLINCH_OK;
}

}  // namespace
}  // namespace flinch::capi

using flinch::capi::Call;
using flinch::capi::with_context;

flinch_result flinch_library_load(flinch_context ctx, const void* bytes, size_t size,
                                  flinch_library* out_library) {
  return with_context(ctx, "flinch_library_load", [&](Call& call) {
    return flinch::capi::load(call, bytes, size, out_library);
  });
}

flinch_result flinch_library_destroy(flinch_context ctx, flinch_library lib) {
  return with_context(ctx, "flinch_library_destroy", [&](Call& call) {
    const flinch::capi::LibraryEntry* entry = call.context().libraries().find(lib);
    if (entry == nullptr) {
      return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                       call.context().libraries().describe_invalid(lib));
    }
    if (entry->users > 0) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                       "the library is used by " + std::to_string(entry->users) +
                           " character(s); destroy them (or their worlds) first");
    }
    call.context().libraries().erase(lib);
    return FLINCH_OK;
  });
}

flinch_result flinch_library_clip_count(flinch_context ctx, flinch_library lib,
                                        uint32_t* out_count) {
  return with_context(ctx, "flinch_library_clip_count", [&](Call& call) {
    const flinch::Library* library = flinch::capi::find_library(call, lib);
    if (library == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    if (out_count == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_count is NULL");
    *out_count = static_cast<uint32_t>(library->clip_count());
    return FLINCH_OK;
  });
}

flinch_result flinch_library_clip_name(flinch_context ctx, flinch_library lib, uint32_t clip_index,
                                       char* buffer, size_t buffer_size, size_t* out_length) {
  return with_context(ctx, "flinch_library_clip_name", [&](Call& call) {
    return flinch::capi::clip_name(call, lib, clip_index, {buffer, buffer_size, out_length});
  });
}

flinch_result flinch_library_clip_duration(flinch_context ctx, flinch_library lib,
                                           uint32_t clip_index, float* out_seconds) {
  return with_context(ctx, "flinch_library_clip_duration", [&](Call& call) {
    const flinch::Library* library = flinch::capi::find_library(call, lib);
    if (library == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    if (out_seconds == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_seconds is NULL");
    const flinch::Clip* clip = flinch::capi::find_clip(call, *library, clip_index);
    if (clip == nullptr) return FLINCH_ERROR_INVALID_ARGUMENT;
    *out_seconds = clip->duration();
    return FLINCH_OK;
  });
}

flinch_result flinch_library_joint_count(flinch_context ctx, flinch_library lib,
                                         uint32_t* out_count) {
  return with_context(ctx, "flinch_library_joint_count", [&](Call& call) {
    const flinch::Library* library = flinch::capi::find_library(call, lib);
    if (library == nullptr) return FLINCH_ERROR_INVALID_HANDLE;
    if (out_count == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_count is NULL");
    *out_count = static_cast<uint32_t>(library->skeleton().joint_count());
    return FLINCH_OK;
  });
}

flinch_result flinch_library_joint_name(flinch_context ctx, flinch_library lib,
                                        uint32_t joint_index, char* buffer, size_t buffer_size,
                                        size_t* out_length) {
  return with_context(ctx, "flinch_library_joint_name", [&](Call& call) {
    return flinch::capi::joint_name(call, lib, joint_index, {buffer, buffer_size, out_length});
  });
}

flinch_result flinch_library_skeleton(flinch_context ctx, flinch_library lib, flinch_axes axes,
                                      int32_t* out_parents, flinch_transform* out_bind_pose,
                                      uint32_t joint_capacity, uint32_t* out_joint_count) {
  const uint32_t axes_value = flinch::capi::enum_bits(axes);
  return with_context(ctx, "flinch_library_skeleton", [&](Call& call) {
    return flinch::capi::skeleton(call, lib, axes_value, out_parents, out_bind_pose, joint_capacity,
                                  out_joint_count);
  });
}
