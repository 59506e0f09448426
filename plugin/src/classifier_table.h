// SPDX-License-Identifier: MIT
// The classifiers of one context: the runtime evaluator of a .fcls archive with what the archive
// says about the library it was baked from (its checksum and one clip name per class), so that a
// character is never built on a classifier of another library.
#pragma once

#include <cstdint>
#include <string>

#include "flinch/flinch.h"
#include "handle_table.h"
#include "library_table.h"
#include "runtime/selection/classifier.h"

namespace flinch::capi {

struct ClassifierEntry {
  ClassifierEntry(Classifier&& built, Vector<String>&& names, uint64_t checksum)
      : classifier(std::move(built)), class_names(std::move(names)), library_checksum(checksum) {}
  ClassifierEntry(const ClassifierEntry&) = delete;
  ClassifierEntry& operator=(const ClassifierEntry&) = delete;

  Classifier classifier;
  /// Per class, in the order of classifier.def().labels: a clip name, or "keep_idling".
  Vector<String> class_names;
  uint64_t library_checksum = 0;  ///< Of the library it was baked from.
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
