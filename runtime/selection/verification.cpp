// SPDX-License-Identifier: MIT
#include "runtime/selection/verification.h"

#include <utility>

#include "runtime/body/damage.h"

namespace flinch {

Verification::Verification(const WhatIfContext& context, const Scenario& scenario,
                           std::vector<VerifiedCandidate> candidates, SynthesisScratch* scratch)
    : context_(&context),
      scenario_(scenario),
      candidates_(std::move(candidates)),
      scratch_(scratch) {}

Result<Verification> Verification::start(const WhatIfContext& context, const Scenario& scenario,
                                         std::span<const int32_t> shortlist,
                                         SynthesisScratch* scratch) {
  if (shortlist.empty()) {
    return Error{ErrorCode::kInvalidArgument, "verification: the shortlist is empty"};
  }
  std::vector<VerifiedCandidate> candidates;
  for (int32_t clip : shortlist) {
    // Checked as the what-if will check them; the run itself starts when its turn comes.
    if (Status s = validate_what_if(context, scenario, Candidate{clip}); !s.ok()) {
      return s.error();
    }
    candidates.push_back({Candidate{clip}, false, 0.0f});
  }
  return Verification(context, scenario, std::move(candidates), scratch);
}

int64_t Verification::advance(int64_t budget) {
  int64_t used = 0;
  while (!done() && used < budget) {
    if (!run_ && cannot_beat_best(candidates_[next_].candidate)) {
      candidates_[next_].pruned = true;
      ++next_;
      continue;
    }
    if (!run_) {
      // Validated in start(): the scenario and candidates do not change.
      run_.emplace(std::move(WhatIfRun::start(*context_, scenario_, candidates_[next_].candidate,
                                              {}, scratch_))
                       .value());
    }
    used += run_->advance(budget - used);
    if (!run_->done()) break;
    VerifiedCandidate& c = candidates_[next_];
    // A candidate whose motion cannot be planned from here is not a choice: it stays unsimulated.
    if (const Result<WhatIfResult>& outcome = run_->outcome(); outcome.ok()) {
      c.simulated = true;
      c.damage = outcome->damage;
    }
    run_.reset();
    ++next_;
  }
  spent_ += used;
  return used;
}

// A candidate's damage is its effort plus what the impacts cost, never less than the effort:
// one whose effort alone reaches the best damage found cannot beat it, and is not simulated.
bool Verification::cannot_beat_best(const Candidate& candidate) const {
  const std::optional<VerifiedCandidate> so_far = best();
  if (!so_far) return false;
  const ResponseModel& m = context_->model;
  const float effort = damage(m.vulnerability, {}, context_->work_of(candidate.clip), m.damage);
  return effort >= so_far->damage;
}

std::optional<VerifiedCandidate> Verification::best() const {
  std::optional<VerifiedCandidate> best;
  for (const VerifiedCandidate& c : candidates_) {
    if (c.simulated && (!best || c.damage < best->damage)) best = c;
  }
  return best;
}

}  // namespace flinch
