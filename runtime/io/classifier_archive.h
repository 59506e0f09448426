// SPDX-License-Identifier: MIT
// The classifier archive (.fcls): the trained selector as the bake writes it and the runtime
// reads it with its own checked reader (never libsvm's svm_load_model, which crashes on malformed
// input): the feature schema, the scaling, the kernel, the support vectors, one name per class
// (a clip of the library, or "keep_idling"), the checksum of the library it was baked from, the
// training statistics, and (from version 2) the response model the bake labelled with: the physics
// and the damage scoring a game must play the classifier's choices with.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "runtime/core/result.h"
#include "runtime/response/response_model.h"
#include "runtime/selection/classifier.h"

namespace flinch {

/// Append-only. The reader accepts version 2 and kCurrent: version 1 is refused (kWrongVersion)
/// with its version and the advice to re-bake it from its config.
enum class ClassifierFormatVersion : uint32_t {
  kV1 = 1,  ///< Retired: no response model; its game physics came from code defaults.
  kV2 = 2,  ///< Adds the RESP chunk: the response model the bake labelled with.
  /// The RESP chunk ends with the pushable body's settings (RagdollDef::pushable, its ground
  /// friction, the stance). A version 2 archive reads with them at their defaults (pushable
  /// off: the body held in place), which is the physics it was labelled with.
  kV3 = 3,
  kCurrent = kV3,
};
/// The versions load_classifier() reads.
inline constexpr std::array<uint32_t, 2> kClassifierVersionsRead = {
    static_cast<uint32_t>(ClassifierFormatVersion::kV2),
    static_cast<uint32_t>(ClassifierFormatVersion::kV3)};

inline constexpr const char* kKeepIdlingName = "keep_idling";

struct ClassifierArchive {
  ClassifierDef def;
  /// Per class (same order as def.labels): the candidate it stands for.
  std::vector<std::string> class_names;
  uint64_t library_checksum = 0;
  /// Training statistics, e.g. {"cv_regret", 0.31}, {"observations", 8200}.
  std::vector<std::pair<std::string, double>> stats;
  /// The response model the observations were labelled with (the bake's WhatIfContext::model,
  /// after its config's overrides). A game's characters respond and score with it.
  ResponseModel response_model;
};

/// The bytes are a pure function of the contents.
std::vector<std::byte> save_classifier(const ClassifierArchive& archive);

/// Parses and validates; any malformed byte gives an error ("classifier archive: ...") naming
/// the field and offset, never a crash. The response model is bounds-checked field by field and
/// then validated (ResponseModel::validate).
Result<ClassifierArchive> load_classifier(std::span<const std::byte> bytes);

}  // namespace flinch
