// SPDX-License-Identifier: MIT
#include "runtime/control/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "runtime/physics/ball_flight.h"
#include "runtime/selection/candidates.h"
#include "runtime/selection/features.h"

namespace flinch {
namespace {

// The whole body fits in a sphere of this radius around the pelvis (arms up, a long step).
constexpr float kBodyReach = 1.4f;
// The contact look-ahead is the what-if fast path's, so that the game's ragdoll starts when the
// bake's did: the capsule margin (the ragdoll's shoulders and head sit a few centimetres from the
// animation's) and the lead that lets the ragdoll settle onto the animation before the ball.
constexpr float kClaimMargin = WhatIfOptions{}.sweep_margin;
constexpr float kClaimLead = WhatIfOptions{}.lead_time;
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

// The first time within [0, horizon] at which the ball's centre is within `reach` of `centre`
// seen from above, or +inf. The cheap cull before any sweep: gravity and floor bounces change only
// the vertical motion, so from above a ball flies a straight line at constant speed.
float horizontal_entry_time(const ThreatDef& ball, const Vec3& centre, float reach,
                            float horizon) {
  const float dx = ball.position.x() - centre.x(), dz = ball.position.z() - centre.z();
  const float vx = ball.velocity.x(), vz = ball.velocity.z();
  const float c = dx * dx + dz * dz - reach * reach;
  if (c <= 0.0f) return 0.0f;
  const float a = vx * vx + vz * vz;
  const float b = 2.0f * (dx * vx + dz * vz);
  const float disc = b * b - 4.0f * a * c;
  if (a < 1e-12f || b >= 0.0f || disc < 0.0f) return std::numeric_limits<float>::infinity();
  const float t = (-b - std::sqrt(disc)) / (2.0f * a);
  return t <= horizon ? t : std::numeric_limits<float>::infinity();
}

}  // namespace

Status ControllerDef::validate() const {
  auto within = [](float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  auto fail = [](const std::string& what) {
    return Status(Error{ErrorCode::kInvalidArgument, "controller def: " + what});
  };
  if (!within(recognition_horizon_s, 0.05f, 5.0f))
    return fail("recognition_horizon_s must be within [0.05, 5] s");
  if (!within(miss_tolerance_m, 0.0f, 2.0f)) return fail("miss_tolerance_m must be within [0, 2] m");
  if (!within(reaction_delay_s, 0.0f, 1.0f)) return fail("reaction_delay_s must be within [0, 1] s");
  if (!within(selection_noise, 0.0f, 1.0f)) return fail("selection_noise must be within [0, 1]");
  if (!within(failure_rate, 0.0f, 1.0f)) return fail("failure_rate must be within [0, 1]");
  if (!within(response_hold_s, 0.0f, 3.0f)) return fail("response_hold_s must be within [0, 3] s");
  if (!within(return_blend_s, 0.02f, 2.0f)) return fail("return_blend_s must be within [0.02, 2] s");
  if (!within(replan_blend_s, 0.02f, 1.0f)) return fail("replan_blend_s must be within [0.02, 1] s");
  if (!within(apex_hold_s, 0.0f, 3.0f)) return fail("apex_hold_s must be within [0, 3] s");
  if (settle_solver_iterations < 1 || settle_solver_iterations > kSolverIterations) {
    return fail("settle_solver_iterations must be within [1, kSolverIterations = " +
                std::to_string(kSolverIterations) + "]");
  }
  if (!within(settle_after_s, 0.0f, 1.0f)) return fail("settle_after_s must be within [0, 1] s");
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
  if (what_if->library != library || what_if->body != body) {
    return Error{ErrorCode::kInvalidArgument,
                 "character assets: the what-if context was made for another library or body"};
  }
  if (classifier->feature_count() != kFeatureCount) {
    return Error{ErrorCode::kInvalidArgument,
                 "character assets: the classifier has " +
                     std::to_string(classifier->feature_count()) + " features, the runtime " +
                     std::to_string(kFeatureCount)};
  }
  for (int32_t label : classifier->def().labels) {
    if (label != Candidate::kKeepIdling &&
        (label < 0 || label >= library->clip_count() || library->clip(label).tags().is_idle)) {
      return Error{ErrorCode::kInvalidArgument,
                   "character assets: classifier label " + std::to_string(label) +
                       " is not a non-idle clip of the library"};
    }
  }
  return {};
}

const char* to_string(ControllerState s) {
  switch (s) {
    case ControllerState::kIdle: return "idle";
    case ControllerState::kAnticipate: return "anticipate";
    case ControllerState::kRespond: return "respond";
    case ControllerState::kRecover: return "recover";
  }
  return "unknown";
}

Result<std::unique_ptr<CharacterController>> CharacterController::create(
    uint32_t id, const CharacterAssets& assets, const ControllerDef& def,
    const Transform& placement, float idle_phase, float step) {
  if (Status s = assets.validate(); !s.ok()) return s.error();
  if (Status s = def.validate(); !s.ok()) return s.error();
  if (!is_finite(placement.translation) || !placement.rotation.coeffs().allFinite() ||
      std::abs(placement.rotation.norm() - 1.0f) > 1e-3f || !std::isfinite(idle_phase)) {
    return Error{ErrorCode::kInvalidArgument,
                 "character: placement and idle phase must be finite, the rotation unit length"};
  }
  return std::unique_ptr<CharacterController>(
      new CharacterController(id, assets, def, placement, idle_phase, step));
}

CharacterController::CharacterController(uint32_t id, const CharacterAssets& assets,
                                         const ControllerDef& def, const Transform& placement,
                                         float idle_phase, float step)
    : id_(id),
      assets_(assets),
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
      work_model_(static_cast<size_t>(assets.library->skeleton().joint_count())) {
  host_impulse_.fill(Vec3::Zero());
  const Library& lib = *assets.library;
  idle_ = ClipPlayback{&lib.clip(lib.idle_index()), idle_phase, 1.0f, Transform::identity()};
  animate(0.0f, pose_);
}

CharacterController::~CharacterController() = default;

// ---- motion ---------------------------------------------------------------------------------

void CharacterController::base_motion(float t, Pose& out) {
  if (transition_) {
    transition_->evaluate(t - transition_start_, scratch_, out);
    return;
  }
  idle_.clip->sample(idle_.clip_time(t - base_start_), out);
  out.root_translation = idle_.placement.apply(out.root_translation);
  out.rotations[0] = (idle_.placement.rotation * out.rotations[0]).normalized();
}

void CharacterController::animate(float t, Pose& out) {
  base_motion(t, out);
  if (fade_length_ > 0.0f) {
    const float w = ease_in_out((t - fade_start_) / fade_length_);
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

// The playback the character follows at t, as the source of a new transition.
ClipPlayback CharacterController::source_at(float t) const {
  if (transition_) return transition_->example_playback_at(t - transition_start_);
  ClipPlayback p = idle_;
  p.start_time = idle_.clip_time(t - base_start_);
  return p;
}

ThreatDef CharacterController::to_model(const ThreatDef& scene) const {
  return to_frame(scene, placement_);
}

ThreatDef CharacterController::to_frame(const ThreatDef& ball, const Transform& frame) const {
  ThreatDef out = ball;
  const Transform inv = frame.inverse();
  out.position = inv.apply(ball.position);
  out.velocity = inv.rotation * ball.velocity;
  return out;
}

SceneThreat* CharacterController::find(std::span<SceneThreat> threats, uint32_t id) const {
  for (SceneThreat& t : threats) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

// ---- the step -------------------------------------------------------------------------------

void CharacterController::update(float t0, int steps, std::span<SceneThreat> threats,
                                 ClassifierScratch& scratch, std::vector<SceneEvent>& out) {
  classifier_scratch_ = &scratch;
  const float dt = static_cast<float>(steps) * step_;
  const float now = t0 + dt;
  if (ragdoll_) {
    step_response(t0, steps, threats);
    model_valid_ = false;
    bool can_touch = false;
    for (const Held& h : held_) {
      const ThreatDef ball = to_model(find(threats, h.threat)->ball);
      if (will_touch(ball, kReleaseLookahead)) can_touch = true;
    }
    const float quiet_since = std::max(last_contact_, response_start_);
    settling_ = !can_touch && now - quiet_since >= def_.settle_after_s;
    if ((!can_touch && now - quiet_since >= def_.response_hold_s) ||
        now - response_start_ >= kMaxResponse) {
      end_response(now, threats, out);
    }
  } else {
    animate(now, pose_);
    model_valid_ = false;
  }
  // Threats are recognised and chosen for during a response too: the ragdoll then tracks the new
  // anticipation (a second ball while the first one's hit plays out).
  if (def_.anticipate) {
    recognise(now, threats);
    decide(now, threats, out);
  }
  settle(now, out);
  claim_threats(now, dt, threats);
}

// ---- recognition and choice -----------------------------------------------------------------

// The sweep in the frame of the playback the character follows: the idle's placement is the
// frame the bake saw (its identity), so the features there are the ones it trained on.
CharacterController::FramedPrediction CharacterController::predict_in_playback_frame(
    float now, const SceneThreat& threat) {
  FramedPrediction out;
  out.frame = source_at(now).placement;
  const Transform inv = out.frame.inverse();
  const std::vector<Transform>& model = model_now();
  for (size_t j = 0; j < model.size(); ++j) work_model_[j] = inv * model[j];
  out.ball = to_frame(to_model(threat.ball), out.frame);
  out.prediction =
      predict_threat(*assets_.body, work_model_, out.ball, def_.recognition_horizon_s);
  return out;
}

void CharacterController::recognise(float now, std::span<SceneThreat> threats) {
  // Forget what no longer exists or is long over.
  std::erase_if(tracked_, [&](const Tracked& t) {
    return find(threats, t.threat) == nullptr || now > t.impact_at + 1.0f;
  });
  std::erase_if(ignored_, [&](const Ignored& i) { return find(threats, i.threat) == nullptr; });
  const Vec3 pelvis_scene = placement_.apply(pose_.root_translation);
  for (const SceneThreat& threat : threats) {
    if (threat.holder != 0) continue;
    // Cheap cull before anything else: can it come near the body within the horizon at all?
    // (In the scene frame: the placement is a yaw and a shift, which keep horizontal distances.)
    const float reach = kBodyReach + threat.ball.radius + def_.miss_tolerance_m;
    if (!std::isfinite(horizontal_entry_time(threat.ball, pelvis_scene, reach,
                                             def_.recognition_horizon_s))) {
      continue;
    }
    const bool known = std::any_of(tracked_.begin(), tracked_.end(),
                                   [&](const Tracked& t) { return t.threat == threat.id; });
    if (known) continue;
    auto ignored = std::find_if(ignored_.begin(), ignored_.end(),
                                [&](const Ignored& i) { return i.threat == threat.id; });
    if (ignored != ignored_.end() && now < ignored->retry_at) continue;
    const ThreatPrediction p = predict_in_playback_frame(now, threat).prediction;
    if (p.will_hit || p.miss_distance <= def_.miss_tolerance_m) {
      if (ignored != ignored_.end()) ignored_.erase(ignored);
      tracked_.push_back({threat.id, now + def_.reaction_delay_s, now + p.time});
    } else if (ignored != ignored_.end()) {
      ignored->retry_at = now + kIgnoreRetry;
    } else {
      ignored_.push_back({threat.id, now + kIgnoreRetry});
    }
  }
}

void CharacterController::decide(float now, std::span<SceneThreat> threats,
                                 std::vector<SceneEvent>& out) {
  // The most urgent threat whose reaction delay has passed.
  Tracked* urgent = nullptr;
  for (Tracked& t : tracked_) {
    if (t.status != Tracked::Status::kPending || t.decide_at > now) continue;
    if (urgent == nullptr || t.impact_at < urgent->impact_at) urgent = &t;
  }
  if (urgent == nullptr) return;
  const SceneThreat* threat = find(threats, urgent->threat);
  if (threat == nullptr || threat->holder != 0) {
    urgent->status = Tracked::Status::kDone;
    return;
  }
  const bool busy = state_ == ControllerState::kAnticipate && active_threat_ != 0 &&
                    now <= active_impact_ + kThreatOverAfter;
  if (busy && urgent->impact_at >= active_impact_ - kReplanMargin) return;  // after this one
  act_on(now, *urgent, *threat, out);
}

bool CharacterController::act_on(float now, Tracked& tracked, const SceneThreat& threat,
                                 std::vector<SceneEvent>& out) {
  tracked.status = Tracked::Status::kDone;
  // Three draws per decision, always, so that the stream does not depend on the outcome.
  const bool fail = rng_.uniform(0.0, 1.0) < def_.failure_rate;
  const bool noisy = rng_.uniform(0.0, 1.0) < def_.selection_noise;
  const uint64_t pick = rng_.next();
  // Predict again from where the ball is now: the choice sees what the bake's features saw.
  const FramedPrediction framed = predict_in_playback_frame(now, threat);
  const ThreatPrediction& p = framed.prediction;
  const ThreatDef& ball = framed.ball;
  const Transform& frame = framed.frame;
  if (!p.will_hit && p.miss_distance > def_.miss_tolerance_m) return false;
  int clip = Candidate::kKeepIdling;
  if (!fail) {
    const std::array<double, kFeatureCount> features = threat_features(ball, p);
    clip = assets_.classifier->predict(features, *classifier_scratch_);
    if (noisy) {
      const std::vector<int> mask = masked_candidates(*assets_.library, p.region);
      clip = mask[static_cast<size_t>(pick % mask.size())];
    }
  }
  SceneEvent e;
  e.type = SceneEvent::Type::kThreatRecognised;
  e.character = id_;
  e.threat = threat.id;
  e.time = now;
  e.clip = clip;
  e.segment = index_of(p.target);
  e.point = placement_.apply(frame.apply(p.point));
  out.push_back(e);
  if (clip == Candidate::kKeepIdling || !plan_into(now, clip, p.time)) return false;
  // A threat this re-plan turns away from is looked at again once this one is over.
  for (Tracked& t : tracked_) {
    if (t.threat == active_threat_ && t.threat != threat.id) t.status = Tracked::Status::kPending;
  }
  tracked.status = Tracked::Status::kActing;
  active_threat_ = threat.id;
  active_impact_ = now + p.time;
  e.type = SceneEvent::Type::kAnticipationStarted;
  out.push_back(e);
  return true;
}

bool CharacterController::plan_into(float now, int clip, float time_to_impact) {
  const ClipPlayback source = source_at(now);
  TransitionTiming timing = assets_.what_if->timing;
  timing.apex_at = time_to_impact;
  auto planned = Transition::plan(rig_, source, assets_.library->clip(clip), 0.0f, timing,
                                  scratch_);
  // The bake planned every clip from the idle; should one fail from elsewhere, keep the motion.
  if (!planned.ok()) return false;
  // Mid-motion (a re-plan, a fade from the ragdoll): crossfade from what is shown now.
  if (transition_ || fade_length_ > 0.0f) {
    fade_from_ = pose_;
    fade_start_ = now;
    fade_length_ = def_.replan_blend_s;
  }
  transition_.emplace(std::move(planned).value());
  transition_start_ = now;
  returning_ = false;
  active_clip_ = clip;
  if (!ragdoll_) state_ = ControllerState::kAnticipate;
  return true;
}

void CharacterController::return_to_idle(float now) {
  const Library& lib = *assets_.library;
  const ClipPlayback source = source_at(now);
  TransitionTiming timing = assets_.what_if->timing;
  timing.apex_at = -1.0f;
  auto planned = Transition::plan(rig_, source, lib.clip(lib.idle_index()), 0.0f, timing,
                                  scratch_);
  if (!planned.ok()) {
    // Crossfade onto the idle where the character stands instead.
    fade_from_ = pose_;
    fade_start_ = now;
    fade_length_ = def_.return_blend_s;
    idle_ = ClipPlayback{&lib.clip(lib.idle_index()), 0.0f, 1.0f, source.placement};
    base_start_ = now;
    transition_.reset();
    returning_ = false;
    return;
  }
  transition_.emplace(std::move(planned).value());
  transition_start_ = now;
  returning_ = true;
  active_threat_ = 0;
  if (!ragdoll_) state_ = ControllerState::kRecover;
}

// Moves the state machine on when nothing new happens: back to the idle after the apex once the
// threat is over, and into the idle once the return transition has blended.
void CharacterController::settle(float now, std::vector<SceneEvent>& out) {
  if (fade_length_ > 0.0f && now - fade_start_ >= fade_length_) fade_length_ = 0.0f;
  if (transition_ && !returning_) {
    const float t = now - transition_start_;
    const bool over = active_threat_ == 0 || now > active_impact_ + kThreatOverAfter;
    const bool past_apex = t >= transition_->apex_time() + def_.apex_hold_s ||
                           t >= transition_->end_time();
    if (over && past_apex) return_to_idle(now);
  }
  if (transition_ && returning_ && now - transition_start_ >= transition_->blend_end()) {
    idle_ = transition_->example_playback_at(now - transition_start_);
    base_start_ = now;
    transition_.reset();
    returning_ = false;
  }
  if (!ragdoll_ && !transition_ && fade_length_ == 0.0f && state_ != ControllerState::kIdle) {
    state_ = ControllerState::kIdle;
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

bool CharacterController::will_touch(const ThreatDef& ball, float horizon) const {
  const bool on_floor = ball.position.y() <= ball.radius + 0.02f;
  if (on_floor && ball.velocity.norm() < kMinThreatSpeed) return false;
  const Vec3 pelvis = pose_.root_translation;
  const float near = kBodyReach + ball.radius + kClaimMargin + ball.velocity.norm() * step_;
  if (!std::isfinite(horizontal_entry_time(ball, pelvis, near, horizon))) return false;
  // model_ is current when this runs (update computes it through model_now()).
  BallFlight flight{ball.position, ball.velocity, ball.radius, ball.restitution};
  const int steps = static_cast<int>(std::ceil(horizon / step_));
  std::optional<PlacedCapsules> capsules;  // placed on the first frame that comes near
  for (int k = 0; k <= steps; ++k) {
    if (k > 0) flight.advance(step_);
    const float reach = kClaimMargin + flight.radius + flight.velocity.norm() * step_;
    if ((flight.position - pelvis).norm() > kBodyReach + reach) continue;
    if (!capsules) capsules = place_capsules(*assets_.body, model_);
    if (nearest_capsule(*capsules, flight.position).clearance <= reach) return true;
  }
  return false;
}

void CharacterController::claim_threats(float now, float dt, std::span<SceneThreat> threats) {
  bool computed = false;
  const Vec3 pelvis_scene = placement_.apply(pose_.root_translation);
  for (SceneThreat& threat : threats) {
    if (threat.holder != 0) continue;
    const float reach = kBodyReach + threat.ball.radius + kClaimMargin;
    if (!std::isfinite(horizontal_entry_time(threat.ball, pelvis_scene, reach,
                                             dt + kClaimLead))) {
      continue;
    }
    const ThreatDef ball = to_model(threat.ball);
    if (!computed) {
      model_now();
      computed = true;
    }
    // Within the next host step and the lead: hand the body to the ragdoll now.
    if (!will_touch(ball, dt + kClaimLead)) continue;
    if (!ragdoll_) start_response(now);
    if (!ragdoll_) return;  // could not build: the animation goes on, the ball flies through
    auto added = world_->add_threat(ball);
    if (!added.ok()) continue;
    held_.push_back({threat.id, *added});
    settling_ = false;
    threat.holder = id_;
    if (first_threat_ == 0) first_threat_ = threat.id;
  }
}

void CharacterController::start_response(float now) {
  const Skeleton& skeleton = *rig_.skeleton;
  local_to_model(skeleton, pose_, model_);
  model_valid_ = true;
  // Velocities from one physics step back along the same motion.
  animate(now - step_, work_pose_);
  local_to_model(skeleton, work_pose_, work_model_);
  auto world = std::make_unique<PhysicsWorld>(step_);
  auto ragdoll = Ragdoll::build(*world, skeleton, *assets_.body, assets_.what_if->ragdoll, model_,
                                work_model_);
  if (!ragdoll.ok()) return;
  world_ = std::move(world);
  ragdoll_ = std::move(ragdoll).value();
  held_.clear();
  response_start_ = now;
  last_contact_ = -1.0f;
  ledger_total_ = 0.0f;
  host_impulse_.fill(Vec3::Zero());
  host_contact_ = false;
  first_segment_ = -1;
  first_threat_ = 0;
  settling_ = false;
  state_ = ControllerState::kRespond;
}

void CharacterController::step_response(float t0, int steps, std::span<SceneThreat> threats) {
  const Skeleton& skeleton = *rig_.skeleton;
  world_->set_solver_iterations(settling_ ? def_.settle_solver_iterations : kSolverIterations);
  for (int k = 1; k <= steps; ++k) {
    const float t = t0 + static_cast<float>(k) * step_;
    animate(t, work_pose_);
    local_to_model(skeleton, work_pose_, work_model_);
    ragdoll_->track(work_model_);
    world_->step();
  }
  const float now = t0 + static_cast<float>(steps) * step_;
  const ImpulseLedger& ledger = world_->ledger();
  if (ledger.total_magnitude() > ledger_total_) {
    ledger_total_ = ledger.total_magnitude();
    last_contact_ = now;
  }
  if (ledger.contact && first_segment_ < 0) {
    first_segment_ = ledger.first_contact_segment;
    first_point_ = ledger.first_contact_point;
    first_contact_time_ = response_start_ + ledger.first_contact_time;
  }
  ragdoll_->read_pose(skeleton, work_model_, pose_);
  if (!ragdoll_->finite()) {
    // A blown-up simulation never reaches the host: fall back to the animation.
    animate(now, pose_);
    last_contact_ = now - def_.response_hold_s;
  }
  for (const Held& h : held_) {
    SceneThreat* threat = find(threats, h.threat);
    if (threat == nullptr) continue;
    threat->ball.position = placement_.apply(world_->threat_position(h.index));
    threat->ball.velocity = placement_.rotation * world_->threat_velocity(h.index);
  }
}

void CharacterController::end_response(float now, std::span<SceneThreat> threats,
                                       std::vector<SceneEvent>& out) {
  const ImpulseLedger& ledger = world_->ledger();
  if (ledger.contact || host_contact_) {
    std::array<float, kSegmentCount> impulse{};
    Vec3 total = Vec3::Zero();
    for (size_t i = 0; i < kSegmentCount; ++i) {
      const Vec3 sum = ledger.impulse[i] + host_impulse_[i];
      impulse[i] = sum.norm();
      total += sum;
    }
    std::array<float, kSegmentCount> work{};
    if (active_clip_ >= 0) work = assets_.what_if->clip_work[static_cast<size_t>(active_clip_)];
    SceneEvent e;
    e.type = SceneEvent::Type::kContact;
    e.character = id_;
    e.threat = ledger.contact ? first_threat_ : 0;
    e.time = first_contact_time_;
    e.segment = first_segment_;
    e.point = placement_.apply(first_point_);
    e.impulse = placement_.rotation * total;
    e.damage = damage(assets_.what_if->vulnerability, impulse, work, assets_.what_if->damage);
    out.push_back(e);
  }
  // The threat that was anticipated is over once the body let go of it (one chosen for during
  // the response is not).
  for (const Held& h : held_) {
    if (h.threat == active_threat_) active_threat_ = 0;
  }
  release_threats(threats);
  fade_from_ = pose_;
  fade_start_ = now;
  fade_length_ = def_.return_blend_s;
  ragdoll_.reset();
  world_.reset();
  state_ = ControllerState::kRecover;
}

void CharacterController::release_threats(std::span<SceneThreat> threats) {
  for (const Held& h : held_) {
    SceneThreat* threat = find(threats, h.threat);
    if (threat != nullptr) threat->holder = 0;
  }
  held_.clear();
}

void CharacterController::host_hit(float now, Segment segment, const Vec3& point_scene,
                                   const Vec3& impulse_scene, std::vector<SceneEvent>& out) {
  if (!ragdoll_) start_response(now);
  if (!ragdoll_) return;
  const Vec3 point = placement_.inverse().apply(point_scene);
  const Vec3 impulse = placement_.rotation.conjugate() * impulse_scene;
  ragdoll_->apply_impulse(segment, point, impulse);
  host_impulse_[static_cast<size_t>(index_of(segment))] += impulse;
  if (first_segment_ < 0) {
    first_segment_ = index_of(segment);
    first_point_ = point;
    first_contact_time_ = now;
  }
  host_contact_ = true;
  last_contact_ = now;
  settling_ = false;
  SceneEvent e;
  e.type = SceneEvent::Type::kHostHit;
  e.character = id_;
  e.time = now;
  e.segment = index_of(segment);
  e.point = point_scene;
  e.impulse = impulse_scene;
  out.push_back(e);
}

}  // namespace flinch
