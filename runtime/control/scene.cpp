// SPDX-License-Identifier: MIT
#include "runtime/control/scene.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "runtime/control/controller.h"
#include "runtime/physics/ball.h"
#include "runtime/response/threat_sweep.h"

namespace flinch {
namespace {

// A ball leaves the scene this long after it was thrown, or once it lies still on the floor.
constexpr float kThreatLifetime = 10.0f;
constexpr float kRestSpeed = 0.3f;

Error no_such(const char* what, SlotId id) {
  return Error{ErrorCode::kNotFound, std::string("scene: no ") + what + " with id " +
                                         std::to_string(id) + " (removed, or never created)"};
}

}  // namespace

Status SceneDef::validate() const {
  for (const auto& [value, limit] :
       {std::pair<float, const FieldLimit&>{physics_step, kPhysicsStepLimit},
        std::pair<float, const FieldLimit&>{verify_budget_us, kVerifyBudgetLimit}}) {
    if (auto bad = check(value, limit)) {
      return Error{ErrorCode::kInvalidArgument, "scene def: " + *bad};
    }
  }
  return {};
}

Scene::Scene(const SceneDef& def) : def_(def) {}
Scene::~Scene() = default;

Result<SlotId> Scene::add_character(const CharacterAssets& assets, const ControllerDef& def,
                                    const Transform& placement, float idle_phase) {
  const SlotId id = characters_.next_id();
  if (id == 0) return Error{ErrorCode::kOutOfMemory, "scene: too many characters"};
  auto controller =
      CharacterController::create(id, assets, def, placement, idle_phase, def_.physics_step);
  if (!controller.ok()) return controller.error();
  (*controller)->enable_verification(def_.verify_budget_us > 0.0f);
  characters_.insert(std::move(controller).value());
  // Made now, so that the first choice in the game loop allocates nothing.
  (void)scratch_.for_classifier(*assets.classifier);
  return id;
}

CharacterController* Scene::find_character(SlotId id) const {
  const auto* c = characters_.find(id);
  return c != nullptr ? c->get() : nullptr;
}

Status Scene::remove_character(SlotId id) {
  CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  c->give_back_threats(handovers_);
  apply_handovers(id);
  const std::vector<const Classifier*> classifiers = c->classifiers();
  characters_.erase(id);
  // Scratches are found by the classifier's address. Once no character uses a classifier, the
  // host may destroy it and build another, of another size, at the same address.
  for (const Classifier* classifier : classifiers) {
    bool in_use = false;
    characters_.for_each(
        [&](SlotId, const auto& other) { in_use = in_use || other->uses(classifier); });
    if (!in_use) scratch_.forget(classifier);
  }
  return {};
}

bool Scene::has_character(SlotId id) const { return find_character(id) != nullptr; }

Result<SlotId> Scene::spawn_threat(const ThreatDef& ball, const ThreatFlight& flight) {
  if (Status s = ball.validate(); !s.ok()) return s.error();
  if (flight.host_contact && !flight.host_flown) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: a threat whose contacts the host reports must be flown by the host"};
  }
  SceneThreat t;
  t.ball = ball;
  t.flight = flight;
  const std::optional<SlotId> id = threats_.insert(t);
  if (!id) return Error{ErrorCode::kOutOfMemory, "scene: too many threats"};
  return *id;
}

Status Scene::set_threat_kind(SlotId id, uint32_t kind) {
  SceneThreat* t = threats_.find(id);
  if (t == nullptr) return no_such("threat", id);
  if (t->kind != kind) ++t->path;  // what a character recognised of it was of the old kind
  t->kind = kind;
  return {};
}

Status Scene::set_threat_gravity(SlotId id, float gravity) {
  SceneThreat* t = threats_.find(id);
  if (t == nullptr) return no_such("threat", id);
  if (auto bad = check(gravity, ThreatDef::kGravityLimit)) {
    return Error{ErrorCode::kInvalidArgument, "scene: threat " + std::to_string(id) + ": " + *bad};
  }
  if (t->holder != 0) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: threat " + std::to_string(id) +
                     " is in contact with a character; its gravity can change once it flies free"};
  }
  if (t->ball.gravity != gravity) ++t->path;
  t->ball.gravity = gravity;
  return {};
}

Status Scene::add_threat_kind(SlotId character, const ThreatKindAssets& kind) {
  CharacterController* c = find_character(character);
  if (c == nullptr) return no_such("character", character);
  if (Status s = c->add_threat_kind(kind); !s.ok()) return s;
  (void)scratch_.for_classifier(*kind.classifier);
  return {};
}

