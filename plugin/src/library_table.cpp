// SPDX-License-Identifier: MIT
#include "library_table.h"

#include <string>

namespace flinch::capi {

Status LibraryEntry::prepare_characters() {
  if (what_if) return Status::success();
  if (!body) {
    Result<BodyModel> model = BodyModel::build(library.skeleton());
    if (!model.ok()) {
      return make_error(model.error().code,
                        "cannot build the body model of the library: " + model.error().message);
    }
    body.emplace(std::move(model).value());
  }
  Result<WhatIfContext> context = make_what_if_context(library, *body);
  if (!context.ok()) {
    return make_error(context.error().code, "cannot prepare the library for characters: " +
                                                context.error().message);
  }
  what_if.emplace(std::move(context).value());
  return Status::success();
}

}  // namespace flinch::capi
