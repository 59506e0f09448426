// SPDX-License-Identifier: MIT
// The anticipation controller of one character: idle → anticipate → respond → recover → idle.
//
//   idle        the idle loop plays (placed where the last transition left the character);
//   anticipate  a threat was recognised (its predicted time to impact fell under the horizon),
//               the reaction delay passed, the classifier chose a clip, and a Transition (the
//               same synthesis the bake's what-ifs ran) blends into it, retimed so that its apex
//               meets the predicted impact;
//   respond     a ball may touch the body within the response model's lead time (or the host
//               reported a hit): a PhysicalResponse — the one the bake's what-ifs run — takes
//               over from the motion's pose and velocities at that very physics step, borrows the
//               ball from the scene, and tracks the motion with gains lowered on impact; once
//               the balls can touch the body no more, the motion it tracks is a hit reaction
//               (set_reactions), chosen by the segment touched first and the hit's side and size;
//   recover     the ragdoll crossfades back to the animation, and the anticipation (or the
//               reaction, once played) transitions back to the idle (without foot sliding: the
//               same Transition, into the idle clip).
//
// The Scene owns controllers and threats and calls update() once per host step. Time is counted
// in physics steps, as the what-if counts it, so that a motion and a response here are the
// what-if's step for step. Everything is in the character's model frame except the threats,
// handovers and events (scene frame).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "runtime/anim/library.h"
#include "runtime/anim/pose.h"
#include "runtime/body/body_model.h"
#include "runtime/body/capsule_distance.h"
#include "runtime/control/hit_reactions.h"
#include "runtime/control/host_motion.h"
#include "runtime/control/scene_records.h"
#include "runtime/core/limits.h"
#include "runtime/core/random.h"
#include "runtime/response/physical_response.h"
#include "runtime/response/what_if.h"
#include "runtime/selection/classifier.h"
#include "runtime/selection/features.h"
#include "runtime/selection/verification.h"
#include "runtime/synthesis/transition.h"

namespace flinch {

/// How a character anticipates. The last four fields are the paper's remedies for characters that
/// react "super-humanly": all seeded, so a run is deterministic. Each limit is the constant above
/// its field.
struct ControllerDef {
  /// A threat is recognised once its predicted time to impact is below this.
  static constexpr FieldLimit kRecognitionHorizonLimit{
      "recognition_horizon_s", {0.05f}, {5.0f}, "s"};
  float recognition_horizon_s = 1.6f;
  /// Threats that pass farther than this from the body are not acted on.
  static constexpr FieldLimit kMissToleranceLimit{"miss_tolerance_m", {0.0f}, {2.0f}, "m"};
  float miss_tolerance_m = 0.25f;
  /// From recognition to the choice and the start of the anticipation.
  static constexpr FieldLimit kReactionDelayLimit{"reaction_delay_s", {0.0f}, {1.0f}, "s"};
  float reaction_delay_s = 0.08f;
  /// Probability that the choice is a random clip of the target region instead of the
  /// classifier's.
  static constexpr FieldLimit kSelectionNoiseLimit{"selection_noise", {0.0f}, {1.0f}, ""};
  float selection_noise = 0.0f;
  /// Probability of not anticipating a threat at all (the character still responds to the hit).
  static constexpr FieldLimit kFailureRateLimit{"failure_rate", {0.0f}, {1.0f}, ""};
  float failure_rate = 0.0f;
  uint64_t seed = 1;
  /// False: the character never anticipates, and only responds physically (a baseline).
  bool anticipate = true;
  /// The ragdoll keeps the body this long after the last threat contact.
  static constexpr FieldLimit kResponseHoldLimit{"response_hold_s", {0.0f}, {3.0f}, "s"};
  float response_hold_s = 0.35f;
  /// Crossfade from the ragdoll's pose back to the animation.
  static constexpr FieldLimit kReturnBlendLimit{"return_blend_s", {0.02f}, {2.0f}, "s"};
  float return_blend_s = 0.25f;
  /// Crossfade when a more urgent threat re-plans an anticipation.
  static constexpr FieldLimit kReplanBlendLimit{"replan_blend_s", {0.02f}, {1.0f}, "s"};
  float replan_blend_s = 0.15f;
  /// Once the threat is over, the anticipation holds this long past its apex before the
  /// character transitions back to the idle.
  static constexpr FieldLimit kApexHoldLimit{"apex_hold_s", {0.0f}, {3.0f}, "s"};
  float apex_hold_s = 0.15f;
  /// Solver iterations while a response settles: no held ball can touch the body any more and
  /// settle_after_s passed since the last contact. The bake never simulates this phase (a what-if
  /// stops once no contact is possible), so it can be cheaper than the impact, which always runs
  /// the bake's kSolverIterations.
  static constexpr FieldLimit kSettleSolverIterationsLimit{
      "settle_solver_iterations", {1.0f}, {static_cast<float>(kSolverIterations)}, ""};
  int settle_solver_iterations = 6;
  static constexpr FieldLimit kSettleAfterLimit{"settle_after_s", {0.0f}, {1.0f}, "s"};
  float settle_after_s = 0.05f;
  /// Verification (the scene's verify budget): how many of the classifier's best-ranked
  /// candidates are simulated against the throw. The best of the first 4 is 8.8 % of the
  /// oracle's damage above it on the held-out bake, of the first 8 4.2 %.
  static constexpr FieldLimit kVerifyCandidatesLimit{"verify_candidates", {1.0f}, {16.0f}, ""};
  int verify_candidates = 4;