Status Scene::remove_threat(SlotId id) {
  const SceneThreat* t = threats_.find(id);
  if (t == nullptr) return no_such("threat", id);
  if (t->holder != 0) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: threat " + std::to_string(id) +
                     " is in contact with a character and cannot be removed until it flies free"};
  }
  threats_.erase(id);
  return {};
}

Status Scene::remove_threat_when_free(SlotId id) {
  SceneThreat* t = threats_.find(id);
  if (t == nullptr) return no_such("threat", id);
  if (t->holder == 0) return remove_threat(id);
  t->leaving = true;
  return {};
}

Status Scene::update_threat(SlotId id, const Vec3& position, const Vec3& velocity) {
  SceneThreat* t = threats_.find(id);
  if (t == nullptr) return no_such("threat", id);
  if (!t->flight.host_flown) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: threat " + std::to_string(id) +
                     " is flown by Flinch; only a host-flown threat takes updates"};
  }
  if (!is_finite(position) || !is_finite(velocity)) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: threat " + std::to_string(id) + "'s position and velocity must be finite"};
  }
  if (t->holder != 0) return {};  // Flinch's contact physics flies it until it is free again
  const bool off_path = (position - t->ball.position).norm() > kPathChangePosition ||
                        (velocity - t->ball.velocity).norm() > kPathChangeVelocity;
  if (off_path) ++t->path;
  t->ball.position = position;
  t->ball.velocity = velocity;
  return {};
}

bool Scene::has_threat(SlotId id) const { return threats_.find(id) != nullptr; }

Result<ThreatDef> Scene::threat_state(SlotId id) const {
  const SceneThreat* t = threats_.find(id);
  if (t == nullptr) return no_such("threat", id);
  return t->ball;
}

Status Scene::hold_threat_id(SlotId id) {
  if (!threats_.hold(id)) return no_such("threat", id);
  return {};
}

Status Scene::release_threat_id(SlotId id) {
  if (!threats_.release(id)) {
    return Error{ErrorCode::kNotFound, "scene: threat id " + std::to_string(id) + " is not held"};
  }
  return {};
}

Status Scene::report_hit(SlotId character, Role joint, const Vec3& point, const Vec3& impulse,
                         SlotId threat) {
  CharacterController* c = find_character(character);
  if (c == nullptr) return no_such("character", character);
  const SceneThreat* hit_by = threat != 0 ? threats_.find(threat) : nullptr;
  if (threat != 0 && hit_by == nullptr) return no_such("threat", threat);
  if (!is_finite(point) || !is_finite(impulse)) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: a reported hit's point and impulse must be "
                 "finite"};
  }
  if (auto bad = check(impulse.norm(), kReportedImpulseLimit)) {
    return Error{ErrorCode::kInvalidArgument, "scene: a reported hit's " + *bad};
  }
  // The body segment that carries the joint, or its nearest carried ancestor.
  const BodyModel* body = c->body();
  std::optional<Role> role = joint;
  while (role) {
    for (Segment s : all_segments()) {
      if (body->segment(s).joint == *role) {
        c->host_hit(step_count_, s, point, impulse, threat, hit_by != nullptr ? hit_by->kind : 0,
                    events_);
        return {};
      }
    }
    role = role_parent(*role);
  }
  return Error{ErrorCode::kInternal, "scene: no body segment carries the pelvis"};
}

Status Scene::get_up(SlotId character) {
  CharacterController* c = find_character(character);
  if (c == nullptr) return no_such("character", character);
  if (!c->get_up(step_count_, handovers_, events_)) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: character " + std::to_string(character) + " is not knocked down"};
  }
  apply_handovers(character);
  return {};
}

Status Scene::set_reactions(SlotId character, const Library* reactions) {
  CharacterController* c = find_character(character);
  if (c == nullptr) return no_such("character", character);
  if (Status s = c->set_reactions(reactions); !s.ok()) {
    return Error{s.error().code,
                 "scene: character " + std::to_string(character) + ": " + s.error().message};
  }
  return {};
}

