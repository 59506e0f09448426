// SPDX-License-Identifier: MIT
// What a scene and its characters hand each other: the threats the scene owns (which a character
// may borrow while its physics holds one), the handovers a character asks for, and the events.
// Everything in the scene frame.
#pragma once

#include <cstdint>

#include "runtime/anim/math.h"
#include "runtime/core/slot_map.h"
#include "runtime/physics/ball.h"

namespace flinch {

/// Who flies a threat, and who says when it touches a body.
struct ThreatFlight {
  /// The host's physics flies the ball and hands the scene its state every frame
  /// (Scene::update_threat); Flinch flies it only from one update to the next, to predict and
  /// sweep it. False: Flinch flies it alone.
  bool host_flown = false;
  /// The host reports the ball's contacts (Scene::report_hit naming it), and Flinch's physics
  /// never takes it. False: Flinch's sweep finds the contact and its physics plays it.
  bool host_contact = false;
};

/// A ball as the scene keeps it: its state now (scene frame) and who holds it.
struct SceneThreat {
  ThreatDef ball;
  SlotId holder = 0;     ///< The character whose physics flies it now; 0: the scene flies it.
  float age = 0.0f;      ///< [Units: s]
  bool leaving = false;  ///< Removed while held: it leaves once it flies free.
  ThreatFlight flight;
  /// Grows each time a host update puts the ball off the path Flinch flew it on (a deflection):
  /// a character that recognised the ball on an older path recognises it again.
  uint32_t path = 0;
  /// What kind of threat it is: an id the host gives kind names (a ball, a rock), which picks
  /// the classifier a character chooses with (CharacterController::add_threat_kind). 0, the
  /// default, is the kind of each character's own classifier.
  uint32_t kind = 0;
};

/// The scene's threats, by id. Characters read them; only the scene writes.
using ThreatMap = SlotMap<SceneThreat>;

/// A character takes a free threat into its physics, reports the state of one it holds, or gives
/// one back. The scene applies them right after the character's update, so the next character
/// already sees the threat held.
struct ThreatHandover {
  enum class Kind : uint8_t { kBorrow, kUpdate, kGiveBack };
  Kind kind = Kind::kBorrow;
  SlotId threat = 0;
  ThreatDef state;  ///< kUpdate, kGiveBack: the ball's state now (scene frame).
};

struct SceneEvent {
  enum class Type : uint8_t {
    kAnticipationStarted,  ///< clip (library index), threat, time.
    kContact,              ///< A response ended: segment first touched, impulse, damage, threat.
    kRecovered,            ///< Back to the idle.
    kHostHit,              ///< The host reported a hit (its own physics); a response starts.
    /// The choice was made (after the reaction delay): the predicted target segment and point,
    /// and the clip chosen, -1 when the character keeps idling (the classifier's choice, or an
    /// occasional failure). A kAnticipationStarted with the same fields follows for a clip.
    kThreatRecognised,
    /// As kThreatRecognised, for a threat of a kind the character has no classifier for: it
    /// does not anticipate it (clip -1) and responds physically if it is hit.
    kThreatKindUnknown,
    /// The body fell (a pushable body's push that no step could catch): it lies passive until
    /// the host gets it up (Scene::get_up). segment: the one touched first; threat: what hit.
    kKnockedDown,
    /// The contact is over and the body reacts to it: clip is the reaction playing (an index of
    /// the character's reactions library, CharacterController::set_reactions), segment the one
    /// touched first, impulse the hit's so far; threat: what hit.
    kReaction,
  };
  Type type = Type::kAnticipationStarted;
  SlotId character = 0;  ///< Scene character id.
  SlotId threat = 0;     ///< Scene threat id (0 for a host hit by a body the scene does not know).
  /// Scene time of the event; for kContact, of the first contact (the event itself comes when
  /// the response ends, with the whole impulse). [Units: s]
  float time = 0.0f;
  int clip = -1;  ///< kAnticipationStarted: the clip chosen; kReaction: the reaction clip.
  /// kContact and kHostHit: the body segment touched first; kAnticipationStarted: the one the
  /// threat is predicted to hit (the recognised target).
  int segment = -1;
  /// kContact, kHostHit: first contact point; kAnticipationStarted: the ball's predicted centre
  /// at the contact. Scene frame. [Units: m]
  Vec3 point = Vec3::Zero();
  Vec3 impulse = Vec3::Zero();  ///< kContact: total threat impulse on the body. [Units: N·s]
  float damage = 0.0f;          ///< kContact: paper eq. 1 with the clip's effort.
  /// kThreatRecognised: the predicted scene time of the contact, seen from the character as it
  /// moved at the choice. [Units: s]
  float impact_time = 0.0f;
};

}  // namespace flinch