  /// Rules: the limits above.
  Status validate() const;
};

/// What a character is made of; shared by every character using the same library and classifier.
/// The library, body model and classifier must outlive every character built on them.
struct CharacterAssets {
  const Library* library = nullptr;
  const BodyModel* body = nullptr;
  const Classifier* classifier = nullptr;  ///< Labels: library clip indices, -1 = keep idling.
  /// Clip work and the response model (ragdoll, vulnerability, damage, timing, step, margin):
  /// the ones the classifier was baked with.
  const WhatIfContext* what_if = nullptr;
  /// The kind of threat (SceneThreat::kind) the classifier was baked for, besides the default
  /// kind 0, which it always takes. 0: the default kind only.
  uint32_t kind = 0;
  Status validate() const;
};

/// One more kind of threat a character anticipates (CharacterController::add_threat_kind): the
/// classifier baked for it on the character's library, and that bake's response model, whose
/// vulnerability and damage settings score the character's responses to threats of the kind.
/// Both must outlive the character.
struct ThreatKindAssets {
  uint32_t kind = 0;  ///< SceneThreat::kind; not 0 (the default kind is the character's own).
  const Classifier* classifier = nullptr;
  const ResponseModel* model = nullptr;
};

/// kKnockedDown: the response's body fell and lies passive until get_up().
enum class ControllerState : uint8_t { kIdle, kAnticipate, kRespond, kRecover, kKnockedDown };
const char* to_string(ControllerState s);

/// A choice the character made, as a what-if sees it: the scenario in the frame of the playback
/// it followed (the frame the bake's features are in), the candidate, and when. simulate() of
/// these is what the game's response plays, step for step, while nothing else intervenes.
struct Decision {
  Scenario scenario;
  Candidate candidate;
  int64_t step = 0;  ///< Scene physics step of the choice.
  Transform frame;   ///< The playback frame in the character's model frame.
  SlotId threat = 0;
  /// Verification replaced the classifier's choice (`classifier_choice`) by `candidate` at
  /// this scene step; -1 while it has not. The game then plays the classifier's choice until
  /// the switch, so simulate() of the scenario no longer replays it.
  int64_t switched_step = -1;
  Candidate classifier_choice;
  /// The threat lay outside the ranges the classifier was trained on: it was classified as the
  /// nearest throw of the bake's (project_into_training), and verified as it is.
  bool outside_training = false;
};

class CharacterController {
 public:
  /// Fails on invalid assets or def, naming the field, or on a step other than the response
  /// model's (naming both).
  static Result<std::unique_ptr<CharacterController>> create(SlotId id,
                                                             const CharacterAssets& assets,
                                                             const ControllerDef& def,
                                                             const Transform& placement,
                                                             float idle_phase, float step);
  ~CharacterController();
  CharacterController(const CharacterController&) = delete;
  CharacterController& operator=(const CharacterController&) = delete;