Status Scene::set_character_placement(SlotId id, const Transform& placement) {
  CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  const Quat& q = placement.rotation;
  if (!is_finite(placement.translation) || !is_finite(q)) {
    return Error{ErrorCode::kInvalidArgument, "scene: a placement must be finite"};
  }
  if (std::abs(q.norm() - 1.0f) > 1e-3f) {
    return Error{ErrorCode::kInvalidArgument, "scene: a placement's rotation has length " +
                                                  std::to_string(q.norm()) +
                                                  "; it must be unit length within 1e-3"};
  }
  // About +Y only: the x and z parts of the quaternion are the tilt.
  if (std::hypot(q.x(), q.z()) > 1e-3f) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: a placement's rotation tilts the character (x, z parts " +
                     std::to_string(q.x()) + ", " + std::to_string(q.z()) +
                     "); it must turn about the up axis only"};
  }
  if (std::abs(placement.translation.y()) > kGroundTolerance) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: a placement is " + std::to_string(placement.translation.y()) +
                     " m off the ground; a character stands on the ground (up component 0)"};
  }
  Transform on_ground{q.normalized(), placement.translation};
  on_ground.translation.y() = 0.0f;
  c->set_host_placement(step_count_, on_ground, handovers_, events_);
  apply_handovers(id);
  return {};
}

Status Scene::set_character_host_pose(SlotId id, const Pose& canonical) {
  CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  const Pose& current = c->pose();
  if (canonical.rotations.size() != current.rotations.size()) {
    return Error{ErrorCode::kInvalidArgument, "scene: a host pose has " +
                                                  std::to_string(canonical.rotations.size()) +
                                                  " joints; the character's skeleton has " +
                                                  std::to_string(current.rotations.size())};
  }
  if (!is_finite(canonical.root_translation)) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: a host pose's root translation must be finite"};
  }
  for (size_t j = 0; j < canonical.rotations.size(); ++j) {
    const Quat& q = canonical.rotations[j];
    if (!is_finite(q) || std::abs(q.norm() - 1.0f) > 1e-3f) {
      return Error{ErrorCode::kInvalidArgument,
                   "scene: a host pose's rotation of joint " + std::to_string(j) + " (" +
                       std::string(role_name(role_at(static_cast<int>(j)))) +
                       ") must be finite and unit length within 1e-3"};
    }
  }
  c->set_host_pose(canonical);
  return {};
}

Status Scene::set_character_host_root(SlotId id, const Vec3& root_translation) {
  CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  if (!is_finite(root_translation)) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: a host pose's root translation must be finite"};
  }
  c->set_host_root(root_translation);
  return {};
}

Status Scene::set_character_follows_host(SlotId id, bool follow) {
  CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  if (follow && !c->has_host_pose()) {
    return Error{ErrorCode::kInvalidArgument, "scene: character " + std::to_string(id) +
                                                  " has no host pose to follow yet; set one first"};
  }
  c->follow_host_pose(follow);
  return {};
}

void Scene::fly_threats(int steps) {
  const float dt = def_.physics_step;
  threats_.for_each([&](SlotId, SceneThreat& t) {
    t.age += static_cast<float>(steps) * dt;
    if (t.holder != 0) return;
    BallFlight flight = BallFlight::of(t.ball);
    for (int k = 0; k < steps; ++k) flight.advance(dt);
    t.ball = with_state(t.ball, flight);
  });
}

// The scene is the only writer of its threats: a character's borrows, states and returns land
// here, right after its update.
void Scene::apply_handovers(SlotId character) {
  for (const ThreatHandover& h : handovers_) {
    SceneThreat* t = threats_.find(h.threat);
    if (t == nullptr) continue;
    switch (h.kind) {
      case ThreatHandover::Kind::kBorrow:
        if (t->holder == 0) t->holder = character;
        break;
      case ThreatHandover::Kind::kUpdate:
        if (t->holder == character) t->ball = with_state(t->ball, BallFlight::of(h.state));
        break;
      case ThreatHandover::Kind::kGiveBack:
        if (t->holder == character) {
          t->ball = with_state(t->ball, BallFlight::of(h.state));
          t->holder = 0;
        }
        break;
    }
  }
  handovers_.clear();
}

void Scene::expire_threats() {
  expired_.clear();
  threats_.for_each([&](SlotId id, const SceneThreat& t) {
    const bool resting =
        t.ball.position.y() <= t.ball.radius + 1e-3f && t.ball.velocity.norm() < kRestSpeed;
    // A host-flown ball lives as long as the host's body does: only the host removes it.
    const bool over =
        t.flight.host_flown ? t.leaving : t.leaving || t.age > kThreatLifetime || resting;
    if (t.holder == 0 && over) expired_.push_back(id);
  });
  for (SlotId id : expired_) threats_.erase(id);
}

