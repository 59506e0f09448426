// SPDX-License-Identifier: MIT
#include "library_table.h"

#include <string>

namespace flinch::capi {

Status LibraryEntry::prepare_characters() {
  if (body) return Status::success();
  Result<BodyModel> model = BodyModel::build(library.skeleton());
  if (!model.ok()) {
    return make_error(model.error().code,
                      "cannot build the body model of the library: " + model.error().message);
  }
  body.emplace(std::move(model).value());
  return Status::success();
}

}  // namespace flinch::capi