  /// One host step: the scene advanced from step `step0` by `steps` physics steps; free threats
  /// are already where they are at the end of the step. `scratch` is the classifier's working
  /// memory, shared by every character of a scene (it is 100 KB for the default classifier, and
  /// a scene steps one character at a time). The character asks for threats in `handovers`.
  /// `candidates` are the free threats that may come near (the scene's broadphase); the others
  /// are not looked at.
  /// `verify_budget` is this step's share of the scene's verification budget, in WhatIfCost's
  /// modelled nanoseconds (0: none this step).
  void update(int64_t step0, int steps, const ThreatMap& threats,
              std::span<const SlotId> candidates, ClassifierScratchPool& scratch,
              std::vector<ThreatHandover>& handovers, std::vector<SceneEvent>& out,
              int64_t verify_budget = 0);

  /// True: a choice made from the idle is checked by simulating the classifier's shortlist
  /// (ControllerDef::verify_candidates) against the throw, in the budget the scene gives
  /// update(); a better candidate re-plans the anticipation while there is time. False: the
  /// classifier's choice is played as it is (the paper's selector).
  void enable_verification(bool on);
  /// A shortlist is being simulated: the scene gives the character a share of its budget.
  bool verifying() const { return verifying_.has_value(); }
  /// The scene time of the impact being verified for: the scene serves the most urgent first.
  float verification_deadline() const { return verifying_ ? verifying_->impact_at : 0.0f; }
  /// Modelled nanoseconds the last update() spent verifying.
  int64_t verification_spent() const { return verify_spent_; }
  /// The verification under way, if any.
  const Verification* verification() const {
    return verifying_ ? &verifying_->verification : nullptr;
  }

  /// The character also anticipates threats of `kind.kind`, choosing with `kind.classifier`.
  /// Fails, changing nothing, for kind 0 or the kind of a classifier it has, a classifier whose
  /// labels are not clips of the character's library, or a response model whose physics is not
  /// the character's (physics_difference: one body moves one way, whatever hits it).
  Status add_threat_kind(const ThreatKindAssets& kind);
  /// Every classifier it chooses with, its own first.
  std::vector<const Classifier*> classifiers() const;
  bool uses(const Classifier* classifier) const;

  /// The host's own physics hit the body at scene step `step`, with the scene's ball `threat`
  /// (0: a body of the host's own). Starts a response if none runs.
  /// `threat_kind` is its kind (SceneThreat::kind; 0 for a body of the host's own): a response
  /// it starts scores with that kind's damage settings.
  void host_hit(int64_t step, Segment segment, const Vec3& point_scene, const Vec3& impulse_scene,
                SlotId threat, uint32_t threat_kind, std::vector<SceneEvent>& out);

  /// After a contact the character plays a hit reaction from `reactions` (its clips on the
  /// skeleton of the character's library: see HitReactions, and resize_library for a sized
  /// character), instead of going on with the motion it was hit in.
  /// nullptr: no reactions (the body takes the hit and returns to its motion). Fails, keeping the
  /// reactions it had, for a library of another skeleton or without reaction clips. The library
  /// must outlive the character.
  Status set_reactions(const Library* reactions);

  /// Gives every held threat back (the character is going away).
  void give_back_threats(std::vector<ThreatHandover>& handovers);
  /// A fallen character stands again: the response ends where the body lies (its pelvis over the
  /// floor, the facing kept) and the pose blends back to the idle over return_blend_s. There is
  /// no get-up motion: the host plays its own or hides the blend. Returns false (and does
  /// nothing) unless the character is knocked down.
  bool get_up(int64_t now_step, std::vector<ThreatHandover>& handovers,
              std::vector<SceneEvent>& out);
  bool knocked_down() const { return knocked_down_; }

