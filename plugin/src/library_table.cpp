// SPDX-License-Identifier: MIT
#include "library_table.h"

#include <string>

#include "runtime/body/sized_body.h"

namespace flinch::capi {

Status LibraryEntry::prepare_characters() {
  if (body) return Status::success();
  Result<BodyModel> model = BodyModel::build(library.skeleton());
  if (!model.ok()) {
    return make_error(model.error().code,
                      "cannot build the body model of the library: " + model.error().message);
  }
  body.emplace(std::move(model).value());
  host_offsets = offsets_through_retargeter(library.skeleton());
  return Status::success();
}

}  // namespace flinch::capi
