// SPDX-License-Identifier: MIT
// The anticipation controller of one character: idle → anticipate → respond → recover → idle.
//
//   idle        the idle loop plays (placed where the last transition left the character);
//   anticipate  a threat was recognised (its predicted time to impact fell under the horizon),
//               the reaction delay passed, the classifier chose a clip, and a Transition (the
//               same synthesis the bake's what-ifs ran) blends into it, retimed so that its apex
//               meets the predicted impact;
//   respond     a ball is about to touch the body (or the host reported a hit): a ragdoll in the
//               character's own Bullet world takes over from the current pose and velocities and
//               tracks the animation with gains lowered on impact;
//   recover     the ragdoll crossfades back to the animation, and the anticipation transitions
//               back to the idle (without foot sliding: the same Transition, into the idle clip).
//
// The Scene owns controllers and threats and calls update() once per host step. Everything here
// is in the character's model frame except the threats and events (scene frame).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "runtime/control/scene.h"
#include "runtime/core/random.h"
#include "runtime/selection/features.h"

namespace flinch {

class CharacterController {
 public:
  /// Fails on invalid assets or def, naming the field.
  static Result<std::unique_ptr<CharacterController>> create(uint32_t id,
                                                             const CharacterAssets& assets,
                                                             const ControllerDef& def,
                                                             const Transform& placement,
                                                             float idle_phase, float step);
  ~CharacterController();
  CharacterController(const CharacterController&) = delete;
  CharacterController& operator=(const CharacterController&) = delete;

  /// One host step: the scene advanced from `t0` by `steps` physics steps; free threats are
  /// already where they are at the end of the step, held ones are flown here. `scratch` is the
  /// classifier's working memory, shared by every character of a scene (it is 100 KB for the
  /// default classifier, and a scene steps one character at a time).
  void update(float t0, int steps, std::span<SceneThreat> threats, ClassifierScratch& scratch,
              std::vector<SceneEvent>& out);

  /// The host's own physics hit the body. Starts a response if none runs.
  void host_hit(float now, Segment segment, const Vec3& point_scene, const Vec3& impulse_scene,
                std::vector<SceneEvent>& out);

  /// Hands every held threat back to the scene (the character is going away).
  void release_threats(std::span<SceneThreat> threats);

  ControllerState state() const { return state_; }
  const Pose& pose() const { return pose_; }  ///< Model frame.
  const Transform& placement() const { return placement_; }
  const BodyModel* body() const { return assets_.body; }
  const Classifier* classifier() const { return assets_.classifier; }
  /// The clip being anticipated or returned from, -1 for none.
  int active_clip() const { return active_clip_; }
  bool responding() const { return ragdoll_ != nullptr; }
  /// Responding, and no ball can touch the body any more: the solver runs
  /// ControllerDef::settle_solver_iterations.
  bool settling() const { return ragdoll_ != nullptr && settling_; }
  /// The ragdoll while responding, else null.
  const Ragdoll* ragdoll() const { return ragdoll_.get(); }

 private:
  CharacterController(uint32_t id, const CharacterAssets& assets, const ControllerDef& def,
                      const Transform& placement, float idle_phase, float step);

  // A threat this character has recognised.
  struct Tracked {
    uint32_t threat = 0;
    float decide_at = 0.0f;  ///< Scene time of the choice (recognition + reaction delay).
    float impact_at = 0.0f;  ///< Predicted scene time of the contact.
    enum class Status : uint8_t { kPending, kActing, kDone } status = Status::kPending;
  };
  struct Ignored {
    uint32_t threat = 0;
    float retry_at = 0.0f;
  };
  struct Held {
    uint32_t threat = 0;
    int index = 0;  ///< In world_.
  };

  // The motion: the base playback or transition at scene time t, crossfaded from fade_from_.
  void animate(float t, Pose& out);
  void base_motion(float t, Pose& out);
  const std::vector<Transform>& model_now();
  ClipPlayback source_at(float t) const;

  struct FramedPrediction {
    Transform frame;  ///< The playback's placement in the model frame.
    ThreatDef ball;   ///< The ball in that frame.
    ThreatPrediction prediction;
  };
  FramedPrediction predict_in_playback_frame(float now, const SceneThreat& threat);
  void recognise(float now, std::span<SceneThreat> threats);
  void decide(float now, std::span<SceneThreat> threats, std::vector<SceneEvent>& out);
  bool act_on(float now, Tracked& tracked, const SceneThreat& threat,
              std::vector<SceneEvent>& out);
  bool plan_into(float now, int clip, float time_to_impact);
  void return_to_idle(float now);
  void settle(float now, std::vector<SceneEvent>& out);

  void claim_threats(float now, float dt, std::span<SceneThreat> threats);
  bool will_touch(const ThreatDef& ball_model, float horizon) const;
  void start_response(float now);
  void step_response(float t0, int steps, std::span<SceneThreat> threats);
  void end_response(float now, std::span<SceneThreat> threats, std::vector<SceneEvent>& out);

  ThreatDef to_model(const ThreatDef& scene) const;
  ThreatDef to_frame(const ThreatDef& model, const Transform& frame) const;
  SceneThreat* find(std::span<SceneThreat> threats, uint32_t id) const;

  uint32_t id_;
  CharacterAssets assets_;
  ControllerDef def_;
  Transform placement_;  ///< Model frame in the scene.
  float step_;
  SplitMix64 rng_;
  SynthesisRig rig_;
  SynthesisScratch scratch_;
  ClassifierScratch* classifier_scratch_ = nullptr;  ///< Set during update().
  ControllerState state_ = ControllerState::kIdle;

  // Base motion: the idle playback from base_start_, or a transition from transition_start_.
  ClipPlayback idle_;
  float base_start_ = 0.0f;
  std::optional<Transition> transition_;
  float transition_start_ = 0.0f;
  bool returning_ = false;  ///< transition_ goes into the idle.
  int active_clip_ = -1;
  uint32_t active_threat_ = 0;
  float active_impact_ = 0.0f;

  // Crossfade from a frozen pose (the ragdoll's, or the motion before a re-plan).
  Pose fade_from_;
  float fade_start_ = 0.0f;
  float fade_length_ = 0.0f;  ///< 0: no crossfade.

  std::vector<Tracked> tracked_;
  std::vector<Ignored> ignored_;

  // Response.
  std::unique_ptr<PhysicsWorld> world_;
  std::unique_ptr<Ragdoll> ragdoll_;
  std::vector<Held> held_;
  float response_start_ = 0.0f;
  float last_contact_ = -1.0f;
  float ledger_total_ = 0.0f;
  bool settling_ = false;  ///< See settling(); decided at the end of each update.
  std::array<Vec3, kSegmentCount> host_impulse_;
  bool host_contact_ = false;
  int first_segment_ = -1;
  Vec3 first_point_ = Vec3::Zero();  ///< Model frame.
  float first_contact_time_ = 0.0f;  ///< Scene time.
  uint32_t first_threat_ = 0;

  // Output and working poses.
  Pose pose_;
  Pose work_pose_;
  std::vector<Transform> model_;
  bool model_valid_ = false;
  std::vector<Transform> work_model_;
};

}  // namespace flinch