  /// A placement this far from the character's last one is a teleport (teleport()). Walking or
  /// running moves a character centimetres a frame. [Units: m]
  static constexpr float kTeleportDistance = 1.0f;
  /// The host moved the character's frame to `placement` (scene frame: a yaw and a ground point)
  /// at scene step `now_step`. While nothing of Flinch's plays (idle, no blend, no response) the
  /// frame follows the host's, and its velocity is how fast the character closes on a threat.
  /// Once an anticipation or a response plays, the motion owns the frame (root motion: the body
  /// stays where its feet are, and placement() says where that is) and the host's placement is
  /// not applied, unless it is a teleport.
  void set_host_placement(int64_t now_step, const Transform& placement,
                          std::vector<ThreatHandover>& handovers, std::vector<SceneEvent>& out);
  /// The host's own animation now: a canonical pose in the frame of the host's placement.
  /// Followed (follow_host_pose) instead of the idle clip.
  void set_host_pose(const Pose& canonical);
  /// The host's pose moved only its root this frame as far as Flinch needs to know: while it
  /// passes through with no threat near, the rotations are not looked at (needs_host_rotations),
  /// so a host need not retarget them. Keeps the last rotations given.
  void set_host_root(const Vec3& root_translation);
  /// Whether the next host pose must come whole (set_host_pose): Flinch plays something, a threat
  /// is tracked, or one came near in the last step.
  bool needs_host_rotations() const {
    return !passing_through() || !tracked_.empty() || threats_near_ || !has_host_pose_ ||
           host_history_.wants_sample(time_of(now_step_));
  }
  bool has_host_pose() const { return has_host_pose_; }
  /// True: the character shows the host's pose (set_host_pose) wherever the idle would play, and
  /// anticipations start from it and return into it. False: Flinch plays its idle clip.
  void follow_host_pose(bool follow);
  bool follows_host_pose() const { return follow_host_; }
  /// Following the host's pose, and nothing of Flinch's changes it: the pose out is the host's.
  bool passing_through() const { return follow_host_ && !acting(); }
  /// An anticipation, a return, a blend or a response plays: the motion owns the placement.
  bool acting() const {
    return state_ != ControllerState::kIdle || transition_ || fade_length_ > 0.0f || response_;
  }
  /// The character's frame velocity from the host's placements (scene frame, horizontal), zero
  /// while acting. [Units: m/s]
  Vec3 frame_velocity() const { return acting() ? Vec3::Zero() : frame_velocity_; }

  SlotId id() const { return id_; }
  const ControllerDef& def() const { return def_; }
  const ResponseModel& response_model() const { return *model_def_; }
  /// Where the pelvis is now, in the scene frame.
  Vec3 pelvis_in_scene() const { return placement_.apply(pose_.root_translation); }
  ControllerState state() const { return state_; }
  const Pose& pose() const { return pose_; }  ///< Model frame.
  const Transform& placement() const { return placement_; }
  const BodyModel* body() const { return assets_.body; }
  /// The clip being anticipated or returned from, -1 for none.
  int active_clip() const { return active_clip_; }
  bool responding() const { return response_ != nullptr; }
  /// Responding, and no ball can touch the body any more: the solver runs
  /// ControllerDef::settle_solver_iterations.
  bool settling() const { return response_ != nullptr && settling_; }
  /// The ragdoll while responding, else null.
  const Ragdoll* ragdoll() const { return response_ ? &response_->ragdoll() : nullptr; }
  /// The latest choice, if any.
  const std::optional<Decision>& last_decision() const { return last_decision_; }

 private:
  CharacterController(SlotId id, const CharacterAssets& assets, const ControllerDef& def,
                      const Transform& placement, float idle_phase, float step);

  // A threat this character has recognised.
  struct Tracked {
    SlotId threat = 0;
    float decide_at = 0.0f;  ///< Scene time of the choice (recognition + reaction delay).
    /// Past the reaction delay, the choice waits for a planted foot until then (see
    /// kPlantedFootWait).
    float plant_deadline = 0.0f;
    float impact_at = 0.0f;  ///< Predicted scene time of the contact.
    uint32_t path = 0;       ///< SceneThreat::path it was recognised on.
    enum class Status : uint8_t { kPending, kActing, kDone } status = Status::kPending;
  };
  struct Ignored {
    SlotId threat = 0;
    float retry_at = 0.0f;
    uint32_t path = 0;
  };
  struct Held {
    SlotId threat = 0;
    int index = 0;  ///< In the response.
  };
  // A free ball that may touch the body within the next host step: the response takes it at
  // `step`, flown there from its state at `from`.
  struct Claim {
    SlotId threat = 0;
    int64_t step = 0;
    int64_t from = 0;
    ThreatDef ball;  ///< Model frame, at `from`.
  };