// The threats each character must look at this step: those whose path from above comes within
// the farthest any character looks (its recognition horizon, or its claim look-ahead) and the
// widest reach any character tests them with. The pelvis may move during the step; the slack
// covers a host step's worth of any motion.
void Scene::build_broadphase(int steps) {
  constexpr float kPelvisSlack = 0.5f;  // [m]
  constexpr int kClaimLookahead = 32;   // the claim sweep's lead and more [steps]
  pelvis_.clear();
  if (threats_.size() == 0) {
    broadphase_.clear(characters_.size());  // nothing to look at: every list is empty
    return;
  }
  float horizon = static_cast<float>(steps + kClaimLookahead) * def_.physics_step;
  float tolerance = 0.0f;
  characters_.for_each([&](SlotId, const std::unique_ptr<CharacterController>& c) {
    pelvis_.push_back(c->pelvis_in_scene());
    horizon = std::max(horizon, c->def().recognition_horizon_s);
    tolerance = std::max({tolerance, c->def().miss_tolerance_m, c->response_model().sweep_margin});
  });
  broadphase_.build(threats_, pelvis_, horizon, kBodyReach + tolerance + kPelvisSlack);
}

Status Scene::step(float dt) {
  if (auto bad = check(dt, kStepDtLimit)) {
    return Error{ErrorCode::kInvalidArgument, "scene: step " + *bad};
  }
  carry_ += dt;
  // The tolerance keeps a host's 1/60 s (not exact in float) from losing a physics step.
  const int steps = static_cast<int>(std::floor(carry_ / def_.physics_step + 1e-3f));
  if (steps <= 0) return {};
  carry_ = std::max(0.0f, carry_ - static_cast<float>(steps) * def_.physics_step);
  const int64_t step0 = step_count_;
  fly_threats(steps);
  // Time is counted in steps so that hours of play do not round it away.
  step_count_ += steps;
  time_ = static_cast<float>(static_cast<double>(step_count_) * def_.physics_step);
  build_broadphase(steps);
  share_verification_budget();
  size_t index = 0;
  int64_t spent = 0;
  characters_.for_each([&](SlotId id, const std::unique_ptr<CharacterController>& c) {
    // A share is cut to what is left, so that the step overruns its budget by one unit of work
    // at most, however many characters it serves.
    const int64_t share =
        std::min(verification_share(id), std::max<int64_t>(0, verification_stats_.budget - spent));
    c->update(step0, steps, threats_, broadphase_.candidates(index++), scratch_, handovers_,
              events_, share);
    spent += c->verification_spent();
    if (!handovers_.empty()) apply_handovers(id);
  });
  verification_stats_.spent = spent;
  verify_debt_ = std::max<int64_t>(0, spent - verification_stats_.budget);
  expire_threats();
  return {};
}

// The characters verifying at the start of the step share its budget, the most urgent impact
// first (then by id: deterministic): each gets an equal share of at least kMinVerifyShare, as
// many as the budget allows; the others wait, playing their classifier's choice, and are served
// when a share frees up while a switch can still help. What the last step overran (a slice ends
// only between units of work) is taken off this one's budget.
void Scene::share_verification_budget() {
  verify_order_.clear();
  verify_shares_.clear();
  characters_.for_each([&](SlotId id, const std::unique_ptr<CharacterController>& c) {
    if (c->verifying()) verify_order_.emplace_back(c->verification_deadline(), id);
  });
  const int64_t budget = std::max<int64_t>(
      0, static_cast<int64_t>(std::llround(def_.verify_budget_us * 1000.0)) - verify_debt_);
  std::sort(verify_order_.begin(), verify_order_.end());
  const int64_t servable = budget / kMinVerifyShare;
  const size_t served = std::min(verify_order_.size(), static_cast<size_t>(servable));
  for (size_t i = 0; i < served; ++i) {
    verify_shares_.emplace_back(verify_order_[i].second, budget / static_cast<int64_t>(served));
  }
  verification_stats_ = {budget, 0, static_cast<int>(served),
                         static_cast<int>(verify_order_.size() - served)};
}

int64_t Scene::verification_share(SlotId id) const {
  for (const auto& [who, share] : verify_shares_) {
    if (who == id) return share;
  }
  return 0;
}

Result<const Pose*> Scene::character_pose(SlotId id) const {
  const CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  return &c->pose();
}

Result<Transform> Scene::character_placement(SlotId id) const {
  const CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  return c->placement();
}

Result<ControllerState> Scene::character_state(SlotId id) const {
  const CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  return c->state();
}

const CharacterController* Scene::character(SlotId id) const { return find_character(id); }

std::vector<SceneEvent> Scene::take_events() {
  std::vector<SceneEvent> out(events_.begin(), events_.end());
  events_.clear();
  return out;
}

size_t Scene::character_count() const { return characters_.size(); }

size_t Scene::threat_count() const { return threats_.size(); }

}  // namespace flinch
