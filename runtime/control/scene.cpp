// SPDX-License-Identifier: MIT
#include "runtime/control/scene.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "runtime/control/controller.h"
#include "runtime/physics/ball_flight.h"

namespace flinch {
namespace {

// Ids: the slot in the low 16 bits, a generation (never 0) in the high 16, so that an id of a
// removed object never reaches the object that reuses its slot.
constexpr uint32_t kSlotBits = 16;
constexpr uint32_t kMaxSlots = 1u << kSlotBits;
uint32_t slot_of(uint32_t id) { return id & (kMaxSlots - 1); }
uint32_t generation_of(uint32_t id) { return id >> kSlotBits; }
uint32_t make_id(uint32_t slot, uint32_t generation) { return (generation << kSlotBits) | slot; }
uint32_t next_generation(uint32_t g) { return (g + 1) & 0xFFFFu ? (g + 1) & 0xFFFFu : 1u; }

// A ball leaves the scene this long after it was thrown, or once it lies still on the floor.
constexpr float kThreatLifetime = 10.0f;
constexpr float kRestSpeed = 0.3f;

Error no_such(const char* what, uint32_t id) {
  return Error{ErrorCode::kNotFound, std::string("scene: no ") + what + " with id " +
                                         std::to_string(id) + " (removed, or never created)"};
}

}  // namespace

Status SceneDef::validate() const {
  if (!std::isfinite(physics_step) || physics_step < 1.0f / 1000.0f ||
      physics_step > 1.0f / 30.0f) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene def: physics_step must be within [1/1000, 1/30] s"};
  }
  return {};
}

Scene::Scene(const SceneDef& def) : def_(def) {}
Scene::~Scene() = default;

Result<uint32_t> Scene::add_character(const CharacterAssets& assets, const ControllerDef& def,
                                      const Transform& placement, float idle_phase) {
  size_t slot = 0;
  while (slot < characters_.size() && characters_[slot]) ++slot;
  if (slot >= kMaxSlots) return Error{ErrorCode::kOutOfMemory, "scene: too many characters"};
  if (slot == characters_.size()) {
    characters_.emplace_back();
    character_generations_.push_back(0);
  }
  const uint32_t generation = next_generation(character_generations_[slot]);
  const uint32_t id = make_id(static_cast<uint32_t>(slot), generation);
  auto controller =
      CharacterController::create(id, assets, def, placement, idle_phase, def_.physics_step);
  if (!controller.ok()) return controller.error();
  character_generations_[slot] = generation;
  characters_[slot] = std::move(controller).value();
  return id;
}

CharacterController* Scene::find_character(uint32_t id) const {
  const uint32_t slot = slot_of(id);
  if (slot >= characters_.size() || !characters_[slot] || generation_of(id) == 0 ||
      character_generations_[slot] != generation_of(id)) {
    return nullptr;
  }
  return characters_[slot].get();
}

const SceneThreat* Scene::find_threat(uint32_t id) const {
  const uint32_t slot = slot_of(id);
  if (slot >= threat_alive_.size() || !threat_alive_[slot] || generation_of(id) == 0 ||
      threat_generations_[slot] != generation_of(id)) {
    return nullptr;
  }
  for (const SceneThreat& t : live_threats_) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

SceneThreat* Scene::find_threat(uint32_t id) {
  return const_cast<SceneThreat*>(std::as_const(*this).find_threat(id));
}

Status Scene::remove_character(uint32_t id) {
  CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  c->release_threats(live_threats_);
  const Classifier* classifier = c->classifier();
  characters_[slot_of(id)].reset();
  // Scratches are found by the classifier's address. Once no character uses a classifier, the
  // host may destroy it and build another, of another size, at the same address.
  const bool in_use = std::any_of(characters_.begin(), characters_.end(), [&](const auto& other) {
    return other && other->classifier() == classifier;
  });
  if (!in_use) std::erase_if(scratch_, [&](const auto& s) { return s.first == classifier; });
  return {};
}

bool Scene::has_character(uint32_t id) const { return find_character(id) != nullptr; }

Result<uint32_t> Scene::spawn_threat(const ThreatDef& ball) {
  if (Status s = ball.validate(); !s.ok()) return s.error();
  size_t slot = 0;
  while (slot < threat_alive_.size() && threat_alive_[slot]) ++slot;
  if (slot >= kMaxSlots) return Error{ErrorCode::kOutOfMemory, "scene: too many threats"};
  if (slot == threat_alive_.size()) {
    threat_alive_.push_back(0);
    threat_generations_.push_back(0);
  }
  const uint32_t generation = next_generation(threat_generations_[slot]);
  threat_generations_[slot] = generation;
  threat_alive_[slot] = 1;
  SceneThreat t;
  t.id = make_id(static_cast<uint32_t>(slot), generation);
  t.ball = ball;
  live_threats_.push_back(t);
  return t.id;
}

Status Scene::remove_threat(uint32_t id) {
  const SceneThreat* t = find_threat(id);
  if (t == nullptr) return no_such("threat", id);
  if (t->holder != 0) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: threat " + std::to_string(id) +
                     " is in contact with a character and cannot be removed until it flies free"};
  }
  std::erase_if(live_threats_, [&](const SceneThreat& s) { return s.id == id; });
  threat_alive_[slot_of(id)] = 0;
  return {};
}

