// SPDX-License-Identifier: MIT
#include "runtime/selection/candidates.h"

#include <cstdlib>

#include "runtime/response/what_if.h"

namespace flinch {

std::vector<int> masked_candidates(const Library& library, Region target) {
  auto neighbour = [](Region a, Region b) {
    const int d = std::abs(static_cast<int>(a) - static_cast<int>(b));
    return d <= 1;  // head(1)-trunk(2)-pelvis(3)-legs(4): the enum is in body order
  };
  std::vector<int> out = {Candidate::kKeepIdling};
  for (int i = 0; i < library.clip_count(); ++i) {
    const ClipTags& t = library.clip(i).tags();
    if (!t.is_idle && neighbour(t.region, target)) out.push_back(i);
  }
  return out;
}

}  // namespace flinch