  float time_of(int64_t step) const;
  // The motion: the base playback or transition at scene step s, crossfaded from fade_from_.
  void animate(int64_t s, Pose& out);
  void base_motion(int64_t s, Pose& out);
  const std::vector<Transform>& model_now();
  ClipPlayback source_at(int64_t s) const;

  struct FramedPrediction {
    Transform frame;  ///< The playback's placement in the model frame.
    ThreatDef ball;   ///< The ball in that frame.
    ThreatPrediction prediction;
  };
  // Relative to the character's frame, which moves at frame_velocity() (a walk).
  FramedPrediction predict_in_playback_frame(int64_t now, const SceneThreat& threat);
  ThreatPrediction predict_in_frame(const Transform& frame, std::span<const Transform> model,
                                    const ThreatDef& ball);
  // The sweep against the host's motion played on along its cycle (host_history_), from `now`;
  // `ball` in the playback's frame, as it flies (not relative to the moving frame).
  ThreatPrediction predict_along_host_cycle(int64_t now, const Transform& frame,
                                            const ThreatDef& ball);
  ThreatDef relative_to_frame(const ThreatDef& scene_ball) const;
  int planted_foot_side() const;
  int capture_stance(bool coasting);
  void track_feet();
  void adopt_return_alignment(int64_t now_step);
  void restart_idle(int64_t s);
  void teleport(int64_t now_step, const Transform& placement,
                std::vector<ThreatHandover>& handovers, std::vector<SceneEvent>& out);
  void recognise(int64_t now, const ThreatMap& threats, std::span<const SlotId> candidates);
  void decide(int64_t now, const ThreatMap& threats, std::vector<SceneEvent>& out);
  bool act_on(int64_t now, Tracked& tracked, const SceneThreat& threat,
              std::vector<SceneEvent>& out);
  bool plan_into(int64_t now, int clip, float time_to_impact, int planted_side);
  enum class Playing : uint8_t { kAnticipation, kReaction, kReturn };
  void play(int64_t now, Transition&& planned, const Pose* crossfade_from, Playing kind);
  void start_verification(const Decision& decision, const WhatIfContext& what_if,
                          const Classifier& classifier, std::span<const double> features,
                          Region region, float impact_at, uint32_t path);
  void verify(int64_t now, const ThreatMap& threats, int64_t budget, std::vector<SceneEvent>& out);
  void switch_to_verified(int64_t now, const VerifiedCandidate& best, std::vector<SceneEvent>& out);
  std::optional<VerifiedCandidate> better_than_playing() const;
  bool foreseen_here(SlotId threat, int64_t now_step, const ThreatDef& ball, float phase) const;
  void foresee(int64_t now_step, SlotId id, const SceneThreat& threat, float decide_at,
               float impact_at);
  void return_to_idle(int64_t now);
  void react_to_hit(int64_t now, std::vector<SceneEvent>& out);
  void settle(int64_t now, std::vector<SceneEvent>& out);

