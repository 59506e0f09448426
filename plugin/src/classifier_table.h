// SPDX-License-Identifier: MIT
// The classifiers of one context: the runtime evaluator of a .fcls archive with what the archive
// says about the library it was baked from (its checksum and one clip name per class), so that a
// character is never built on a classifier of another library, and the response model the bake
// labelled with, so that a character responds with the physics and damage it was trained on.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flinch/flinch.h"
#include "handle_table.h"
#include "library_table.h"
#include "runtime/body/sized_body.h"
#include "runtime/response/response_model.h"
#include "runtime/response/what_if.h"
#include "runtime/selection/classifier.h"

namespace flinch::capi {

/// What characters of one size and proportions share on one library and classifier: the
/// skeleton and clips they play (the library's own, or sized), the body model, the what-if
/// context, and the features' unit of length.
struct CharacterBody {
  flinch_library library{0, 0};
  std::array<Vec3, kRoleCount> offsets{};  ///< The key: the skeleton's role offsets.
  std::optional<SizedBody> sized;          ///< Empty for the library's own size.
  WhatIfContext what_if;
  uint32_t users = 0;  ///< Characters on it.

  const Library& clips() const { return *what_if.library; }
  const BodyModel& body() const { return *what_if.body; }
  /// Height of the lowest foot or toe joint above the ground at rest. [Units: m]
  float floor_lift = 0.0f;
  /// Why the skeleton's own proportions made no body, when they did not: the body then has the
  /// library's proportions at the skeleton's pelvis height. Empty otherwise.
  std::string proportions_refused;
};

struct ClassifierEntry {
  ClassifierEntry(Classifier&& built, Vector<String>&& names, uint64_t checksum,
                  const ResponseModel& model)
      : classifier(std::move(built)),
        class_names(std::move(names)),
        library_checksum(checksum),
        response_model(model) {}
  ClassifierEntry(const ClassifierEntry&) = delete;
  ClassifierEntry& operator=(const ClassifierEntry&) = delete;

  /// The body a character of the host's skeleton has on `library` (reached by `handle` in
  /// `libraries`), which check_pair has accepted, with this classifier's response model.
  /// `role_offsets` are the skeleton's (Retargeter::canonical_offsets), sized by
  /// size_body_for_host: the library's own size uses the library's skeleton and body, others a
  /// SizedBody. Built by the first character of those offsets, then shared; the character counts
  /// itself in `users`. Bodies of libraries destroyed since, and sized bodies no character uses
  /// any more, are dropped here.
  Result<CharacterBody*> body_for(flinch_library handle, LibraryEntry& library,
                                  const LibraryTable& libraries, std::span<const Vec3> role_offsets,
                                  std::pmr::memory_resource* memory);

  Classifier classifier;
  /// Per class, in the order of classifier.def().labels: a clip name, or "keep_idling".
  Vector<String> class_names;
  uint64_t library_checksum = 0;  ///< Of the library it was baked from.
  /// The physics, timing and damage scoring the bake labelled with (the archive's RESP chunk).
  ResponseModel response_model;
  /// The kind of threat it was baked for (the bake's vulnerability table's threat type).
  const std::string& kind() const { return response_model.vulnerability.threat_type; }
  /// Heap cells, so that the characters' pointers survive the vector growing.
  std::vector<std::unique_ptr<CharacterBody>> bodies;
  /// Characters built on it: it cannot be destroyed while this is not 0.
  uint32_t users = 0;
};

using ClassifierTable = HandleTable<ClassifierEntry, flinch_classifier>;

inline constexpr ClassifierTable::Names kClassifierNames{"classifier", "context", "loaded"};

/// Success when `classifier` was baked from `library` and every label names the clip its class
/// names; otherwise an error (kInvalidArgument) that names both checksums, or the label, the
/// clip and the class name that disagree.
Status check_pair(const ClassifierEntry& classifier, const LibraryEntry& library);

}  // namespace flinch::capi
