// SPDX-License-Identifier: MIT
// The C ABI's classifier functions, the check that a classifier fits a library, and the what-if
// context a pair of them gives its characters.
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <memory>
#include <span>
#include <string>

#include "abi_call.h"
#include "classifier_table.h"
#include "flinch/flinch.h"
#include "runtime/anim/humanoid.h"
#include "runtime/io/classifier_archive.h"
#include "runtime/selection/features.h"

namespace flinch::capi {
namespace {

// The speeds and times to impact the classifier was trained on, for its load message: a
// threat outside its ranges is read as the nearest trained throw (project_into_training).
std::string trained_ranges_text(const Classifier& classifier) {
  if (classifier.feature_count() != kFeatureCount) return "";
  const FeatureScaling& s = classifier.def().scaling;
  char text[200];
  std::snprintf(text, sizeof text,
                "; trained on speeds %.1f-%.1f m/s and times to impact %.2f-%.2f s (threats "
                "outside its ranges are read as the nearest trained throw)",
                s.lo[feature_at::kSpeed], s.hi[feature_at::kSpeed], s.lo[feature_at::kTimeToImpact],
                s.hi[feature_at::kTimeToImpact]);
  return text;
}

std::string checksum_text(uint64_t checksum) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%016" PRIx64, checksum);
  return text;
}

flinch_result load(Call& call, const void* bytes, size_t size, flinch_classifier* out) {
  if (out == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_classifier is NULL");
  *out = flinch_classifier{0, 0};
  if (bytes == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "bytes is NULL");
  if (size == 0) {
    return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, "size is 0; a .fcls archive is never empty");
  }
  Result<ClassifierArchive> archive =
      load_classifier(std::span<const std::byte>(static_cast<const std::byte*>(bytes), size));
  if (!archive.ok()) {
    return call.fail(to_flinch_result(archive.error().code),
                     "cannot load the classifier archive: " + archive.error().message);
  }
  if (archive->class_names.size() != archive->def.labels.size()) {
    return call.fail(FLINCH_ERROR_CORRUPT_DATA,
                     "the classifier archive has " + std::to_string(archive->class_names.size()) +
                         " class names for " + std::to_string(archive->def.labels.size()) +
                         " classes");
  }
  const uint64_t checksum = archive->library_checksum;
  const ResponseModel model = archive->response_model;
  Vector<String> names(call.context().memory());
  names.reserve(archive->class_names.size());
  for (const std::string& name : archive->class_names) names.emplace_back(name);
  Result<Classifier> classifier = Classifier::build(std::move(archive->def));
  if (!classifier.ok()) {
    // From an archive, a definition the builder refuses is corrupt data.
    const ErrorCode code = classifier.error().code == ErrorCode::kInvalidArgument
                               ? ErrorCode::kCorruptData
                               : classifier.error().code;
    return call.fail(
        to_flinch_result(code),
        "the classifier archive holds an invalid classifier: " + classifier.error().message);
  }
  const std::string ranges = trained_ranges_text(*classifier);
  const int classes = classifier->class_count();
  const int svs = classifier->sv_count();
  *out = call.context().classifiers().emplace(std::move(classifier).value(), std::move(names),
                                              checksum, model);
  std::string message = std::string(call.function()) + ": loaded a classifier of " +
                        std::to_string(classes) + " classes and " + std::to_string(svs) +
                        " support vectors, baked from library " + checksum_text(checksum);
  message += ranges;
  call.context().log(FLINCH_LOG_INFO, message.c_str());
  return FLINCH_OK;
}

}  // namespace

namespace {

bool same_library(const flinch_library& a, const flinch_library& b) {
  return a.index == b.index && a.generation == b.generation;
}

bool same_offsets(std::span<const Vec3> a, std::span<const Vec3> b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end());
}

}  // namespace

Result<CharacterBody*> ClassifierEntry::body_for(flinch_library handle, LibraryEntry& library,
                                                 const LibraryTable& libraries,
                                                 std::span<const Vec3> role_offsets,
                                                 std::pmr::memory_resource* memory) {
  std::erase_if(bodies, [&](const std::unique_ptr<CharacterBody>& b) {
    return libraries.find(b->library) == nullptr || (b->sized && b->users == 0);
  });
  if (const Status s = library.prepare_characters(); !s.ok()) return s.error();
  for (const std::unique_ptr<CharacterBody>& b : bodies) {
    if (same_library(b->library, handle) && same_offsets(role_offsets, b->offsets)) return b.get();
  }
  auto body = std::make_unique<CharacterBody>();
  Result<std::optional<SizedBody>> sized = size_body_for_host(
      library.library, role_offsets, library.host_offsets, &body->proportions_refused, memory);
  if (!sized.ok()) {
    return make_error(
        sized.error().code,
        "cannot size the library's body to the character's skeleton: " + sized.error().message);
  }
  body->library = handle;
  std::copy(role_offsets.begin(), role_offsets.end(), body->offsets.begin());
  const Library* clips = &library.library;
  const BodyModel* model = &*library.body;
  const size_t pelvis = static_cast<size_t>(index_of(Role::kPelvis));
  body->floor_lift = pelvis_rest_height(library.library.skeleton()) -
                     role_offsets_of(library.library.skeleton())[pelvis].y();
  if (sized->has_value()) {
    body->sized = std::move(*sized);
    clips = &body->sized->library;
    model = &body->sized->body;
    body->floor_lift = body->sized->floor_lift;
  }
  Result<WhatIfContext> context = make_what_if_context(*clips, *model, response_model);
  if (!context.ok()) {
    return make_error(context.error().code,
                      "cannot prepare the library for characters with the classifier's response "
                      "model: " +
                          context.error().message);
  }
  body->what_if = std::move(context).value();
  if (body->sized) body->what_if.size_scale = body->sized->size_scale;
  bodies.push_back(std::move(body));
  return bodies.back().get();
}

