// SPDX-License-Identifier: MIT
#include "runtime/control/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "runtime/anim/leg_ik.h"
#include "runtime/body/capsule_distance.h"
#include "runtime/response/threat_sweep.h"
#include "runtime/selection/candidates.h"
#include "runtime/selection/features.h"

namespace flinch {
namespace {

// A response lets go once the held balls cannot touch the body within this look-ahead.
constexpr float kReleaseLookahead = 0.5f;
// A response never lasts longer than this, whatever the balls do (one stuck between the legs).
constexpr float kMaxResponse = 4.0f;
// A ball on the floor slower than this is no threat: it is neither claimed nor waited for (a ball
// rolling to rest against a foot would otherwise keep the character responding for ever).
constexpr float kMinThreatSpeed = 1.0f;
// A threat is over this long after its predicted impact, when it is not held.
constexpr float kThreatOverAfter = 0.15f;
// A more urgent threat re-plans an anticipation only when it arrives this much earlier.
constexpr float kReplanMargin = 0.1f;
// A recognised miss is looked at again after this long (a bounce may bring it back).
constexpr float kIgnoreRetry = 0.25f;
// Verification switches to a better candidate only while the impact is at least this far off:
// a transition needs about this long to move the body out of the way (the shortest apex the
// synthesis retimes to), and a later switch only trades one half-played motion for another.
constexpr float kMinSwitchLead = 0.15f;  // [Units: s]
// What a decision's scenario simulates: the what-if's default duration.
const float kDecisionDuration = Scenario{}.duration;
// A hit reaction blends in this fast: the body answers the hit at once (the ragdoll's gains, low
// after the impact, smooth it further). The head's recoil peaks 0.12 s into its clip.
constexpr float kReactionBlend = 0.08f;
// From the host's live pose, a choice waits this long past the reaction delay for a foot to be
// on the floor (a run's flight phase, a jump): nobody ducks in mid-air. With none by then, the
// character keeps the host's motion and only responds to a hit.
constexpr float kPlantedFootWait = 0.2f;
// A foot is planted when its middle is no higher than this above the other foot's and moves
// slower than kPlantedFootSpeed. A walk's stance foot rolls at a few cm/s, its swing foot moves
// at 2 to 5 m/s.
constexpr float kPlantedFootHeight = 0.04f;  // [Units: m]
constexpr float kPlantedFootSpeed = 0.3f;    // [Units: m/s]
// planted_foot_side(): both feet down, or neither.
constexpr int kBothFeetPlanted = -1;
constexpr int kNoFootPlanted = -2;
// An anticipation starting from the host's live pose does not freeze it: the pose coasts on at
// its own joint velocities, easing to rest over this time, as the transition's balance phase
// begins (the transition holds the feet where they stand). [Units: s]
constexpr float kCoastTime = 0.2f;
constexpr float kCoastFrameRate = 60.0f;

// The middle of a foot (between ankle and toe joints), model frame.
Vec3 foot_middle(std::span<const Transform> model, int side) {
  const Role foot = side == kLeftLeg ? Role::kFootL : Role::kFootR;
  const Role toe = side == kLeftLeg ? Role::kToeL : Role::kToeR;
  return 0.5f * (model[static_cast<size_t>(index_of(foot))].translation +
                 model[static_cast<size_t>(index_of(toe))].translation);
}

// A pose expressed in a frame `to_new` maps into: its root moved, the rest local.
void reframe(const Transform& to_new, Pose& pose) {
  pose.root_translation = to_new.apply(pose.root_translation);
  pose.rotations[0] = (to_new.rotation * pose.rotations[0]).normalized();
}

}  // namespace

Status ControllerDef::validate() const {
  const std::pair<float, const FieldLimit&> fields[] = {
      {recognition_horizon_s, kRecognitionHorizonLimit},
      {miss_tolerance_m, kMissToleranceLimit},
      {reaction_delay_s, kReactionDelayLimit},
      {selection_noise, kSelectionNoiseLimit},
      {failure_rate, kFailureRateLimit},
      {response_hold_s, kResponseHoldLimit},
      {return_blend_s, kReturnBlendLimit},
      {replan_blend_s, kReplanBlendLimit},
      {apex_hold_s, kApexHoldLimit},
      // Exact in float: iteration counts are small integers.
      {static_cast<float>(settle_solver_iterations), kSettleSolverIterationsLimit},
      {settle_after_s, kSettleAfterLimit},
      {static_cast<float>(verify_candidates), kVerifyCandidatesLimit},
  };
  for (const auto& [value, limit] : fields) {
    if (auto bad = check(value, limit)) {
      return Error{ErrorCode::kInvalidArgument, "controller def: " + *bad};
    }
  }
  return {};
}

// A classifier a character can choose with: the runtime's features in, clips of its library
// (or keeping idling) out.
Status classifier_fits(const Classifier& classifier, const Library& library, const char* who) {
  if (classifier.feature_count() != kFeatureCount) {
    return Error{ErrorCode::kInvalidArgument, std::string(who) + ": the classifier has " +
                                                  std::to_string(classifier.feature_count()) +
                                                  " features, the runtime " +
                                                  std::to_string(kFeatureCount)};
  }
  for (int32_t label : classifier.def().labels) {
    if (label != Candidate::kKeepIdling &&
        (label < 0 || label >= library.clip_count() || library.clip(label).tags().is_idle)) {
      return Error{ErrorCode::kInvalidArgument, std::string(who) + ": classifier label " +
                                                    std::to_string(label) +
                                                    " is not a non-idle clip of the library"};
    }
  }
  return {};
}

Status CharacterAssets::validate() const {
  if (library == nullptr || body == nullptr || classifier == nullptr || what_if == nullptr) {
    return Error{ErrorCode::kInvalidArgument,
                 "character assets: library, body model, classifier and what-if context are all "
                 "required"};
  }
  if (library->idle_index() < 0) {
    return Error{ErrorCode::kInvalidArgument, "character assets: the library has no idle clip"};
  }
  if (auto bad = check(what_if->size_scale, WhatIfContext::kSizeScaleLimit)) {
    return Error{ErrorCode::kInvalidArgument, "character assets: what-if context: " + *bad};
  }
  if (what_if->library != library || what_if->body != body) {
    return Error{ErrorCode::kInvalidArgument,
                 "character assets: the what-if context was made for another library or body"};
  }
  return classifier_fits(*classifier, *library, "character assets");
}

const char* to_string(ControllerState s) {
  switch (s) {
    case ControllerState::kIdle:
      return "idle";
    case ControllerState::kAnticipate:
      return "anticipate";
    case ControllerState::kRespond:
      return "respond";
    case ControllerState::kRecover:
      return "recover";
    case ControllerState::kKnockedDown:
      return "knocked_down";
  }
  return "unknown";
}

Result<std::unique_ptr<CharacterController>> CharacterController::create(
    SlotId id, const CharacterAssets& assets, const ControllerDef& def, const Transform& placement,
    float idle_phase, float step) {
  if (Status s = assets.validate(); !s.ok()) return s.error();
  if (Status s = def.validate(); !s.ok()) return s.error();
  if (!is_finite(placement.translation) || !placement.rotation.coeffs().allFinite() ||
      std::abs(placement.rotation.norm() - 1.0f) > 1e-3f || !std::isfinite(idle_phase)) {
    return Error{ErrorCode::kInvalidArgument,
                 "character: placement and idle phase must be finite, the rotation unit length"};
  }
  const float baked = assets.what_if->model.step;
  if (!(std::abs(step - baked) <= 1e-6f * baked)) {
    return Error{ErrorCode::kInvalidArgument,
                 "character: the world's physics step is " + std::to_string(step) +
                     " s but the classifier was baked with a physics step of " +
                     std::to_string(baked) +
                     " s; create the world with the baked step or bake for this one"};
  }
  return std::unique_ptr<CharacterController>(
      new CharacterController(id, assets, def, placement, idle_phase, step));
}

CharacterController::CharacterController(SlotId id, const CharacterAssets& assets,
                                         const ControllerDef& def, const Transform& placement,
                                         float idle_phase, float step)
    : id_(id),
      assets_(assets),
      model_def_(&assets.what_if->model),
      def_(def),
      placement_(placement),
      step_(step),
      rng_(SplitMix64::for_item(def.seed, id)),
      rig_{&assets.library->skeleton(), assets.body},
      scratch_(assets.library->skeleton().joint_count()),
      fade_from_(assets.library->skeleton().joint_count()),
      pose_(assets.library->skeleton().joint_count()),
      work_pose_(assets.library->skeleton().joint_count()),
      model_(static_cast<size_t>(assets.library->skeleton().joint_count())),
      work_model_(static_cast<size_t>(assets.library->skeleton().joint_count())),
      previous_model_(static_cast<size_t>(assets.library->skeleton().joint_count())) {
  const Library& lib = *assets.library;
  idle_ = ClipPlayback{&lib.clip(lib.idle_index()), idle_phase, 1.0f, Transform::identity()};
  for (int r = 0; r < kRegionCount; ++r) {
    region_candidates_[static_cast<size_t>(r)] = masked_candidates(lib, static_cast<Region>(r));
  }
  animate(0, pose_);
}

CharacterController::~CharacterController() = default;

// ---- motion ---------------------------------------------------------------------------------

// As the scene counts it: from the step count in double, so that hours of play keep the step.
float CharacterController::time_of(int64_t step) const {
  return static_cast<float>(static_cast<double>(step) * step_);
}

// Local times are whole steps since the start, as the what-if's (k * step): the motion here is
// the what-if's motion bit for bit.
void CharacterController::base_motion(int64_t s, Pose& out) {
  if (transition_) {
    transition_->evaluate(static_cast<float>(s - transition_start_) * step_, scratch_, out);
    return;
  }
  if (follow_host_) {
    out = host_pose_;
    return;
  }
  sample_playback(idle_, static_cast<float>(s - base_start_) * step_, out);
}

void CharacterController::animate(int64_t s, Pose& out) {
  base_motion(s, out);
  if (fade_length_ > 0.0f) {
    const float w = ease_in_out((time_of(s) - fade_start_) / fade_length_);
    if (w < 1.0f) blend_poses(fade_from_, out, w, out);
  }
}

const std::vector<Transform>& CharacterController::model_now() {
  if (!model_valid_) {
    local_to_model(*rig_.skeleton, pose_, model_);
    model_valid_ = true;
  }
  return model_;
}

// The playback the character follows at step s, as the source of a new transition.
ClipPlayback CharacterController::source_at(int64_t s) const {
  if (transition_) {
    return transition_->example_playback_at(static_cast<float>(s - transition_start_) * step_);
  }
  if (follow_host_) {
    // The host's pose as capture_stance() froze it last, in the character's frame.
    const std::optional<Clip>& stance = stances_[static_cast<size_t>(std::max(stance_in_use_, 0))];
    return ClipPlayback{stance ? &*stance : nullptr, 0.0f, 1.0f, Transform::identity()};
  }
  ClipPlayback p = idle_;
  p.start_time = idle_.clip_time(static_cast<float>(s - base_start_) * step_);
  return p;
}

ThreatDef CharacterController::to_model(const ThreatDef& scene) const {
  return to_frame(scene, placement_);
}

ThreatDef CharacterController::to_scene(const ThreatDef& model) const {
  ThreatDef out = model;
  out.position = placement_.apply(model.position);
  out.velocity = placement_.rotation * model.velocity;
  return out;
}

ThreatDef CharacterController::to_frame(const ThreatDef& ball, const Transform& frame) const {
  ThreatDef out = ball;
  const Transform inv = frame.inverse();
  out.position = inv.apply(ball.position);
  out.velocity = inv.rotation * ball.velocity;
  return out;
}

// ---- the step -------------------------------------------------------------------------------

void CharacterController::update(int64_t step0, int steps, const ThreatMap& threats,
                                 std::span<const SlotId> candidates, ClassifierScratchPool& scratch,
                                 std::vector<ThreatHandover>& handovers,
                                 std::vector<SceneEvent>& out, int64_t verify_budget) {
  classifier_scratch_ = &scratch;
  threats_near_ = !candidates.empty();
  const int64_t now_step = step0 + steps;
  now_step_ = now_step;
  stepped_ = true;
  const float now = time_of(now_step);
  run_steps(step0, steps, threats, handovers);
  model_valid_ = false;
  if (response_ && !knocked_down_ && response_->stance().state() == StanceState::kFallen) {
    knocked_down_ = true;
    state_ = ControllerState::kKnockedDown;
    const ContactReport report = response_->report(assets_.what_if->work_of(active_clip_));
    SceneEvent e;
    e.type = SceneEvent::Type::kKnockedDown;
    e.character = id_;
    e.threat = response_->ledger().contact ? first_threat_ : host_threat_;
    e.time = now;
    e.segment = report.first_segment;
    e.point = placement_.apply(report.first_point);
    e.impulse = placement_.rotation * report.total_impulse;
    out.push_back(e);
  }
  if (response_ && knocked_down_ && !held_.empty() && !can_touch_soon()) {
    // A body lying on the floor lets go of the balls that can touch it no more: the scene flies
    // them on (and retires them), however long the host leaves the body down.
    for (const Held& h : held_) response_->release(h.index);
    give_back_threats(handovers);
  }
  if (response_ && !knocked_down_) {
    const bool can_touch = can_touch_soon();
    if (!can_touch) react_to_hit(now_step, out);
    const float quiet_since = std::max(last_contact_, time_of(response_start_));
    settling_ = !can_touch && now - quiet_since >= def_.settle_after_s;
    // A body in mid-step finishes its step first: its feet end where the step puts them.
    const bool stepping = response_->stance().state() == StanceState::kStepping;
    if ((!can_touch && !stepping && now - quiet_since >= def_.response_hold_s) ||
        now - time_of(response_start_) >= kMaxResponse) {
      end_response(now_step, handovers, out);
    }
  }
  // Threats are recognised and chosen for during a response too: the ragdoll then tracks the new
  // anticipation (a second ball while the first one's hit plays out).
  if (def_.anticipate && !knocked_down_) {  // a body lying on the floor dodges nothing
    if (follow_host_ && (!candidates.empty() || !tracked_.empty())) track_feet();
    recognise(now_step, threats, candidates);
    decide(now_step, threats, out);
  }
  verify(now_step, threats, verify_budget, out);
  settle(now_step, out);
  plan_claims(now_step, steps, threats, candidates, handovers);
}

// The physics steps of one host step: the claims that fall in it start or join the response at
// their step, and a running response tracks the motion at every step.
void CharacterController::run_steps(int64_t step0, int steps, const ThreatMap& threats,
                                    std::vector<ThreatHandover>& handovers) {
  const Skeleton& skeleton = *rig_.skeleton;
  for (int k = 1; k <= steps; ++k) {
    const int64_t s = step0 + k;
    if (response_) {
      response_->set_solver_iterations(settling_ ? def_.settle_solver_iterations
                                                 : kSolverIterations);
      animate(s, work_pose_);
      local_to_model(skeleton, work_pose_, work_model_);
      carry_host_walk(s, work_model_);
      response_->step(work_model_);
    }
    // A ball claimed for this step joins the world as it stands at the step's end (a response
    // that begins here steps from the next one, as the what-if's does).
    for (const Claim& claim : claims_) {
      if (claim.step == s) take(claim, threats, handovers);
    }
  }
  claims_.clear();
  const int64_t now_step = step0 + steps;
  if (!response_) {
    // The last host step's claim sweep may have synthesised this step already.
    if (const AheadFrame* f = synthesised(now_step)) {
      pose_ = f->pose;
    } else {
      animate(now_step, pose_);
    }
    return;
  }
  const ImpulseLedger& ledger = response_->ledger();
  if (ledger.total_magnitude() > ledger_total_) {
    ledger_total_ = ledger.total_magnitude();
    last_contact_ = time_of(now_step);
  }
  if (response_->steps() == 0) {
    animate(now_step, pose_);  // begun at the last step: the ragdoll stands on the motion
  } else {
    response_->ragdoll().read_pose(skeleton, work_model_, pose_);
  }
  if (!response_->ragdoll().finite()) {
    // A blown-up simulation never reaches the host: fall back to the animation.
    animate(now_step, pose_);
    last_contact_ = time_of(now_step) - def_.response_hold_s;
  }
  for (const Held& h : held_) {
    handovers.push_back(
        {ThreatHandover::Kind::kUpdate, h.threat, to_scene(response_->ball_state(h.index))});
  }
}

// ---- recognition and choice -----------------------------------------------------------------

// The sweep in the frame of the playback the character follows: the idle's placement is the
// frame the bake saw (its identity), so the features there are the ones it trained on.
CharacterController::FramedPrediction CharacterController::predict_in_playback_frame(
    int64_t now, const SceneThreat& threat) {
  FramedPrediction out;
  out.frame = source_at(now).placement;
  out.ball = to_frame(to_model(relative_to_frame(threat.ball)), out.frame);
  // A walking host's pose plays on along its cycle; any other is taken to stand still.
  if (passing_through() &&
      host_history_.find_cycle(time_of(host_pose_step_), host_pose_, placement_)) {
    // The body moves on as its cycle does: the ball as it flies, not relative to the frame.
    out.prediction =
        predict_along_host_cycle(now, out.frame, to_frame(to_model(threat.ball), out.frame));
    return out;
  }
  out.prediction = predict_in_frame(out.frame, model_now(), out.ball);
  return out;
}

// The sweep of `ball` (in the playback frame `frame`) against the body standing in `model`
// (model frame; may be work_model_ itself).
ThreatPrediction CharacterController::predict_in_frame(const Transform& frame,
                                                       std::span<const Transform> model,
                                                       const ThreatDef& ball) {
  const Transform inv = frame.inverse();
  for (size_t j = 0; j < model.size(); ++j) work_model_[j] = inv * model[j];
  return predict_threat(*assets_.body, work_model_, ball, def_.recognition_horizon_s,
                        model_def_->step);
}

// The body is placed afresh every kForeseenBodyStep: a walk's limbs move a centimetre or two in
// that time, and the sweep's 240 Hz steps between share it.
constexpr float kForeseenBodyStep = 1.0f / 60.0f;  // [s]

ThreatPrediction CharacterController::predict_along_host_cycle(int64_t now, const Transform& frame,
                                                               const ThreatDef& ball) {
  const Transform inv = frame.inverse();
  const float since_pose = time_of(now) - time_of(host_pose_step_);
  const float step = model_def_->step;
  foreseen_model_.resize(model_.size());
  int placed = -1;
  Transform moved;
  return predict_threat_moving(
      ball, def_.recognition_horizon_s, step, [&](int k) -> const PlacedCapsules& {
        const int bucket =
            static_cast<int>(std::lround(static_cast<float>(k) * step / kForeseenBodyStep));
        if (bucket != placed) {
          host_history_.predict(since_pose + static_cast<float>(bucket) * kForeseenBodyStep,
                                foreseen_pose_, moved);
          local_to_model(*rig_.skeleton, foreseen_pose_, foreseen_model_);
          const Transform to_frame = inv * moved;
          for (Transform& t : foreseen_model_) t = to_frame * t;
          foreseen_capsules_ = place_capsules(*assets_.body, foreseen_model_);
          placed = bucket;
        }
        return foreseen_capsules_;
      });
}

void CharacterController::recognise(int64_t now_step, const ThreatMap& threats,
                                    std::span<const SlotId> candidates) {
  const float now = time_of(now_step);
  // Forget what no longer exists or is long over, and what the host has put on a new path (a
  // deflected ball is recognised again, and an anticipation of its old path is over).
  std::erase_if(tracked_, [&](const Tracked& t) {
    const SceneThreat* threat = threats.find(t.threat);
    const bool new_path = threat != nullptr && threat->path != t.path;
    if (new_path && t.threat == active_threat_) active_threat_ = 0;
    return threat == nullptr || new_path || now > t.impact_at + 1.0f;
  });
  std::erase_if(ignored_, [&](const Ignored& i) {
    const SceneThreat* threat = threats.find(i.threat);
    return threat == nullptr || threat->path != i.path;
  });
  if (candidates.empty()) return;
  const Vec3 pelvis_scene = placement_.apply(pose_.root_translation);
  for (const SlotId id : candidates) {
    const SceneThreat* found = threats.find(id);
    if (found == nullptr || found->holder != 0) continue;
    const SceneThreat& threat = *found;
    // Cheap cull before anything else: can it come near the body within the horizon at all?
    // (In the scene frame: the placement is a yaw and a shift, which keep horizontal distances.
    // Relative to the character, which walks on until it acts.)
    const float reach = kBodyReach + threat.ball.radius + def_.miss_tolerance_m;
    if (!std::isfinite(horizontal_entry_time(relative_to_frame(threat.ball), pelvis_scene, reach,
                                             def_.recognition_horizon_s))) {
      continue;
    }
    const bool known = std::any_of(tracked_.begin(), tracked_.end(),
                                   [&](const Tracked& t) { return t.threat == id; });
    if (known) continue;
    auto ignored = std::find_if(ignored_.begin(), ignored_.end(),
                                [&](const Ignored& i) { return i.threat == id; });
    if (ignored != ignored_.end() && now < ignored->retry_at) continue;
    const ThreatPrediction p = predict_in_playback_frame(now_step, threat).prediction;
    if (p.will_hit || p.miss_distance <= def_.miss_tolerance_m) {
      if (ignored != ignored_.end()) ignored_.erase(ignored);
      const float decide_at = now + def_.reaction_delay_s;
      tracked_.push_back({id, decide_at, decide_at + kPlantedFootWait, now + p.time, threat.path,
                          Tracked::Status::kPending});
      foresee(now_step, id, threat, decide_at, now + p.time);
    } else if (ignored != ignored_.end()) {
      ignored->retry_at = now + kIgnoreRetry;
    } else {
      ignored_.push_back({id, now + kIgnoreRetry, threat.path});
    }
  }
}

void CharacterController::decide(int64_t now_step, const ThreatMap& threats,
                                 std::vector<SceneEvent>& out) {
  const float now = time_of(now_step);
  // The most urgent threat whose reaction delay has passed.
  Tracked* urgent = nullptr;
  for (Tracked& t : tracked_) {
    if (t.status != Tracked::Status::kPending || t.decide_at > now) continue;
    if (urgent == nullptr || t.impact_at < urgent->impact_at) urgent = &t;
  }
  if (urgent == nullptr) return;
  const SceneThreat* threat = threats.find(urgent->threat);
  if (threat == nullptr || threat->holder != 0) {
    urgent->status = Tracked::Status::kDone;
    return;
  }
  const bool busy = state_ == ControllerState::kAnticipate && active_threat_ != 0 &&
                    now <= active_impact_ + kThreatOverAfter;
  if (busy && urgent->impact_at >= active_impact_ - kReplanMargin) return;  // after this one
  act_on(now_step, *urgent, *threat, out);
}

bool CharacterController::act_on(int64_t now_step, Tracked& tracked, const SceneThreat& threat,
                                 std::vector<SceneEvent>& out) {
  const float now = time_of(now_step);
  // From the host's live pose the anticipation stands on a planted foot: wait for one.
  const bool from_host_pose = follow_host_ && !transition_;
  const int planted = from_host_pose ? planted_foot_side() : kBothFeetPlanted;
  if (planted == kNoFootPlanted && now < tracked.plant_deadline) {
    tracked.decide_at = now + step_;
    return false;
  }
  tracked.status = Tracked::Status::kDone;
  // Three draws per decision, always, so that the stream does not depend on the outcome.
  const bool fail = rng_.uniform(0.0, 1.0) < def_.failure_rate;
  const bool noisy = rng_.uniform(0.0, 1.0) < def_.selection_noise;
  const uint64_t pick = rng_.next();
  // Predict again from where the ball is now: the choice sees what the bake's features saw,
  // relative to the character as it moves now (an anticipation then stops a walk, which only
  // takes it out of a throw aimed at where it was going).
  const FramedPrediction framed = predict_in_playback_frame(now_step, threat);
  const ThreatPrediction& p = framed.prediction;
  if (!p.will_hit && p.miss_distance > def_.miss_tolerance_m) return false;
  // A kind without a classifier is not anticipated; the response still meets it if it hits.
  const std::optional<KindChoice> kind = kind_choice(threat.kind);
  int clip = Candidate::kKeepIdling;
  bool outside = false;
  std::array<double, kFeatureCount> features{};
  if (!fail && planted != kNoFootPlanted && kind) {
    features = choice_features(framed.ball, p, *kind->classifier, outside);
    clip =
        kind->classifier->predict(features, classifier_scratch_->for_classifier(*kind->classifier));
    if (noisy) {
      const std::vector<int>& mask = region_candidates_[static_cast<size_t>(p.region)];
      clip = mask[static_cast<size_t>(pick % mask.size())];
    }
  }
  const SlotId threat_id = tracked.threat;
  const int classifier_clip = clip;
  // A verification foreseen at recognition for this very step and throw decides the choice: the
  // best candidate it found so far plays from the start.
  const bool foreseen =
      !fail && !noisy && kind &&
      foreseen_here(threat_id, now_step, framed.ball, source_at(now_step).start_time);
  if (foreseen) {
    verifying_->playing_clip = clip;
    if (const std::optional<VerifiedCandidate> better = better_than_playing()) {
      clip = better->candidate.clip;
      verifying_->playing_clip = clip;
    }
  } else {
    verifying_.reset();
  }
  SceneEvent e;
  e.type = kind ? SceneEvent::Type::kThreatRecognised : SceneEvent::Type::kThreatKindUnknown;
  e.character = id_;
  e.threat = threat_id;
  e.time = now;
  e.clip = clip;
  e.segment = index_of(p.target);
  e.point = placement_.apply(framed.frame.apply(p.point));
  e.impact_time = now + p.time;
  out.push_back(e);
  // The scenario a what-if of this choice runs: the ball and the playback now, in its frame.
  Decision decision;
  decision.scenario.ball = framed.ball;
  decision.scenario.impact_time = p.time;
  decision.scenario.duration = kDecisionDuration;
  decision.candidate.clip = clip;
  decision.step = now_step;
  decision.frame = framed.frame;
  decision.threat = threat_id;
  if (shows_own_idle()) {
    // From the idle: restart its playback here, so that the motion from now on is the what-if's
    // (whose idle starts at the scenario's phase), step for step.
    idle_.start_time = source_at(now_step).start_time;
    base_start_ = now_step;
    motion_changed();
  }
  decision.scenario.start_phase = from_host_pose ? 0.0f : source_at(now_step).start_time;
  decision.classifier_choice.clip = classifier_clip;
  decision.outside_training = outside;
  if (clip != classifier_clip) decision.switched_step = now_step;
  last_decision_ = decision;
  // The what-if simulates from the idle: a choice made from anything else is played as it is.
  if (!foreseen && verify_enabled_ && shows_own_idle() && !response_ && kind && !fail && !noisy &&
      planted != kNoFootPlanted) {
    start_verification(decision, *kind->what_if, *kind->classifier, features, p.region,
                       now + p.time, threat.path);
  }
  // A switch to a verified candidate names the target this recognition predicted, as this
  // choice's anticipation does.
  if (verifying_ && verifying_->threat == threat_id) {
    verifying_->target_segment = e.segment;
    verifying_->target_point = e.point;
  }
  if (clip == Candidate::kKeepIdling) return false;
  if (from_host_pose) capture_stance(/*coasting=*/true);
  if (!plan_into(now_step, clip, p.time, planted)) return false;
  // A threat this re-plan turns away from is looked at again once this one is over.
  for (Tracked& t : tracked_) {
    if (t.threat == active_threat_ && t.threat != threat_id) t.status = Tracked::Status::kPending;
  }
  tracked.status = Tracked::Status::kActing;
  active_threat_ = threat_id;
  active_impact_ = now + p.time;
  e.type = SceneEvent::Type::kAnticipationStarted;
  out.push_back(e);
  return true;
}

std::array<double, kFeatureCount> CharacterController::choice_features(const ThreatDef& ball,
                                                                       const ThreatPrediction& p,
                                                                       const Classifier& classifier,
                                                                       bool& outside) const {
  std::array<double, kFeatureCount> f = threat_features(ball, p, assets_.what_if->size_scale);
  outside = project_into_training(f, classifier.def().scaling);
  return f;
}

// ---- verification ---------------------------------------------------------------------------

void CharacterController::enable_verification(bool on) {
  verify_enabled_ = on;
  if (!on) verifying_.reset();
  if (on && !what_if_scratch_) {
    what_if_scratch_ = std::make_unique<SynthesisScratch>(rig_.skeleton->joint_count());
  }
}

// The shortlist: the classifier's own choice first (what plays if nothing better is found), then
// its best-ranked candidates of the threat's mask (the bake's), up to verify_candidates.
void CharacterController::start_verification(const Decision& decision, const WhatIfContext& what_if,
                                             const Classifier& classifier,
                                             std::span<const double> features, Region region,
                                             float impact_at, uint32_t path) {
  ranked_.resize(static_cast<size_t>(classifier.class_count()));
  classifier.rank(features, classifier_scratch_->for_classifier(classifier), ranked_);
  const std::vector<int>& mask = region_candidates_[static_cast<size_t>(region)];
  shortlist_.assign(1, decision.candidate.clip);
  for (int32_t label : ranked_) {
    if (static_cast<int>(shortlist_.size()) >= def_.verify_candidates) break;
    const bool masked = std::find(mask.begin(), mask.end(), label) != mask.end();
    if (masked && label != decision.candidate.clip) shortlist_.push_back(label);
  }
  auto started =
      Verification::start(what_if, decision.scenario, shortlist_, what_if_scratch_.get());
  if (!started.ok()) return;  // the scenario is the decision's, which the what-if takes
  verifying_.emplace(Verifying{std::move(started).value(), decision.threat, path, impact_at,
                               decision.candidate.clip});
}

// Runs the verification in this step's budget. It is dropped when it can no longer change what
// the character does: the threat is gone or on a new path (its scenario is stale), the body is
// responding, or the impact is too close for a switch to help.
void CharacterController::verify(int64_t now_step, const ThreatMap& threats, int64_t budget,
                                 std::vector<SceneEvent>& out) {
  verify_spent_ = 0;
  if (!verifying_) return;
  const SceneThreat* threat = threats.find(verifying_->threat);
  const float now = time_of(now_step);
  const bool stale = threat == nullptr || threat->path != verifying_->path;
  if (stale || response_ || verifying_->impact_at - now < kMinSwitchLead) {
    verifying_.reset();
    return;
  }
  if (budget <= 0) return;
  verify_spent_ = verifying_->verification.advance(budget);
  // Each candidate that beats what plays is switched to at once: the earlier the switch, the
  // fewer frames of the old motion it costs. The classifier's choice is simulated first, so
  // what plays is always known before anything replaces it.
  // Before the choice (a verification foreseen at recognition) nothing plays yet.
  if (verifying_->decide_step < 0 || now_step > verifying_->decide_step) {
    if (const std::optional<VerifiedCandidate> better = better_than_playing()) {
      switch_to_verified(now_step, *better, out);
    }
  }
  if (verifying_->verification.done() && now_step >= verifying_->decide_step) verifying_.reset();
}

// The best candidate simulated, when it is strictly better than the one playing (whose damage
// is unknown, and so beatable, only when its what-if failed).
std::optional<VerifiedCandidate> CharacterController::better_than_playing() const {
  const std::optional<VerifiedCandidate> best = verifying_->verification.best();
  if (!best || best->candidate.clip == verifying_->playing_clip) return std::nullopt;
  float playing = std::numeric_limits<float>::infinity();
  for (const VerifiedCandidate& c : verifying_->verification.candidates()) {
    if (c.simulated && c.candidate.clip == verifying_->playing_clip) playing = c.damage;
  }
  if (!(best->damage < playing)) return std::nullopt;
  return best;
}

// Whether the verification under way was foreseen for a choice at this step against this very
// throw: the same ball, bit for bit, and the same idle phase.
bool CharacterController::foreseen_here(SlotId threat, int64_t now_step, const ThreatDef& ball,
                                        float phase) const {
  if (!verifying_ || verifying_->threat != threat || verifying_->decide_step != now_step) {
    return false;
  }
  const Scenario& s = verifying_->verification.scenario();
  return s.ball.position == ball.position && s.ball.velocity == ball.velocity &&
         s.start_phase == phase;
}

// The reaction delay is time the character idles anyway: the choice it will make can be
// verified during it. The ball is flown to the step of the choice and the idle played to it
// (both exactly as they will be, unless the host changes the ball's course), and the
// classifier's shortlist for that throw is simulated from now on.
void CharacterController::foresee(int64_t now_step, SlotId id, const SceneThreat& threat,
                                  float decide_at, float impact_at) {
  if (!verify_enabled_ || !shows_own_idle() || response_ || verifying_) return;
  const std::optional<KindChoice> kind = kind_choice(threat.kind);
  if (!kind) return;
  const int64_t decide_step =
      static_cast<int64_t>(std::ceil(static_cast<double>(decide_at) / step_ - 1e-4));
  if (decide_step <= now_step) return;  // no delay: the choice verifies for itself
  BallFlight flight = BallFlight::of(threat.ball);
  for (int64_t s = now_step; s < decide_step; ++s) flight.advance(step_);
  const Transform frame = source_at(decide_step).placement;
  const ThreatDef ball = to_frame(to_model(with_state(threat.ball, flight)), frame);
  // Against the idle's pose then.
  sample_playback(idle_, static_cast<float>(decide_step - base_start_) * step_, work_pose_);
  local_to_model(*rig_.skeleton, work_pose_, work_model_);
  const ThreatPrediction p = predict_in_frame(frame, work_model_, ball);
  if (!p.will_hit && p.miss_distance > def_.miss_tolerance_m) return;
  bool outside = false;
  const std::array<double, kFeatureCount> features =
      choice_features(ball, p, *kind->classifier, outside);
  Decision d;
  d.scenario.ball = ball;
  d.scenario.impact_time = p.time;
  d.scenario.duration = kDecisionDuration;
  d.scenario.start_phase = source_at(decide_step).start_time;
  d.candidate.clip =
      kind->classifier->predict(features, classifier_scratch_->for_classifier(*kind->classifier));
  d.threat = id;
  start_verification(d, *kind->what_if, *kind->classifier, features, p.region, impact_at,
                     threat.path);
  if (verifying_) verifying_->decide_step = decide_step;
}

// The verified candidate is played as if it had been chosen at the decision: its transition is
// planned from the idle as the decision left it (the what-if's source and timing), started at
// the decision's step, and crossfaded into from what the character shows now. Once the
// crossfade is over the motion is the what-if's, step for step; a switch a few frames after
// the choice costs only those frames.
void CharacterController::switch_to_verified(int64_t now_step, const VerifiedCandidate& best,
                                             std::vector<SceneEvent>& out) {
  if (!last_decision_ || last_decision_->threat != verifying_->threat ||
      base_start_ != last_decision_->step || returning_) {
    return;  // the idle has moved on since the choice: its what-if is not this motion's
  }
  const Decision& d = *last_decision_;
  const int clip = best.candidate.clip;
  std::optional<Transition> planned;
  if (clip != Candidate::kKeepIdling) {
    TransitionTiming timing = model_def_->timing;
    timing.apex_at = d.scenario.impact_time;
    auto tr = Transition::plan(rig_, idle_, assets_.library->clip(clip), 0.0f, timing, scratch_);
    if (!tr.ok()) return;
    planned.emplace(std::move(tr).value());
  }
  fade_from_ = pose_;
  fade_start_ = time_of(now_step);
  fade_length_ = def_.replan_blend_s;
  transition_ = std::move(planned);
  transition_start_ = d.step;
  active_clip_ = clip;
  motion_changed();
  last_decision_->candidate = best.candidate;
  last_decision_->switched_step = now_step;
  verifying_->playing_clip = clip;
  const SlotId threat = verifying_->threat;
  if (clip == Candidate::kKeepIdling) {
    // Back to the idle the choice left playing; settle() ends the anticipation.
    if (active_threat_ == threat) active_threat_ = 0;
    return;
  }
  for (Tracked& t : tracked_) {
    if (t.threat == threat) t.status = Tracked::Status::kActing;
  }
  if (!response_) state_ = ControllerState::kAnticipate;
  active_threat_ = threat;
  active_impact_ = verifying_->impact_at;
  SceneEvent e;
  e.type = SceneEvent::Type::kAnticipationStarted;
  e.character = id_;
  e.threat = threat;
  e.time = time_of(now_step);
  e.clip = clip;
  e.segment = verifying_->target_segment;
  e.point = verifying_->target_point;
  e.impact_time = verifying_->impact_at;
  out.push_back(e);
}

bool CharacterController::plan_into(int64_t now_step, int clip, float time_to_impact,
                                    int planted_side) {
  const ClipPlayback source = source_at(now_step);
  TransitionTiming timing = model_def_->timing;
  timing.apex_at = time_to_impact;
  auto planned = Transition::plan(rig_, source, assets_.library->clip(clip), 0.0f, timing, scratch_,
                                  planted_side);
  // The bake planned every clip from the idle; should one fail from elsewhere, keep the motion.
  if (!planned.ok()) return false;
  // Mid-motion (a re-plan, a fade from the ragdoll): crossfade from what is shown now.
  play(now_step, std::move(planned).value(), &pose_, Playing::kAnticipation);
  active_clip_ = clip;
  if (!response_) state_ = ControllerState::kAnticipate;
  return true;
}

// `planned`, a transition into `kind`, plays from now_step on. With `crossfade_from`, and mid-
// motion (a transition or a crossfade playing), it crossfades from that pose over replan_blend_s,
// as the motion cannot jump; without, the transition starts on what is shown.
void CharacterController::play(int64_t now_step, Transition&& planned, const Pose* crossfade_from,
                               Playing kind) {
  if (crossfade_from != nullptr && (transition_ || fade_length_ > 0.0f)) {
    fade_from_ = *crossfade_from;
    fade_start_ = time_of(now_step);
    fade_length_ = def_.replan_blend_s;
  }
  transition_.emplace(std::move(planned));
  transition_start_ = now_step;
  returning_ = kind == Playing::kReturn;
  reacting_ = kind == Playing::kReaction;
  motion_changed();
}

void CharacterController::return_to_idle(int64_t now_step) {
  const Library& lib = *assets_.library;
  const ClipPlayback source = source_at(now_step);
  TransitionTiming timing = model_def_->timing;
  timing.apex_at = -1.0f;
  // Back into the idle clip, or into the host's pose as it is now (frozen for the blend).
  const int stance = follow_host_ ? capture_stance(/*coasting=*/false) : -1;
  const Clip& target =
      stance >= 0 ? *stances_[static_cast<size_t>(stance)] : lib.clip(lib.idle_index());
  auto planned = Transition::plan(rig_, source, target, 0.0f, timing, scratch_);
  if (!planned.ok()) {
    // Crossfade onto the idle (or the host's pose) where the character stands instead.
    fade_from_ = pose_;
    fade_start_ = time_of(now_step);
    fade_length_ = def_.return_blend_s;
    idle_ = ClipPlayback{&lib.clip(lib.idle_index()), 0.0f, 1.0f, source.placement};
    base_start_ = now_step;
    transition_.reset();
    stance_in_use_ = -1;
    returning_ = false;
    reacting_ = false;
    motion_changed();
    return;
  }
  stance_in_use_ = stance;
  play(now_step, std::move(planned).value(), nullptr, Playing::kReturn);
  active_threat_ = 0;
  if (!response_) state_ = ControllerState::kRecover;
}

// Once the balls that touched the body can touch it no more, the body reacts to the hit: from
// this step on the ragdoll tracks a reaction clip instead of the motion it was hit in (its gains
// still ramping back up from the impact), and the reaction returns to the idle as an
// anticipation does. The what-if a choice was baked with ends when the ball can no longer reach
// the body, so what the reaction does after that is not part of the damage a choice is scored by.
void CharacterController::react_to_hit(int64_t now_step, std::vector<SceneEvent>& out) {
  // Nothing has touched the body yet (a claimed ball that missed): nothing to react to.
  if (!reactions_ || reacted_ || last_contact_ < 0.0f) return;
  const ContactReport report = response_->report(assets_.what_if->work_of(active_clip_));
  if (!report.contact || report.first_segment < 0) return;
  reacted_ = true;
  // An anticipation of another threat, chosen during the response, plays on.
  const bool hit_by_active = active_threat_ == 0 || active_threat_ == host_threat_ ||
                             std::any_of(held_.begin(), held_.end(),
                                         [&](const Held& h) { return h.threat == active_threat_; });
  if (!hit_by_active) return;
  const int clip =
      reactions_->choose(static_cast<Segment>(report.first_segment), report.total_impulse);
  if (clip < 0) return;
  // On the host's animation, the reaction starts from the host's pose now.
  if (follow_host_ && !transition_) capture_stance(/*coasting=*/false);
  TransitionTiming timing = model_def_->timing;
  timing.balance_time = 0.0f;  // a reaction answers the hit: no weight shift before it
  timing.blend_time = kReactionBlend;
  timing.apex_at = -1.0f;  // at its own pace
  auto planned = Transition::plan(rig_, source_at(now_step), reactions_->library().clip(clip), 0.0f,
                                  timing, scratch_);
  if (!planned.ok()) return;  // keep the motion: the body still takes the hit physically
  // From the motion the ragdoll tracked this step (not its pose), so that its target does not
  // jump nor give in to the hit.
  animate(now_step, work_pose_);
  play(now_step, std::move(planned).value(), &work_pose_, Playing::kReaction);
  SceneEvent e;
  e.type = SceneEvent::Type::kReaction;
  e.character = id_;
  e.threat = response_->ledger().contact ? first_threat_ : host_threat_;
  e.time = time_of(now_step);
  e.clip = clip;
  e.segment = report.first_segment;
  e.point = placement_.apply(report.first_point);
  e.impulse = placement_.rotation * report.total_impulse;
  out.push_back(e);
}

Status CharacterController::set_reactions(const Library* reactions) {
  if (reactions == nullptr) {
    reactions_.reset();
    return {};
  }
  // The reactions play on the skeleton the character's clips play on (a sized character's own).
  auto made = HitReactions::create(*reactions, assets_.library->skeleton());
  if (!made.ok()) return made.error();
  reactions_.emplace(std::move(made).value());
  return {};
}

// Moves the state machine on when nothing new happens: back to the idle after the apex once the
// threat is over, and into the idle once the return transition has blended.
void CharacterController::settle(int64_t now_step, std::vector<SceneEvent>& out) {
  const float now = time_of(now_step);
  if (fade_length_ > 0.0f && now - fade_start_ >= fade_length_) fade_length_ = 0.0f;
  auto local_time = [&] { return static_cast<float>(now_step - transition_start_) * step_; };
  if (transition_ && !returning_ && reacting_) {
    // A reaction plays to its end (each ends at the neutral stance), blending into the idle
    // over its last moments.
    if (local_time() >= transition_->end_time() - model_def_->timing.blend_time) {
      return_to_idle(now_step);
    }
  } else if (transition_ && !returning_) {
    const float t = local_time();
    const bool over = active_threat_ == 0 || now > active_impact_ + kThreatOverAfter;
    const bool past_apex =
        t >= transition_->apex_time() + def_.apex_hold_s || t >= transition_->end_time();
    if (over && past_apex) return_to_idle(now_step);
  }
  if (transition_ && returning_ && local_time() >= transition_->blend_end()) {
    if (follow_host_) {
      adopt_return_alignment(now_step);
    } else {
      idle_ = transition_->example_playback_at(local_time());
      base_start_ = now_step;
    }
    transition_.reset();
    stance_in_use_ = -1;
    returning_ = false;
    motion_changed();
  }
  if (!response_ && !transition_ && fade_length_ == 0.0f && state_ != ControllerState::kIdle) {
    state_ = ControllerState::kIdle;
    // The host's placements are followed again from the next one, from standing.
    velocity_step_ = -1;
    frame_velocity_ = Vec3::Zero();
    active_clip_ = -1;
    active_threat_ = 0;
    SceneEvent e;
    e.type = SceneEvent::Type::kRecovered;
    e.character = id_;
    e.time = now;
    out.push_back(e);
  }
}

// ---- response -------------------------------------------------------------------------------

bool CharacterController::spent(const ThreatDef& ball) const {
  const bool on_floor = ball.position.y() <= ball.radius + 0.02f;
  return on_floor && ball.velocity.norm() < kMinThreatSpeed;
}

// The motion's capsules at a step ahead. They are kept by step until the motion changes
// (motion_changed()), so the next host step's sweep reuses the steps it looked at before.
const PlacedCapsules& CharacterController::capsules_ahead(int64_t s) {
  // Grown once, the first time a ball comes near: idle characters never pay for it. 32 steps hold
  // a 60 Hz host step and the lead with room; a longer look-ahead still works, recomputing.
  if (ahead_.empty()) {
    ahead_.resize(32);
    for (AheadFrame& f : ahead_) f.pose = Pose(rig_.skeleton->joint_count());
  }
  AheadFrame& f = ahead_[static_cast<size_t>(s) % ahead_.size()];
  if (f.step != s || f.motion != motion_version_) {
    animate(s, f.pose);
    local_to_model(*rig_.skeleton, f.pose, work_model_);
    f.capsules = place_capsules(*assets_.body, work_model_);
    f.step = s;
    f.motion = motion_version_;
  }
  return f.capsules;
}

// The model transforms of the motion at step s (from the claim sweep's frames when it has them).
void CharacterController::motion_model_at(int64_t s, std::vector<Transform>& out) {
  const AheadFrame* f = synthesised(s);
  if (f == nullptr) animate(s, work_pose_);
  local_to_model(*rig_.skeleton, f != nullptr ? f->pose : work_pose_, out);
}

// The frame at step s, if a sweep synthesised it for the motion as it stands; else null.
const CharacterController::AheadFrame* CharacterController::synthesised(int64_t s) const {
  if (ahead_.empty()) return nullptr;
  const AheadFrame& f = ahead_[static_cast<size_t>(s) % ahead_.size()];
  return f.step == s && f.motion == motion_version_ ? &f : nullptr;
}

// The what-if's rule, at the end of a host step: a free ball whose flight may touch the motion's
// capsules (widened by the model's margin) at step e takes the body to the ragdoll at e minus
// the lead, or now if that has passed. The sweep looks at the motion the character will play
// over the next host step (as long as this one) and the lead; the frames are this character's
// own motion, as the what-if sweeps its candidate's.
void CharacterController::plan_claims(int64_t now_step, int window, const ThreatMap& threats,
                                      std::span<const SlotId> candidates,
                                      std::vector<ThreatHandover>& handovers) {
  claims_.clear();
  if (candidates.empty()) return;
  const int lead = model_def_->lead_steps();
  const int last = std::max(window, 1) + lead;
  const Vec3 pelvis_scene = placement_.apply(pose_.root_translation);
  // Capsules now, and at the steps ahead (synthesised only when a ball comes near).
  std::optional<PlacedCapsules> current;
  auto capsules_at = [&](int k) -> const PlacedCapsules& {
    if (k == 0 || response_) {
      if (!current) {
        // A copy: a long look-ahead may reuse the cached frame's slot during the sweep.
        const AheadFrame* f = response_ ? nullptr : synthesised(now_step);
        current = f != nullptr ? f->capsules : place_capsules(*assets_.body, model_now());
      }
      return *current;
    }
    return capsules_ahead(now_step + k);
  };
  // The nearest step ahead already synthesised (by this sweep or the last host step's), else
  // the body now: the sweep's surface bound counts the steps from there.
  auto known_near = [&](int k) -> KnownSurface {
    if (response_) return {&capsules_at(0), 0};
    for (int d = 0; d < k; ++d) {
      if (const AheadFrame* f = synthesised(now_step + k - d)) return {&f->capsules, k - d};
      if (const AheadFrame* f = synthesised(now_step + k + d)) return {&f->capsules, k + d};
    }
    return {&capsules_at(0), 0};
  };
  for (const SlotId id : candidates) {
    const SceneThreat* found = threats.find(id);
    // A ball whose contacts the host reports never joins the character's physics.
    if (found == nullptr || found->holder != 0 || found->flight.host_contact) continue;
    const SceneThreat& threat = *found;
    const float reach = kBodyReach + threat.ball.radius + model_def_->sweep_margin;
    const float horizon = static_cast<float>(last) * step_;
    // Swept relative to the character, which walks on until the response stops it; the response
    // takes the ball as it really flies.
    const ThreatDef relative = relative_to_frame(threat.ball);
    if (!std::isfinite(horizontal_entry_time(relative, pelvis_scene, reach, horizon))) continue;
    const ThreatDef ball = to_model(threat.ball);
    if (spent(ball)) continue;
    SweepQuery query;
    query.last = last;
    query.step = step_;
    query.margin = model_def_->sweep_margin;
    query.pelvis_origin = capsules_at(0).root;
    query.pelvis_travel = response_ ? 0.0f : assets_.what_if->pelvis_speed * horizon;
    // While responding, the ragdoll's pose stands in for the motion. Else the body's surface gets
    // no farther from where it is now than its fastest point allows: a step ahead is synthesised
    // only while the ball is that close.
    query.surface_origin = &capsules_at(0);
    query.surface_speed = response_ ? 0.0f : assets_.what_if->surface_speed;
    const SweepResult hit =
        sweep_threat(BallFlight::of(to_model(relative)), query, capsules_at, known_near);
    if (!hit.touches()) continue;
    const Claim claim{id, now_step + std::max(0, hit.contact_step - lead), now_step, ball};
    if (claim.step == now_step) {
      take(claim, threats, handovers);
    } else {
      claims_.push_back(claim);
    }
  }
  model_valid_ = false;
}

// Begins the response at the claim's step (if none runs) and takes the ball into it, flown to
// that step as the scene flew it.
void CharacterController::take(const Claim& claim, const ThreatMap& threats,
                               std::vector<ThreatHandover>& handovers) {
  const SceneThreat* threat = threats.find(claim.threat);
  if (threat == nullptr || threat->holder != 0) return;
  for (const ThreatHandover& h : handovers) {
    if (h.threat == claim.threat && h.kind == ThreatHandover::Kind::kBorrow) return;
  }
  if (!response_ && !begin_response(claim.step, response_model_for(threat->kind))) {
    return;  // the ball flies through
  }
  BallFlight flight = BallFlight::of(claim.ball);
  for (int64_t s = claim.from; s < claim.step; ++s) flight.advance(step_);
  auto added = response_->hold(with_state(claim.ball, flight));
  if (!added.ok()) return;
  held_.push_back({claim.threat, *added});
  settling_ = false;
  if (first_threat_ == 0) first_threat_ = claim.threat;
  handovers.push_back({ThreatHandover::Kind::kBorrow, claim.threat, to_scene(claim.ball)});
}

// The response starts on the motion at step s, moving as from step s - 1: what the what-if
// builds its ragdoll on.
bool CharacterController::begin_response(int64_t s, const ResponseModel& model) {
  const Skeleton& skeleton = *rig_.skeleton;
  motion_model_at(s, work_model_);
  motion_model_at(s - 1, previous_model_);
  // The host walks the frame: one step earlier the body stood the frame's travel back, so that
  // the ragdoll begins at the walk's speed, as carry_host_walk goes on to carry it.
  if (follow_host_ && !transition_) {
    const Vec3 travel = placement_.rotation.conjugate() * (frame_velocity_ * step_);
    for (Transform& t : previous_model_) t.translation -= travel;
  }
  auto begun =
      PhysicalResponse::begin(model, skeleton, *assets_.body, work_model_, previous_model_);
  if (!begun.ok()) return false;
  response_ = std::move(begun).value();
  held_.clear();
  response_start_ = s;
  response_walk_ = Transform::identity();
  last_contact_ = -1.0f;
  ledger_total_ = 0.0f;
  first_threat_ = 0;
  settling_ = false;
  reacted_ = false;
  state_ = ControllerState::kRespond;
  return true;
}

// A response the claim began before any contact holds a body still walking: until the first
// contact the body walks on at the speed the host's placements last moved it (the frame itself
// stays put: the balls are held in it), so that it meets the ball where the walk takes it, as
// the prediction foresaw. From the contact on, it stays where the walk had taken it.
void CharacterController::carry_host_walk(int64_t s, std::vector<Transform>& model) {
  const bool untouched = last_contact_ < 0.0f && response_->ledger().total_magnitude() == 0.0f;
  if (follow_host_ && !transition_ && untouched) {
    const float walked = static_cast<float>(s - response_start_) * step_;
    response_walk_.translation = placement_.rotation.conjugate() * (walked * frame_velocity_);
  }
  if (response_walk_.translation.isZero()) return;
  for (Transform& t : model) t.translation += response_walk_.translation;
}

// Whether a held ball, flying free from where it is now, could touch the body (as it stands now)
// within the release look-ahead.
bool CharacterController::can_touch_soon() {
  if (held_.empty()) return false;
  // The pose this step ended in (model_now(): the ragdoll's, just read back).
  const PlacedCapsules capsules = place_capsules(*assets_.body, model_now());
  SweepQuery query;
  query.last = static_cast<int>(std::ceil(kReleaseLookahead / step_));
  query.pelvis_origin = capsules.root;
  query.pelvis_travel = 0.0f;  // the body as it stands now
  for (const Held& h : held_) {
    const ThreatDef ball = response_->ball_state(h.index);
    if (spent(ball)) continue;
    const float reach =
        kBodyReach + ball.radius + model_def_->sweep_margin + ball.velocity.norm() * step_;
    if (!std::isfinite(horizontal_entry_time(ball, capsules.root, reach, kReleaseLookahead))) {
      continue;
    }
    if (response_
            ->sweep_held(h.index, query, [&](int) -> const PlacedCapsules& { return capsules; })
            .touches()) {
      return true;
    }
  }
  return false;
}

void CharacterController::end_response(int64_t now_step, std::vector<ThreatHandover>& handovers,
                                       std::vector<SceneEvent>& out) {
  const ContactReport report = response_->report(assets_.what_if->work_of(active_clip_));
  if (report.contact) {
    SceneEvent e;
    e.type = SceneEvent::Type::kContact;
    e.character = id_;
    e.threat = response_->ledger().contact ? first_threat_ : host_threat_;
    e.time = time_of(response_start_) + report.first_time;
    e.segment = report.first_segment;
    e.point = placement_.apply(report.first_point);
    e.impulse = placement_.rotation * report.total_impulse;
    e.damage = report.damage;
    out.push_back(e);
  }
  // The threat that was anticipated is over once the body let go of it (one chosen for during
  // the response is not).
  for (const Held& h : held_) {
    if (h.threat == active_threat_) active_threat_ = 0;
  }
  give_back_threats(handovers);
  // The frame moves to where the walk took the body (carry_host_walk) and the response moved it
  // on the floor (its steps, or where it fell).
  response_walk_.translation += response_displacement();
  placement_ = placement_ * response_walk_;
  fade_from_ = pose_;
  reframe(response_walk_.inverse(), fade_from_);
  // What the host reads this step is the same body in the moved frame, not a jump.
  pose_ = fade_from_;
  model_valid_ = false;
  response_walk_ = Transform::identity();
  const bool stepped = !knocked_down_ && response_->stance().steps_taken() > 0 && !follow_host_;
  if (stepped && step_into_motion(now_step, fade_from_)) {
    fade_length_ = 0.0f;  // the transition starts on the body's own stance
  } else {
    fade_start_ = time_of(now_step);
    fade_length_ = def_.return_blend_s;
  }
  if (host_threat_ != 0 && host_threat_ == active_threat_) active_threat_ = 0;
  response_.reset();
  knocked_down_ = false;
  host_threat_ = 0;
  motion_changed();
  state_ = ControllerState::kRecover;
}

// A body that stepped ends its response with its feet where the steps put them, wider or
// narrower than the motion's. A crossfade into the motion would slide them there (0.4 m and more
// after a caught push); a transition from the body's stance into the motion aligns the motion on
// the support foot and steps the other one, as the return from a host's pose does. The motion
// goes on from where it is: the idle, or the reaction or anticipation playing.
bool CharacterController::step_into_motion(int64_t now_step, const Pose& stance) {
  const Library& lib = *assets_.library;
  const Clip* into = &lib.clip(lib.idle_index());
  float into_time = idle_.clip_time(static_cast<float>(now_step - base_start_) * step_);
  if (transition_) {
    const ClipPlayback playing =
        transition_->example_playback_at(static_cast<float>(now_step - transition_start_) * step_);
    into = playing.clip;
    into_time = playing.start_time;
  }
  const int slot = freeze_stance(stance);
  if (slot < 0) return false;
  const ClipPlayback from{&*stances_[static_cast<size_t>(slot)], 0.0f, 1.0f, Transform::identity()};
  TransitionTiming timing = model_def_->timing;
  timing.apex_at = -1.0f;
  auto planned = Transition::plan(rig_, from, *into, into_time, timing, scratch_);
  if (!planned.ok()) return false;
  Playing kind = Playing::kAnticipation;
  if (!transition_ || returning_) {
    kind = Playing::kReturn;
  } else if (reacting_) {
    kind = Playing::kReaction;
  }
  stance_in_use_ = slot;
  play(now_step, std::move(planned).value(), nullptr, kind);
  return true;
}

Vec3 CharacterController::response_displacement() const {
  if (!knocked_down_) return response_->stance().displacement();
  const Ragdoll& body = response_->ragdoll();
  Vec3 lying = body.body_transform(Segment::kPelvis).translation -
               body.target_transform(Segment::kPelvis).translation;
  lying.y() = 0.0f;
  return lying;
}

bool CharacterController::get_up(int64_t now_step, std::vector<ThreatHandover>& handovers,
                                 std::vector<SceneEvent>& out) {
  if (!knocked_down_ || !response_) return false;
  end_response(now_step, handovers, out);
  return true;
}

void CharacterController::give_back_threats(std::vector<ThreatHandover>& handovers) {
  for (const Held& h : held_) {
    handovers.push_back(
        {ThreatHandover::Kind::kGiveBack, h.threat, to_scene(response_->ball_state(h.index))});
  }
  held_.clear();
  claims_.clear();
}

// ---- the host's placement and pose ----------------------------------------------------------

// The idle plays on from where it is at step s, in the character's frame itself (no offset left
// by an earlier transition: the frame has just been set, or the host's pose was shown).
void CharacterController::restart_idle(int64_t s) {
  idle_.start_time = idle_.clip_time(static_cast<float>(s - base_start_) * step_);
  idle_.placement = Transform::identity();
  base_start_ = s;
}

// The ball as the character sees it while it walks: its velocity less the frame's. Once the
// character acts its frame stands still, whatever the host's placements do.
ThreatDef CharacterController::relative_to_frame(const ThreatDef& scene_ball) const {
  ThreatDef out = scene_ball;
  out.velocity -= frame_velocity();
  return out;
}

void CharacterController::track_feet() {
  if (feet_step_ == now_step_) return;
  const std::vector<Transform>& model = model_now();
  feet_before_ = feet_now_;
  feet_before_step_ = feet_step_;
  for (int side = 0; side < 2; ++side) {
    feet_now_[static_cast<size_t>(side)] = placement_.apply(foot_middle(model, side));
  }
  feet_step_ = now_step_;
}

// Which feet of the host's pose stand: still since the last host step that looked (seen from
// the scene, so a foot the walk carries along is not planted), and no higher than the other foot
// by more than kPlantedFootHeight. Heights are compared between the feet, not with the rest
// pose: a host's rig retargeted onto the canonical one need not put its soles at y = 0.
int CharacterController::planted_foot_side() const {
  if (feet_before_step_ < 0 || feet_step_ <= feet_before_step_) return kBothFeetPlanted;
  const float dt = static_cast<float>(feet_step_ - feet_before_step_) * step_;
  const float lowest = std::min(feet_now_[0].y(), feet_now_[1].y());
  std::array<bool, 2> planted{};
  for (size_t side = 0; side < 2; ++side) {
    const bool low = feet_now_[side].y() <= lowest + kPlantedFootHeight;
    const bool still = (feet_now_[side] - feet_before_[side]).norm() <= kPlantedFootSpeed * dt;
    planted[side] = low && still;
  }
  if (planted[0] && planted[1]) return kBothFeetPlanted;
  if (planted[0]) return kLeftLeg;
  if (planted[1]) return kRightLeg;
  return kNoFootPlanted;
}

// The host's pose now as a clip, in the slot no transition plays. `coasting`: the pose carries
// on at the velocities of the host's last two poses (and of the frame), easing to rest over
// kCoastTime, so that an anticipation from a walk does not start with a jolt; else one pose held.
int CharacterController::capture_stance(bool coasting) {
  const int slot = stance_in_use_ == 0 ? 1 : 0;
  if (!coasting || host_pose_steps_ == 0) {
    // The host's pose was validated on the way in, so this does not fail; if it did, the slot's
    // earlier stance (or none, and the plan then fails) would stay.
    (void)freeze_stance(host_pose_);
    stance_in_use_ = slot;
    return slot;
  }
  const size_t joints = host_pose_.rotations.size();
  const int frames = static_cast<int>(kCoastTime * kCoastFrameRate) + 1;
  const float host_dt = static_cast<float>(host_pose_steps_) * step_;
  // The root's velocity in the character's frame: the pose's own, plus the frame's walk.
  const Vec3 root_velocity =
      (host_pose_.root_translation - host_pose_before_.root_translation) / host_dt +
      placement_.rotation.conjugate() * frame_velocity_;
  RawClip raw;
  raw.name = "host_pose";
  raw.frame_rate = kCoastFrameRate;
  raw.root_translations.reserve(static_cast<size_t>(frames));
  raw.rotations.reserve(static_cast<size_t>(frames) * joints);
  for (int f = 0; f < frames; ++f) {
    // Distance covered at a velocity falling linearly to zero at kCoastTime, in host steps.
    const float t = static_cast<float>(f) / kCoastFrameRate;
    const float covered = t - t * t / (2.0f * kCoastTime);
    raw.root_translations.push_back(host_pose_.root_translation + covered * root_velocity);
    for (size_t j = 0; j < joints; ++j) {
      const Quat q = host_pose_.rotations[j];
      Quat delta = q * host_pose_before_.rotations[j].conjugate();
      if (delta.w() < 0.0f) delta.coeffs() = -delta.coeffs();
      const Eigen::AngleAxisf turn(delta);
      raw.rotations.push_back(
          (Quat(Eigen::AngleAxisf(turn.angle() * covered / host_dt, turn.axis())) * q)
              .normalized());
    }
  }
  // As above: validated input; a failed build leaves the slot as it was.
  if (auto clip = Clip::build(raw, rig_.skeleton->joint_count()); clip.ok()) {
    stances_[static_cast<size_t>(slot)].emplace(std::move(clip).value());
  }
  stance_in_use_ = slot;
  return slot;
}

// `pose` held still as a clip, in the slot no transition plays; -1 if it makes no clip.
int CharacterController::freeze_stance(const Pose& pose) {
  const int slot = stance_in_use_ == 0 ? 1 : 0;
  RawClip raw;
  raw.name = "stance";
  raw.frame_rate = kCoastFrameRate;
  raw.root_translations = {pose.root_translation, pose.root_translation};
  raw.rotations.reserve(2 * pose.rotations.size());
  for (int f = 0; f < 2; ++f) {
    raw.rotations.insert(raw.rotations.end(), pose.rotations.begin(), pose.rotations.end());
  }
  auto clip = Clip::build(raw, rig_.skeleton->joint_count());
  if (!clip.ok()) return -1;
  stances_[static_cast<size_t>(slot)].emplace(std::move(clip).value());
  return slot;
}

// The return into the host's pose has blended: the frame moves to where the return put the
// host's pose (the anticipation may have stepped aside), and the character crossfades from the
// frozen pose into the host's live one.
void CharacterController::adopt_return_alignment(int64_t now_step) {
  const Transform alignment = transition_->alignment();
  placement_ = placement_ * alignment;
  fade_from_ = pose_;
  reframe(alignment.inverse(), fade_from_);
  fade_start_ = time_of(now_step);
  fade_length_ = def_.return_blend_s;
  pose_ = fade_from_;
  model_valid_ = false;
}

void CharacterController::set_host_placement(int64_t now_step, const Transform& placement,
                                             std::vector<ThreatHandover>& handovers,
                                             std::vector<SceneEvent>& out) {
  if ((placement.translation - placement_.translation).norm() > kTeleportDistance) {
    teleport(now_step, placement, handovers, out);
    return;
  }
  if (acting()) return;  // the motion owns the frame (root motion)
  if (velocity_step_ >= 0 && now_step > velocity_step_) {
    Vec3 v = (placement.translation - velocity_from_) /
             (static_cast<float>(now_step - velocity_step_) * step_);
    v.y() = 0.0f;
    frame_velocity_ = v;
  }
  if (now_step != velocity_step_) {
    velocity_from_ = placement.translation;
    velocity_step_ = now_step;
  }
  placement_ = placement;
}

// Teleport policy: whatever played is dropped at once (a response reports its contact and gives
// its balls back, flying on from where they are), threats are forgotten and recognised afresh,
// and the character stands at the new place showing its base motion, with no blend.
void CharacterController::teleport(int64_t now_step, const Transform& placement,
                                   std::vector<ThreatHandover>& handovers,
                                   std::vector<SceneEvent>& out) {
  if (response_) end_response(now_step, handovers, out);
  transition_.reset();
  stance_in_use_ = -1;
  returning_ = false;
  reacting_ = false;
  fade_length_ = 0.0f;
  tracked_.clear();
  ignored_.clear();
  claims_.clear();
  active_threat_ = 0;
  restart_idle(now_step);
  placement_ = placement;
  frame_velocity_ = Vec3::Zero();
  velocity_step_ = -1;
  feet_step_ = feet_before_step_ = -1;
  host_pose_steps_ = 0;
  host_history_.reset();
  motion_changed();
  animate(now_step, pose_);
  model_valid_ = false;
  if (state_ != ControllerState::kIdle) {
    state_ = ControllerState::kIdle;
    active_clip_ = -1;
    SceneEvent e;
    e.type = SceneEvent::Type::kRecovered;
    e.character = id_;
    e.time = time_of(now_step);
    out.push_back(e);
  }
}

// host_pose_ and host_pose_before_ stay empty until the first host pose: a character that plays
// Flinch's idle carries none, and its idle frames touch that much less memory.
void CharacterController::set_host_pose(const Pose& canonical) {
  if (has_host_pose_ && host_pose_whole_ && now_step_ > host_pose_step_) {
    std::swap(host_pose_before_, host_pose_);
    host_pose_steps_ = now_step_ - host_pose_step_;
  } else if (now_step_ > host_pose_step_) {
    host_pose_steps_ = 0;  // the one before was not whole: no velocity from it
  }
  host_pose_whole_ = true;
  host_pose_ = canonical;
  host_pose_step_ = now_step_;
  host_history_.record(time_of(now_step_), canonical, placement_);
  has_host_pose_ = true;
  if (passing_through()) {
    pose_ = host_pose_;
    model_valid_ = false;
  }
}

void CharacterController::set_host_root(const Vec3& root_translation) {
  host_pose_.root_translation = root_translation;
  host_pose_whole_ = false;
  host_pose_step_ = now_step_;
  if (passing_through()) pose_.root_translation = root_translation;
}

// A switch crossfades from what the character shows now.
void CharacterController::follow_host_pose(bool follow) {
  if (follow == follow_host_) return;
  // Before its first step the character has shown nothing yet: no blend.
  if (stepped_) {
    fade_from_ = pose_;
    fade_start_ = time_of(now_step_);
    fade_length_ = def_.return_blend_s;
  }
  follow_host_ = follow;
  if (follow && !stepped_) pose_ = host_pose_;
  if (!follow) restart_idle(now_step_);
  motion_changed();
}

void CharacterController::host_hit(int64_t step, Segment segment, const Vec3& point_scene,
                                   const Vec3& impulse_scene, SlotId threat, uint32_t threat_kind,
                                   std::vector<SceneEvent>& out) {
  if (!response_) {
    model_valid_ = false;
    if (!begin_response(step, response_model_for(threat_kind))) return;
  }
  const Vec3 point = placement_.inverse().apply(point_scene);
  const Vec3 impulse = placement_.rotation.conjugate() * impulse_scene;
  response_->apply_host_impulse(segment, point, impulse);
  last_contact_ = time_of(step);
  settling_ = false;
  if (threat != 0 && host_threat_ == 0) host_threat_ = threat;
  // The ball has arrived: the anticipation of it is over, as for a ball Flinch's physics took.
  for (Tracked& t : tracked_) {
    if (t.threat == threat) t.status = Tracked::Status::kDone;
  }
  SceneEvent e;
  e.type = SceneEvent::Type::kHostHit;
  e.character = id_;
  e.threat = threat;
  e.time = time_of(step);
  e.segment = index_of(segment);
  e.point = point_scene;
  e.impulse = impulse_scene;
  out.push_back(e);
}

// ---- kinds of threat ------------------------------------------------------------------------

Status CharacterController::add_threat_kind(const ThreatKindAssets& kind) {
  const std::string who = "threat kind " + std::to_string(kind.kind);
  if (kind.classifier == nullptr || kind.model == nullptr) {
    return Error{ErrorCode::kInvalidArgument, who +
                                                  ": a classifier and a response model are "
                                                  "required"};
  }
  if (kind.kind == 0 || kind_choice(kind.kind)) {
    return Error{ErrorCode::kInvalidArgument,
                 who + ": the character has a classifier for this kind already"};
  }
  if (Status s = classifier_fits(*kind.classifier, *assets_.library, who.c_str()); !s.ok()) {
    return s;
  }
  if (Status s = kind.model->validate(); !s.ok()) {
    return Error{ErrorCode::kInvalidArgument, who + ": " + s.error().message};
  }
  if (const char* part = physics_difference(*kind.model, *model_def_)) {
    return Error{ErrorCode::kInvalidArgument,
                 who + ": the classifier was baked with another " + part +
                     " than the character's own classifier; kinds of threat may differ only in "
                     "their vulnerability and damage settings (re-bake with the same physics)"};
  }
  kinds_.push_back(kind);
  // Its choices are verified with its own scoring: the character's what-ifs with its model.
  auto what_if = std::make_unique<WhatIfContext>(*assets_.what_if);
  what_if->model = *kind.model;
  kind_what_ifs_.push_back(std::move(what_if));
  return {};
}

std::vector<const Classifier*> CharacterController::classifiers() const {
  std::vector<const Classifier*> out{assets_.classifier};
  for (const ThreatKindAssets& k : kinds_) out.push_back(k.classifier);
  return out;
}

bool CharacterController::uses(const Classifier* classifier) const {
  if (classifier == assets_.classifier) return true;
  return std::any_of(kinds_.begin(), kinds_.end(),
                     [&](const ThreatKindAssets& k) { return k.classifier == classifier; });
}

std::optional<CharacterController::KindChoice> CharacterController::kind_choice(
    uint32_t kind) const {
  if (kind == 0 || kind == assets_.kind) {
    return KindChoice{assets_.classifier, model_def_, assets_.what_if};
  }
  for (size_t i = 0; i < kinds_.size(); ++i) {
    const ThreatKindAssets& k = kinds_[i];
    if (k.kind == kind) return KindChoice{k.classifier, k.model, kind_what_ifs_[i].get()};
  }
  return std::nullopt;
}

const ResponseModel& CharacterController::response_model_for(uint32_t kind) const {
  const std::optional<KindChoice> choice = kind_choice(kind);
  return choice ? *choice->model : *model_def_;
}

}  // namespace flinch