  // Response.
  bool spent(const ThreatDef& ball_model) const;
  void motion_changed() { ++motion_version_; }
  struct AheadFrame;
  const PlacedCapsules& capsules_ahead(int64_t step);
  const AheadFrame* synthesised(int64_t step) const;
  void motion_model_at(int64_t step, std::vector<Transform>& out);
  void plan_claims(int64_t now, int window, const ThreatMap& threats,
                   std::span<const SlotId> candidates, std::vector<ThreatHandover>& handovers);
  void take(const Claim& claim, const ThreatMap& threats, std::vector<ThreatHandover>& handovers);
  // The classifier and response model a threat of `kind` is met with; nullopt for a kind the
  // character has no classifier for.
  struct KindChoice {
    const Classifier* classifier;
    const ResponseModel* model;
    const WhatIfContext* what_if;  ///< The character's what-ifs scored with `model`.
  };
  std::optional<KindChoice> kind_choice(uint32_t kind) const;
  // Flinch's own idle is what the character shows: no transition, no crossfade, not the host's
  // pose. A what-if starts from it, so only a choice made from it can be verified.
  bool shows_own_idle() const { return !transition_ && fade_length_ == 0.0f && !follow_host_; }
  // The features a choice is made on: the threat's own, or, outside the classifier's training
  // ranges, the nearest trained throw's (`outside` says which).
  std::array<double, kFeatureCount> choice_features(const ThreatDef& ball,
                                                    const ThreatPrediction& p,
                                                    const Classifier& classifier,
                                                    bool& outside) const;
  // The response model that scores a response to a threat of `kind`: its own, or the
  // character's for a kind it does not know.
  const ResponseModel& response_model_for(uint32_t kind) const;
  bool begin_response(int64_t s, const ResponseModel& model);
  void run_steps(int64_t step0, int steps, const ThreatMap& threats,
                 std::vector<ThreatHandover>& handovers);
  bool can_touch_soon();
  void end_response(int64_t now, std::vector<ThreatHandover>& handovers,
                    std::vector<SceneEvent>& out);

  ThreatDef to_model(const ThreatDef& scene) const;
  ThreatDef to_scene(const ThreatDef& model) const;
  ThreatDef to_frame(const ThreatDef& model, const Transform& frame) const;

  SlotId id_;
  CharacterAssets assets_;
  const ResponseModel* model_def_;
  ControllerDef def_;
  Transform placement_;  ///< Model frame in the scene.
  float step_;
  SplitMix64 rng_;
  SynthesisRig rig_;
  SynthesisScratch scratch_;
  ClassifierScratchPool* classifier_scratch_ = nullptr;        ///< Set during update().
  std::vector<ThreatKindAssets> kinds_;                        ///< add_threat_kind.
  std::vector<std::unique_ptr<WhatIfContext>> kind_what_ifs_;  ///< One per kinds_ entry.
  int64_t now_step_ = 0;  ///< The scene step of the last update().
  bool stepped_ = false;  ///< update() ran at least once.
  ControllerState state_ = ControllerState::kIdle;

  // Base motion: the idle playback from base_start_, or a transition from transition_start_
  // (scene steps).
  ClipPlayback idle_;
  int64_t base_start_ = 0;
  std::optional<Transition> transition_;
  int64_t transition_start_ = 0;
  bool returning_ = false;  ///< transition_ goes into the idle.
  bool reacting_ = false;   ///< transition_ goes into a hit reaction.
  int active_clip_ = -1;
  SlotId active_threat_ = 0;
  float active_impact_ = 0.0f;
  std::optional<Decision> last_decision_;

  // Verification (enable_verification).
  struct Verifying {
    Verification verification;
    SlotId threat = 0;
    uint32_t path = 0;                          ///< SceneThreat::path the choice was made on.
    float impact_at = 0.0f;                     ///< Predicted scene time of the contact.
    int playing_clip = Candidate::kKeepIdling;  ///< The candidate the character plays now.
    /// Foreseen at recognition (foresee()): the scene step of the choice it is for; -1 when it
    /// began at the choice.
    int64_t decide_step = -1;
    /// The target the choice's recognition predicted (index_of(Segment), -1 before the choice)
    /// and the ball's centre there (scene frame), for the events of a switch.
    int target_segment = -1;
    Vec3 target_point = Vec3::Zero();
  };
  bool verify_enabled_ = false;
  std::optional<Verifying> verifying_;
  int64_t verify_spent_ = 0;
  std::vector<int32_t> ranked_;     ///< Working memory of the shortlist.
  std::vector<int32_t> shortlist_;  ///< The shortlist being built.
  /// The verification's what-ifs synthesise here, one after another (enable_verification makes
  /// it). On the heap so that its address outlives a move of the controller.
  std::unique_ptr<SynthesisScratch> what_if_scratch_;
  /// masked_candidates() of each region, worked out once: the choice's noise and the shortlist
  /// read them at every decision.
  std::array<std::vector<int>, kRegionCount> region_candidates_;