Status check_pair(const ClassifierEntry& classifier, const LibraryEntry& library) {
  if (classifier.library_checksum != library.checksum) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the classifier was baked from the library archive with checksum " +
                          checksum_text(classifier.library_checksum) +
                          ", but this library's archive has checksum " +
                          checksum_text(library.checksum) +
                          "; load the classifier baked for this library (or re-bake it)");
  }
  const std::vector<int32_t>& labels = classifier.classifier.def().labels;
  const Library& lib = library.library;
  for (size_t i = 0; i < labels.size(); ++i) {
    const int32_t label = labels[i];
    const String& name = classifier.class_names[i];
    const std::string where = "classifier class " + std::to_string(i) + " ('" + std::string(name) +
                              "', label " + std::to_string(label) + ")";
    if (label == -1) {
      if (name != kKeepIdlingName) {
        return make_error(ErrorCode::kInvalidArgument,
                          where + ": label -1 stands for keeping idling, whose class name is '" +
                              kKeepIdlingName + "'");
      }
      continue;
    }
    if (label < 0 || label >= lib.clip_count()) {
      return make_error(ErrorCode::kInvalidArgument,
                        where + " is not a clip of the library, which has " +
                            std::to_string(lib.clip_count()) + " clips");
    }
    const std::string_view clip = lib.clip(label).name();
    if (clip != std::string_view(name)) {
      return make_error(ErrorCode::kInvalidArgument,
                        where + ": the library's clip " + std::to_string(label) + " is '" +
                            std::string(clip) + "', not the class's clip");
    }
  }
  return Status::success();
}

}  // namespace flinch::capi

using flinch::capi::Call;
using flinch::capi::with_context;

flinch_result flinch_classifier_load(flinch_context ctx, const void* bytes, size_t size,
                                     flinch_classifier* out_classifier) {
  return with_context(ctx, "flinch_classifier_load", [&](Call& call) {
    return flinch::capi::load(call, bytes, size, out_classifier);
  });
}

flinch_result flinch_classifier_destroy(flinch_context ctx, flinch_classifier cls) {
  return with_context(ctx, "flinch_classifier_destroy", [&](Call& call) {
    flinch::capi::ClassifierTable& table = call.context().classifiers();
    const flinch::capi::ClassifierEntry* entry = table.find(cls);
    if (entry == nullptr)
      return call.fail(FLINCH_ERROR_INVALID_HANDLE, table.describe_invalid(cls));
    if (entry->users > 0) {
      return call.fail(FLINCH_ERROR_INVALID_ARGUMENT,
                       "the classifier is used by " + std::to_string(entry->users) +
                           " character(s); destroy them (or their worlds) first");
    }
    table.erase(cls);
    return FLINCH_OK;
  });
}

flinch_result flinch_classifier_check_library(flinch_context ctx, flinch_classifier cls,
                                              flinch_library lib) {
  return with_context(ctx, "flinch_classifier_check_library", [&](Call& call) {
    const flinch::capi::ClassifierEntry* classifier = call.context().classifiers().find(cls);
    if (classifier == nullptr) {
      return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                       call.context().classifiers().describe_invalid(cls));
    }
    const flinch::capi::LibraryEntry* library = call.context().libraries().find(lib);
    if (library == nullptr) {
      return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                       call.context().libraries().describe_invalid(lib));
    }
    const flinch::Status fits = flinch::capi::check_pair(*classifier, *library);
    if (!fits.ok()) return call.fail(FLINCH_ERROR_INVALID_ARGUMENT, fits.error().message);
    return FLINCH_OK;
  });
}

flinch_result flinch_classifier_get_kind(flinch_context ctx, flinch_classifier cls,
                                         const char** out_kind) {
  return with_context(ctx, "flinch_classifier_get_kind", [&](Call& call) {
    const flinch::capi::ClassifierEntry* classifier = call.context().classifiers().find(cls);
    if (classifier == nullptr) {
      return call.fail(FLINCH_ERROR_INVALID_HANDLE,
                       call.context().classifiers().describe_invalid(cls));
    }
    if (out_kind == nullptr) return call.fail(FLINCH_ERROR_NULL_POINTER, "out_kind is NULL");
    *out_kind = classifier->kind().c_str();
    return FLINCH_OK;
  });
}
