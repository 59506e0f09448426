// SPDX-License-Identifier: MIT
// Verification at run time (issue 18): the candidates the classifier ranks first, simulated
// against the throw the character faces (the what-if the bake labels with, from the decision's
// scenario), one after the other, in slices of a CPU budget counted in WhatIfCost's model. The
// best simulated candidate is what the character should play. Deterministic: the same scenario,
// shortlist and slices give the same damages and the same best, on any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "runtime/core/result.h"
#include "runtime/response/what_if.h"

namespace flinch {

struct VerifiedCandidate {
  Candidate candidate;
  bool simulated = false;  ///< Its what-if ran to the end.
  float damage = 0.0f;     ///< What the what-if measured, once simulated.
  /// Not simulated: its effort alone (the damage it costs with no contact at all) was no less
  /// than the best damage already found.
  bool pruned = false;
};

class Verification {
 public:
  /// The shortlist's candidates (library clips, or Candidate::kKeepIdling), best ranked first,
  /// against `scenario`. Fails on an empty shortlist or an invalid scenario or candidate. The
  /// what-ifs synthesise in `scratch` when given (see WhatIfRun::start): it must outlive the
  /// verification, and serve no other run meanwhile.
  static Result<Verification> start(const WhatIfContext& context, const Scenario& scenario,
                                    std::span<const int32_t> shortlist,
                                    SynthesisScratch* scratch = nullptr);

  /// Simulates for up to `budget` modelled nanoseconds (one unit of work more at most: see
  /// WhatIfCost::kMaxOverrun); returns what it spent.
  int64_t advance(int64_t budget);
  bool done() const { return next_ >= candidates_.size(); }
  /// Modelled nanoseconds spent so far.
  int64_t spent() const { return spent_; }
  /// The simulated candidate with the lowest damage (ties: the better ranked); none before the
  /// first what-if ends.
  std::optional<VerifiedCandidate> best() const;
  /// The shortlist in rank order, with what is known of each.
  const std::vector<VerifiedCandidate>& candidates() const { return candidates_; }
  const Scenario& scenario() const { return scenario_; }

 private:
  Verification(const WhatIfContext& context, const Scenario& scenario,
               std::vector<VerifiedCandidate> candidates, SynthesisScratch* scratch);
  bool cannot_beat_best(const Candidate& candidate) const;
  const WhatIfContext* context_;
  Scenario scenario_;
  std::vector<VerifiedCandidate> candidates_;
  size_t next_ = 0;  ///< The candidate being simulated.
  std::optional<WhatIfRun> run_;
  SynthesisScratch* scratch_ = nullptr;  ///< The caller's, or null: each run has its own.
  int64_t spent_ = 0;
};

}  // namespace flinch