  // Crossfade from a frozen pose (the ragdoll's, or the motion before a re-plan).
  Pose fade_from_;
  float fade_start_ = 0.0f;
  float fade_length_ = 0.0f;  ///< 0: no crossfade.

  std::vector<Tracked> tracked_;
  std::vector<Ignored> ignored_;
  std::vector<Claim> claims_;
  // The motion's capsules at steps ahead, by step modulo the size (see capsules_ahead()).
  struct AheadFrame {
    int64_t step = -1;
    uint64_t motion = 0;  ///< motion_version_ it was synthesised for.
    Pose pose;            ///< The motion at the step: what the character shows when it gets there.
    PlacedCapsules capsules;
  };
  std::vector<AheadFrame> ahead_;
  uint64_t motion_version_ = 1;  ///< Changes whenever the motion from now on does.

  // Response.
  std::unique_ptr<PhysicalResponse> response_;
  bool knocked_down_ = false;  ///< The response's body fell; it ends only on get_up().
  // Hit reactions (set_reactions): the one of this response has begun, or was passed over.
  std::optional<HitReactions> reactions_;
  bool reacted_ = false;
  // Where the response moved the body on the floor: its steps, or where it fell (model frame).
  Vec3 response_displacement() const;
  bool step_into_motion(int64_t now, const Pose& stance);
  int freeze_stance(const Pose& pose);
  std::vector<Held> held_;
  int64_t response_start_ = 0;
  float last_contact_ = -1.0f;
  float ledger_total_ = 0.0f;
  bool settling_ = false;  ///< See settling(); decided at the end of each update.
  SlotId first_threat_ = 0;
  SlotId host_threat_ = 0;  ///< The first scene ball the host reported a hit of, this response.
  // Where the host's walk has taken the body since the response began, in its frame.
  Transform response_walk_;
  void carry_host_walk(int64_t s, std::vector<Transform>& model);

  // The host's animation (follow_host_pose) and placements.
  bool follow_host_ = false;
  bool has_host_pose_ = false;
  Pose host_pose_;                ///< Canonical, in the frame of the host's placement.
  Pose host_pose_before_;         ///< The one before it, host_pose_steps_ scene steps earlier.
  int64_t host_pose_step_ = -1;   ///< now_step_ when host_pose_ came.
  int64_t host_pose_steps_ = 0;   ///< 0: no earlier pose to take a velocity from.
  bool host_pose_whole_ = false;  ///< host_pose_ came whole (not only its root) last frame.
  bool threats_near_ = false;     ///< The last update had broadphase candidates.
  // The host's recent poses, and the body they foresee (predict_along_host_cycle).
  HostMotionHistory host_history_;
  Pose foreseen_pose_;
  std::vector<Transform> foreseen_model_;
  PlacedCapsules foreseen_capsules_;
  // The host's pose frozen where an anticipation starts from it or a return goes into it: two
  // one-pose clips, so that a transition can start from one while the other is rebuilt.
  std::array<std::optional<Clip>, 2> stances_;
  int stance_in_use_ = -1;  ///< Slot a transition plays (source or target), -1 for none.
  Vec3 frame_velocity_ = Vec3::Zero();
  Vec3 velocity_from_ = Vec3::Zero();  ///< Placement translation at velocity_step_.
  int64_t velocity_step_ = -1;         ///< -1: no earlier placement to measure from.
  // Each foot's middle in the scene at the last two host steps that looked at threats, and
  // whether both are known (planted_foot_side()).
  std::array<Vec3, 2> feet_now_{Vec3::Zero(), Vec3::Zero()};
  std::array<Vec3, 2> feet_before_{Vec3::Zero(), Vec3::Zero()};
  int64_t feet_step_ = -1;
  int64_t feet_before_step_ = -1;

  // Output and working poses.
  Pose pose_;
  Pose work_pose_;
  std::vector<Transform> model_;
  bool model_valid_ = false;
  std::vector<Transform> work_model_;
  std::vector<Transform> previous_model_;
};

}  // namespace flinch
