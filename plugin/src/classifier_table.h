// SPDX-License-Identifier: MIT
// The classifiers of one context: the runtime evaluator of a .fcls archive with what the archive
// says about the library it was baked from (its checksum and one clip name per class), so that a
// character is never built on a classifier of another library, and the response model the bake
// labelled with, so that a character responds with the physics and damage it was trained on.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "flinch/flinch.h"
#include "handle_table.h"
#include "library_table.h"
#include "runtime/response/response_model.h"
#include "runtime/response/what_if.h"
#include "runtime/selection/classifier.h"

namespace flinch::capi {

struct ClassifierEntry {
  ClassifierEntry(Classifier&& built, Vector<String>&& names, uint64_t checksum,
                  const ResponseModel& model)
      : classifier(std::move(built)),
        class_names(std::move(names)),
        library_checksum(checksum),
        response_model(model) {}
  ClassifierEntry(const ClassifierEntry&) = delete;
  ClassifierEntry& operator=(const ClassifierEntry&) = delete;

  /// The what-if context of this classifier's response model on `library` (reached by `handle`
  /// in `libraries`), which check_pair has accepted: built by the first character of the pair
  /// (with the library's body model), then shared. It lives as long as this entry, so as long as
  /// any character on the classifier (`users`); the library outlives those characters by its own
  /// `users`. Contexts of libraries destroyed since are dropped here: no character used them.
  Result<const WhatIfContext*> what_if_for(flinch_library handle, LibraryEntry& library,
                                           const LibraryTable& libraries);

  Classifier classifier;
  /// Per class, in the order of classifier.def().labels: a clip name, or "keep_idling".
  Vector<String> class_names;
  uint64_t library_checksum = 0;  ///< Of the library it was baked from.
  /// The physics, timing and damage scoring the bake labelled with (the archive's RESP chunk).
  ResponseModel response_model;
  /// One what-if context per library handle this classifier has been paired with. Heap cells, so
  /// that the characters' pointers survive the vector growing.
  struct PairedWhatIf {
    flinch_library library;
    std::unique_ptr<WhatIfContext> context;
  };
  std::vector<PairedWhatIf> what_ifs;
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