Status Scene::remove_threat_when_free(uint32_t id) {
  SceneThreat* t = find_threat(id);
  if (t == nullptr) return no_such("threat", id);
  if (t->holder == 0) return remove_threat(id);
  t->leaving = true;
  return {};
}

bool Scene::has_threat(uint32_t id) const { return find_threat(id) != nullptr; }

Result<ThreatDef> Scene::threat_state(uint32_t id) const {
  const SceneThreat* t = find_threat(id);
  if (t == nullptr) return no_such("threat", id);
  return t->ball;
}

Status Scene::report_hit(uint32_t character, Role joint, const Vec3& point, const Vec3& impulse) {
  CharacterController* c = find_character(character);
  if (c == nullptr) return no_such("character", character);
  if (!is_finite(point) || !is_finite(impulse)) {
    return Error{ErrorCode::kInvalidArgument, "scene: a reported hit's point and impulse must be "
                                              "finite"};
  }
  if (impulse.norm() > 1000.0f) {
    return Error{ErrorCode::kInvalidArgument,
                 "scene: a reported hit's impulse must be at most 1000 N·s"};
  }
  // The body segment that carries the joint, or its nearest carried ancestor.
  const BodyModel* body = c->body();
  std::optional<Role> role = joint;
  while (role) {
    for (Segment s : all_segments()) {
      if (body->segment(s).joint == *role) {
        c->host_hit(time_, s, point, impulse, events_);
        return {};
      }
    }
    role = role_parent(*role);
  }
  return Error{ErrorCode::kInternal, "scene: no body segment carries the pelvis"};
}

void Scene::fly_threats(int steps) {
  const float dt = def_.physics_step;
  for (SceneThreat& t : live_threats_) {
    t.age += static_cast<float>(steps) * dt;
    if (t.holder != 0) continue;
    BallFlight flight{t.ball.position, t.ball.velocity, t.ball.radius, t.ball.restitution};
    for (int k = 0; k < steps; ++k) flight.advance(dt);
    t.ball.position = flight.position;
    t.ball.velocity = flight.velocity;
  }
}

void Scene::expire_threats() {
  for (size_t i = 0; i < live_threats_.size();) {
    const SceneThreat& t = live_threats_[i];
    const bool resting =
        t.ball.position.y() <= t.ball.radius + 1e-3f && t.ball.velocity.norm() < kRestSpeed;
    if (t.holder == 0 && (t.leaving || t.age > kThreatLifetime || resting)) {
      threat_alive_[slot_of(t.id)] = 0;
      live_threats_.erase(live_threats_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
}

Status Scene::step(float dt) {
  if (!std::isfinite(dt) || dt <= 0.0f || dt > 0.25f) {
    return Error{ErrorCode::kInvalidArgument, "scene: step dt must be within (0, 0.25] s"};
  }
  carry_ += dt;
  // The tolerance keeps a host's 1/60 s (not exact in float) from losing a physics step.
  const int steps = static_cast<int>(std::floor(carry_ / def_.physics_step + 1e-3f));
  if (steps <= 0) return {};
  carry_ = std::max(0.0f, carry_ - static_cast<float>(steps) * def_.physics_step);
  const float t0 = time_;
  fly_threats(steps);
  for (const auto& c : characters_) {
    if (c) c->update(t0, steps, live_threats_, scratch_for(c->classifier()), events_);
  }
  // Time is counted in steps so that hours of play do not round it away.
  step_count_ += static_cast<uint64_t>(steps);
  time_ = static_cast<float>(static_cast<double>(step_count_) * def_.physics_step);
  expire_threats();
  return {};
}

ClassifierScratch& Scene::scratch_for(const Classifier* classifier) {
  for (auto& [owner, scratch] : scratch_) {
    if (owner == classifier) return *scratch;
  }
  scratch_.emplace_back(classifier,
                        std::make_unique<ClassifierScratch>(classifier->make_scratch()));
  return *scratch_.back().second;
}

Result<const Pose*> Scene::character_pose(uint32_t id) const {
  const CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  return &c->pose();
}

Result<Transform> Scene::character_placement(uint32_t id) const {
  const CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  return c->placement();
}

Result<ControllerState> Scene::character_state(uint32_t id) const {
  const CharacterController* c = find_character(id);
  if (c == nullptr) return no_such("character", id);
  return c->state();
}

const CharacterController* Scene::character(uint32_t id) const { return find_character(id); }

std::vector<SceneEvent> Scene::take_events() {
  std::vector<SceneEvent> out(events_.begin(), events_.end());
  events_.clear();
  return out;
}

size_t Scene::character_count() const {
  size_t n = 0;
  for (const auto& c : characters_) n += c ? 1 : 0;
  return n;
}

size_t Scene::threat_count() const { return live_threats_.size(); }

}  // namespace flinch
