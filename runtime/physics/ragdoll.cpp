// SPDX-License-Identifier: MIT
#include "runtime/physics/ragdoll.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "runtime/anim/joint_angles.h"
#include "runtime/anim/pose.h"
#include "runtime/anim/range_of_motion.h"

namespace flinch {
namespace {

constexpr float kDegToRad = std::numbers::pi_v<float> / 180.0f;
constexpr int kLeft = 0;
constexpr int kRight = 1;
// A foot whose sole is this close to the floor stands on it. [Units: m]
constexpr float kOnGroundHeight = 0.02f;
// A fallen body's joint motors brake with this fraction of the joint's strength.
constexpr float kFallenJointBrake = 0.15f;

btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 from_bt(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
btQuaternion bt(const Quat& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
Quat from_bt(const btQuaternion& q) { return Quat(q.w(), q.x(), q.y(), q.z()); }
btTransform bt(const Transform& t) { return btTransform(bt(t.rotation), bt(t.translation)); }
Transform from_bt(const btTransform& t) {
  return {from_bt(t.getRotation()).normalized(), from_bt(t.getOrigin())};
}

// Rotation vector (axis * angle) of q, the short way round.
Vec3 rotation_vector(const Quat& q_in) {
  const Quat q = q_in.w() < 0.0f ? Quat(-q_in.w(), -q_in.x(), -q_in.y(), -q_in.z()) : q_in;
  const Eigen::AngleAxisf aa(q);
  return aa.angle() * aa.axis();
}

// The segment's body frame (centre of mass, principal axes) in its joint's frame.
Transform body_frame(const BodySegment& s) { return {s.inertia_rotation, s.com}; }

Transform body_world(const BodySegment& s, std::span<const Transform> joint_model) {
  return joint_model[static_cast<size_t>(index_of(s.joint))] * body_frame(s);
}

// Rotation taking X, Y, Z onto the joint's flex, twist and side axes, so that the constraint's
// three angles are (roughly, Euler XYZ) the clip format's channels and the range-of-motion table
// applies to them.
Quat channel_frame(Role role) {
  const JointAxes& a = joint_axes(role);
  Eigen::Matrix3f m;
  m.col(0) = a.flex;
  m.col(1) = a.twist;
  m.col(2) = a.side;
  if (m.determinant() < 0.0f) m.col(2) = -m.col(2);
  return Quat(m).normalized();
}

size_t foot_body(int side) {
  return static_cast<size_t>(index_of(side == 0 ? Segment::kFootL : Segment::kFootR));
}

}  // namespace

std::array<JointGain, kSegmentCount> RagdollDef::default_joint_gains() {
  std::array<JointGain, kSegmentCount> g{};
  auto set = [&](Segment s, float strength) {
    g[static_cast<size_t>(index_of(s))] = JointGain{0.8f, strength};
  };
  // Peak joint torques of adults, roughly (Anderson et al. 2007, Kulig et al. 1984): hips and
  // trunk several hundred N·m, knees ~250, shoulders ~100-150, elbows ~80, ankles ~150, neck
  // ~50, wrists ~20.
  set(Segment::kPelvis, 0.0f);
  set(Segment::kAbdomen, 400.0f);
  set(Segment::kChest, 400.0f);
  set(Segment::kHead, 60.0f);
  for (Segment s : {Segment::kUpperArmL, Segment::kUpperArmR}) set(s, 150.0f);
  for (Segment s : {Segment::kForearmL, Segment::kForearmR}) set(s, 90.0f);
  for (Segment s : {Segment::kHandL, Segment::kHandR}) set(s, 25.0f);
  for (Segment s : {Segment::kThighL, Segment::kThighR}) set(s, 400.0f);
  for (Segment s : {Segment::kShinL, Segment::kShinR}) set(s, 300.0f);
  for (Segment s : {Segment::kFootL, Segment::kFootR}) set(s, 150.0f);
  return g;
}

Segment parent_segment(Segment s) {
  switch (s) {
    case Segment::kAbdomen:
    case Segment::kThighL:
    case Segment::kThighR:
      return Segment::kPelvis;
    case Segment::kChest:
      return Segment::kAbdomen;
    case Segment::kHead:
    case Segment::kUpperArmL:
    case Segment::kUpperArmR:
      return Segment::kChest;
    case Segment::kForearmL:
      return Segment::kUpperArmL;
    case Segment::kForearmR:
      return Segment::kUpperArmR;
    case Segment::kHandL:
      return Segment::kForearmL;
    case Segment::kHandR:
      return Segment::kForearmR;
    case Segment::kShinL:
      return Segment::kThighL;
    case Segment::kShinR:
      return Segment::kThighR;
    case Segment::kFootL:
      return Segment::kShinL;
    case Segment::kFootR:
      return Segment::kShinR;
    case Segment::kPelvis:
      break;
  }
  return Segment::kPelvis;
}

Ragdoll::Ragdoll(PhysicsWorld& world, const BodyModel& body, const RagdollDef& def)
    : world_(world), body_model_(body), def_(def) {}

Ragdoll::~Ragdoll() {
  btDiscreteDynamicsWorld& w = world_.bullet();
  for (auto& p : pins_) {
    if (p) w.removeConstraint(p.get());
  }
  for (auto& j : joints_) {
    if (j) w.removeConstraint(j.get());
  }
  for (auto& b : bodies_) {
    if (b) w.removeRigidBody(b.get());
  }
}

Result<std::unique_ptr<Ragdoll>> Ragdoll::build(PhysicsWorld& world, const Skeleton& skeleton,
                                                const BodyModel& body, const RagdollDef& def,
                                                std::span<const Transform> joint_model,
                                                std::span<const Transform> previous) {
  if (skeleton.joint_count() != kRoleCount || joint_model.size() < kRoleCount ||
      previous.size() < kRoleCount) {
    return Error{ErrorCode::kInvalidArgument, "ragdoll: needs the canonical skeleton's transforms"};
  }
  for (size_t j = 0; j < kRoleCount; ++j) {
    if (!is_finite(joint_model[j].translation) || !is_finite(joint_model[j].rotation) ||
        !is_finite(previous[j].translation) || !is_finite(previous[j].rotation)) {
      return Error{ErrorCode::kInvalidArgument, "ragdoll: joint '" +
                                                    std::string(role_name(static_cast<Role>(j))) +
                                                    "' has a non-finite start transform"};
    }
  }
  std::unique_ptr<Ragdoll> r(new Ragdoll(world, body, def));
  const float dt = world.step_size();
  WorldArena::Scope scope(world.arena());  // the bodies and joints live with their world

  for (Segment s : all_segments()) {
    const size_t i = static_cast<size_t>(index_of(s));
    const BodySegment& seg = body.segment(s);
    r->capsules_[i] =
        std::make_unique<btCapsuleShape>(seg.capsule.radius, 2.0f * seg.capsule.half_length);
    r->shapes_[i] = std::make_unique<btCompoundShape>();
    const Transform local =
        body_frame(seg).inverse() * Transform{seg.capsule.rotation, seg.capsule.center};
    r->shapes_[i]->addChildShape(bt(local), r->capsules_[i].get());
    const Transform start = body_world(seg, joint_model);
    const Transform before = body_world(seg, previous);
    btRigidBody::btRigidBodyConstructionInfo info(seg.mass, nullptr, r->shapes_[i].get(),
                                                  bt(seg.inertia));
    info.m_startWorldTransform = bt(start);
    info.m_friction = 0.8f;
    info.m_restitution = 1.0f;  // Bullet multiplies restitutions: the ball's own one decides.
    r->bodies_[i] = std::make_unique<btRigidBody>(info);
    btRigidBody& b = *r->bodies_[i];
    b.setActivationState(DISABLE_DEACTIVATION);
    b.setLinearVelocity(bt(Vec3((start.translation - before.translation) / dt)));
    b.setAngularVelocity(
        bt(Vec3(rotation_vector(start.rotation * before.rotation.conjugate()) / dt)));
    world.register_segment_body(&b, static_cast<int>(i));
    world.bullet().addRigidBody(&b, kGroupCharacter, kGroupGround | kGroupThreat);
    b.setGravity(btVector3(0, 0, 0));  // compensated: see the header
    r->target_[i] = start;
    r->previous_target_[i] = before;
  }

  for (Segment s : all_segments()) {
    if (s == Segment::kPelvis) continue;
    const size_t c = static_cast<size_t>(index_of(s));
    const Segment ps = parent_segment(s);
    const size_t p = static_cast<size_t>(index_of(ps));
    const BodySegment& cs = body.segment(s);
    const BodySegment& pseg = body.segment(ps);
    // The pivot is the child's joint where the start pose has it, seen from the parent body:
    // the ragdoll has no clavicle and no separate neck, so a raised shoulder or a bent neck at
    // the start is folded into where the shoulder and head hang from the chest.
    const Transform parent_start = body_world(pseg, joint_model);
    const Vec3 pivot_world = joint_model[static_cast<size_t>(index_of(cs.joint))].translation;
    r->pivot_in_parent_[c] = parent_start.inverse().apply(pivot_world);
    r->pivot_in_child_[c] = body_frame(cs).inverse().apply(Vec3::Zero());
    const Quat axes = channel_frame(cs.joint);
    // Frame A: the child's joint frame at its anatomical zero, in the parent body (the rotation
    // part relative to the parent's joint frame, where canonical rest frames are all aligned).
    const Transform frame_a{
        (pseg.inertia_rotation.conjugate() * anatomical_neutral(cs.joint) * axes).normalized(),
        r->pivot_in_parent_[c]};
    const Transform frame_b{(cs.inertia_rotation.conjugate() * axes).normalized(),
                            r->pivot_in_child_[c]};
    auto joint = std::make_unique<btGeneric6DofSpring2Constraint>(*r->bodies_[p], *r->bodies_[c],
                                                                  bt(frame_a), bt(frame_b), RO_XYZ);
    // Range of motion, widened by the margin (more for joints that stand in for two: the
    // shoulder carries the clavicle, the head the neck).
    const RomLimits& rom = s == Segment::kHead ? rom_limits(Role::kNeck) : rom_limits(cs.joint);
    float margin = def.limit_margin_deg;
    if (s == Segment::kHead || s == Segment::kUpperArmL || s == Segment::kUpperArmR)
      margin += 30.0f;
    const float pi = std::numbers::pi_v<float>;
    auto clampx = [&](float deg) { return std::clamp(deg * kDegToRad, -pi + 0.05f, pi - 0.05f); };
    auto clampy = [&](float deg) {
      return std::clamp(deg * kDegToRad, -0.5f * pi + 0.05f, 0.5f * pi - 0.05f);
    };
    if (!def.joint_limits) {
      world.bullet().addConstraint(joint.get(), true);
      r->joints_[c] = std::move(joint);
      continue;
    }
    // Bullet measures the angles of frame B as seen turning back to frame A: measured, a knee
    // bent +10 degrees reads -10 about X. The limits are therefore the table's, negated.
    joint->setAngularLowerLimit(btVector3(clampx(-rom.flex_max - margin),
                                          clampy(-rom.twist_max - margin),
                                          clampx(-rom.side_max - margin)));
    joint->setAngularUpperLimit(btVector3(clampx(-rom.flex_min + margin),
                                          clampy(-rom.twist_min + margin),
                                          clampx(-rom.side_min + margin)));
    world.bullet().addConstraint(joint.get(), true);
    r->joints_[c] = std::move(joint);
  }
  return r;
}

void Ragdoll::soften(float scale) {
  if (!knocked_down_) gain_scale_ = std::clamp(scale, 0.0f, 1.0f);
}

void Ragdoll::track(std::span<const Transform> target_joint_model) {
  const float dt = world_.step_size();
  if (knocked_down_) {
    for (Segment s : all_segments()) {
      const size_t i = static_cast<size_t>(index_of(s));
      previous_target_[i] = target_[i];
      target_[i] = body_world(body_model_.segment(s), target_joint_model);
    }
    return;  // passive: the motors were set slack once, in knock_down()
  }
  if (world_.ledger().contact && !saw_contact_) {
    saw_contact_ = true;
    soften(def_.impact_gain_scale);
  } else if (gain_scale_ < 1.0f) {
    gain_scale_ = std::min(1.0f, gain_scale_ + (1.0f - def_.impact_gain_scale) * dt /
                                                   std::max(def_.recovery_time, dt));
  }
  for (Segment s : all_segments()) {
    const size_t i = static_cast<size_t>(index_of(s));
    previous_target_[i] = target_[i];
    target_[i] = body_world(body_model_.segment(s), target_joint_model);
  }
  // The shoulders and the head hang from the chest where the animation's clavicles and neck put
  // them: the ragdoll has neither, so their pivots follow the target (kinematic clavicles).
  for (Segment s : {Segment::kUpperArmL, Segment::kUpperArmR, Segment::kHead}) {
    const size_t c = static_cast<size_t>(index_of(s));
    const size_t p = static_cast<size_t>(index_of(parent_segment(s)));
    const Vec3 joint =
        target_joint_model[static_cast<size_t>(index_of(body_model_.segment(s).joint))].translation;
    pivot_in_parent_[c] = target_[p].inverse().apply(joint);
    btTransform frame_a = joints_[c]->getFrameOffsetA();
    frame_a.setOrigin(bt(pivot_in_parent_[c]));
    joints_[c]->setFrames(frame_a, joints_[c]->getFrameOffsetB());
  }
  servo_root(gain_scale_);
  for (Segment s : all_segments()) {
    if (s != Segment::kPelvis) servo_joint(static_cast<size_t>(index_of(s)), gain_scale_);
  }
}

void Ragdoll::servo_root(float scale) {
  // The root is held by moving the whole body as one rigid piece toward the target pelvis: every
  // body gets its share (m_i (dv + dw x r_i), I_i dw) of one rigid velocity change, so that the
  // hold strains no joint (an impulse on the pelvis alone would have to drag 70 kg through the
  // hip and spine constraints in one step and open them).
  const float dt = world_.step_size();
  btRigidBody& pelvis = *bodies_[0];
  const Vec3 x = from_bt(pelvis.getCenterOfMassPosition());
  const Transform& t = target_[0];
  const Transform& t0 = previous_target_[0];
  const Vec3 v_target = (t.translation - t0.translation) / dt;
  const Vec3 w_target = rotation_vector(t.rotation * t0.rotation.conjugate()) / dt;
  const Quat q = from_bt(pelvis.getOrientation()).normalized();
  // A pushable body is held as its feet can push against the ground. In the air of a hop the
  // motion authors (both of its feet off the floor), the legs have already pushed: the body is
  // carried along the motion as the held body is.
  const bool ground_limited = def_.pushable && motion_on_ground();
  // The way back to the target: over servo_time, but horizontally never faster than the feet's
  // friction could stop again at the target (v = sqrt(2 a d) at half the friction's
  // deceleration), so that the hold never throws the body past its place and over its toes.
  Vec3 back = (t.translation - x) / def_.servo_time;
  const Vec3 away(t.translation.x() - x.x(), 0.0f, t.translation.z() - x.z());
  const float return_cap = std::sqrt(def_.ground_friction * 9.81f * away.norm());
  const float return_speed = std::hypot(back.x(), back.z());
  if (ground_limited && return_speed > return_cap) {
    back.x() *= return_cap / return_speed;
    back.z() *= return_cap / return_speed;
  }
  const Vec3 dv = def_.root_servo * (v_target + back - from_bt(pelvis.getLinearVelocity()));
  const Vec3 dw =
      def_.root_servo * (w_target + rotation_vector(t.rotation * q.conjugate()) / def_.servo_time -
                         from_bt(pelvis.getAngularVelocity()));
  const float mass = this->mass();
  // Strength: the force and torque the hold may spend this step, scaled on impact. The hold is
  // the ground's reaction on the planted feet: horizontally no more than their friction gives,
  // and nothing at all while no foot is planted.
  if (ground_limited && !foot_on_ground(kLeft) && !foot_on_ground(kRight)) return;
  // Softened on impact like the joints: the feet's grip is there at once, but the legs' push
  // against it comes back with the reflexes (recovery_time).
  const float weight = mass * 9.81f;
  const float horizontal = Vec3(dv.x(), 0.0f, dv.z()).norm() * mass / dt;
  const float friction_scale =
      ground_limited
          ? std::min(1.0f, def_.ground_friction * weight * scale / std::max(horizontal, 1e-6f))
          : 1.0f;
  const Vec3 dv_ground(friction_scale * dv.x(), dv.y(), friction_scale * dv.z());
  const float force = mass * dv_ground.norm() / dt;
  const float limit_scale = std::min(1.0f, def_.root_force * scale / std::max(force, 1e-6f));
  // ~ whole-body inertia about the pelvis
  auto torque_of = [&](const Vec3& turn) { return mass * 0.1f * turn.norm() / dt; };
  auto scale_to = [&](float limit, const Vec3& turn) {
    return std::min(1.0f, limit * scale / std::max(torque_of(turn), 1e-6f));
  };
  Vec3 turn = scale_to(def_.root_torque, dw) * dw;
  if (ground_limited) {
    // The feet tip the body no harder than the weight acting at the edge of the sole: the centre
    // of pressure stays under the feet (half a foot's length from the ankle's line, about). They
    // turn it about the vertical no harder either, separately: a twist of the motion is not held
    // back by how far it leans (capping both together took the pelvis twists past the 3-degree
    // tracking bound), and a stronger twist drags a welded foot (2.2 mm under an 80 N·s push).
    const BodySegment& foot = body_model_.segment(Segment::kFootL);
    const float sole_torque = weight * (foot.capsule.half_length + foot.capsule.radius);
    const Vec3 tip(dw.x(), 0.0f, dw.z());
    const Vec3 yaw(0.0f, dw.y(), 0.0f);
    turn = scale_to(std::min(def_.root_torque, sole_torque), tip) * tip +
           scale_to(std::min(def_.root_torque, sole_torque), yaw) * yaw;
  }
  for (size_t i = 0; i < kSegmentCount; ++i) {
    // A pinned foot stays where it stands: the hold moves the body above it.
    if ((i == foot_body(kLeft) && foot_pinned(kLeft)) ||
        (i == foot_body(kRight) && foot_pinned(kRight))) {
      continue;
    }
    btRigidBody* b = bodies_[i].get();
    const float m = 1.0f / b->getInvMass();
    const Vec3 r = from_bt(b->getCenterOfMassPosition()) - x;
    const btMatrix3x3& inv = b->getInvInertiaTensorWorld();
    Eigen::Matrix3f inv_e;
    for (int a = 0; a < 3; ++a) {
      for (int c = 0; c < 3; ++c) inv_e(a, c) = inv[a][c];
    }
    const Vec3& w = turn;
    b->applyCentralImpulse(bt(Vec3(m * (limit_scale * dv_ground + w.cross(r)))));
    b->applyTorqueImpulse(bt(Vec3(inv_e.inverse() * w)));
  }
}

void Ragdoll::servo_joint(size_t c, float scale) {
  // The joint's own motors, solved by Bullet together with the joint and contact constraints:
  // each Euler axis of the constraint is driven at the target's rate plus the angle error over
  // servo_time, with at most the joint's strength.
  const float dt = world_.step_size();
  const size_t p = static_cast<size_t>(index_of(parent_segment(segment_at(static_cast<int>(c)))));
  btGeneric6DofSpring2Constraint& joint = *joints_[c];
  joint.calculateTransforms();
  const auto target_angles = [&](const std::array<Transform, kSegmentCount>& t) {
    const btMatrix3x3 a = (bt(t[p]) * joint.getFrameOffsetA()).getBasis();
    const btMatrix3x3 b = (bt(t[c]) * joint.getFrameOffsetB()).getBasis();
    btVector3 xyz;
    btGeneric6DofSpring2Constraint::matrixToEulerXYZ(a.transpose() * b, xyz);
    return xyz;
  };
  const btVector3 now = target_angles(target_);
  const btVector3 before = target_angles(previous_target_);
  const float pi = std::numbers::pi_v<float>;
  const auto wrap = [&](float x) { return std::remainder(x, 2.0f * pi); };
  const JointGain& gain = def_.joints[c];
  for (int axis = 0; axis < 3; ++axis) {
    const float error = wrap(now[axis] - joint.getAngle(axis));
    const float rate = wrap(now[axis] - before[axis]) / dt;
    joint.enableMotor(3 + axis, true);
    joint.setTargetVelocity(3 + axis, rate + gain.servo * error / def_.servo_time);
    joint.setMaxMotorForce(3 + axis, gain.strength * std::max(scale, 0.05f));
  }
}

void Ragdoll::pin_foot(int side, bool pinned) {
  auto& pin = pins_[static_cast<size_t>(side)];
  if (knocked_down_ || pinned == (pin != nullptr)) return;
  btDiscreteDynamicsWorld& w = world_.bullet();
  if (!pinned) {
    w.removeConstraint(pin.get());
    pin.reset();
    return;
  }
  WorldArena::Scope scope(world_.arena());
  // Welded where it stands, turned as it is: a planted foot neither skates nor rolls. Measured
  // on 10,000 random hits (docs/decisions.md, "The pushable body"): a point pin let the ankle's
  // motor turn the toes or the heel into the floor, and a pin free to rise and turn let the
  // leaning legs press the foot centimetres into it; the weld keeps nine hits in ten within the
  // issue's 2 mm of slide and 5 mm of floor.
  btRigidBody& foot = *bodies_[foot_body(side)];
  const btTransform in_foot(foot.getCenterOfMassTransform().getBasis().transpose(),
                            btVector3(0, 0, 0));
  // Held to the world's own ground body (at the identity), whose frame is the world's: its
  // axes are the world's, so x and z are the floor's. Not Bullet's static fixed body, which the
  // single-body constructor uses: every thread's worlds would share and write it.
  const btTransform in_ground(btMatrix3x3::getIdentity(), foot.getCenterOfMassPosition());
  pin = std::make_unique<btGeneric6DofSpring2Constraint>(world_.ground(), foot, in_ground, in_foot,
                                                         RO_XYZ);
  for (int axis = 0; axis < 3; ++axis) {
    pin->setLimit(axis, 0.0f, 0.0f);
    pin->setLimit(3 + axis, 0.0f, 0.0f);
  }
  // The ground and the foot still collide: the floor bears the foot as it bears any body.
  w.addConstraint(pin.get(), false);
}

// The floor as a position constraint after the solver's step. The solver meets a body's contact
// with the floor through the joints of the whole chain above it, and in the hardest steps (a
// heavy ball pressing a foot down, a body landing on a foot after a step or a hop) it leaves the
// foot centimetres under the floor for a step or more: over 10,000 random hits, 3 % sank a foot
// more than 5 mm (7 % at a fixed 14 iterations), the worst 5 cm (docs/decisions.md, "The
// pushable body"). Lifting the body out and stopping its fall is what the floor would have done
// had the solver converged; the host never sees a foot in the floor.
void Ragdoll::keep_above_floor() {
  if (!def_.pushable) return;
  for (Segment s : all_segments()) {
    const BodySegment& segment = body_model_.segment(s);
    const float lowest =
        capsule_lowest_point(segment, body_transform(s) * body_frame(segment).inverse());
    if (lowest >= 0.0f) continue;
    btRigidBody& b = *bodies_[static_cast<size_t>(index_of(s))];
    btTransform t = b.getCenterOfMassTransform();
    t.getOrigin() += btVector3(0, -lowest, 0);
    b.setCenterOfMassTransform(t);
    btVector3 v = b.getLinearVelocity();
    if (v.y() < 0) {
      v.setY(0);
      b.setLinearVelocity(v);
    }
  }
}

// The weld as a position constraint after the solver's step, for the same reason as the floor
// above: in the hardest steps (a heavy ball on the leg above a planted foot, a body landing after
// a step) the solver leaves the weld a few millimetres open, and a foot that creeps while it
// stands is the skate an animator sees first. Over 10,000 random hits the weld alone let one
// unstruck planted foot in a hundred slide more than 1.7 mm, the worst 3.6 mm (docs/decisions.md,
// "The pushable body"); put back, none moves. What the foot gives up goes into its ankle, whose
// pivots part no more than they did with the weld alone.
void Ragdoll::keep_planted_feet() {
  if (!def_.pushable) return;
  for (int side : {kLeft, kRight}) {
    const auto& pin = pins_[static_cast<size_t>(side)];
    if (!pin) continue;
    btRigidBody& foot = *bodies_[foot_body(side)];
    // The pin's frames: the ground's holds the foot's centre where it was pinned, with the world's
    // axes; the foot's is its turn at the pin, undone.
    const btTransform pinned(pin->getFrameOffsetB().getBasis().transpose(),
                             pin->getFrameOffsetA().getOrigin());
    foot.setCenterOfMassTransform(pinned);
    foot.setLinearVelocity(btVector3(0, 0, 0));
    foot.setAngularVelocity(btVector3(0, 0, 0));
  }
}

bool Ragdoll::foot_on_ground(int side) const {
  if (foot_pinned(side)) return true;
  const Segment s = side == kLeft ? Segment::kFootL : Segment::kFootR;
  const BodySegment& foot = body_model_.segment(s);
  return capsule_lowest_point(foot, body_transform(s) * body_frame(foot).inverse()) <=
         kOnGroundHeight;  // the world's floor is the plane y = 0
}

bool Ragdoll::motion_on_ground() const {
  for (Segment s : {Segment::kFootL, Segment::kFootR}) {
    const BodySegment& foot = body_model_.segment(s);
    const Transform& target = target_[static_cast<size_t>(index_of(s))];
    if (capsule_lowest_point(foot, target * body_frame(foot).inverse()) <= kOnGroundHeight) {
      return true;
    }
  }
  return false;
}

Vec3 Ragdoll::foot_pin(int side) const {
  const auto& pin = pins_[static_cast<size_t>(side)];
  return pin ? from_bt(pin->getFrameOffsetA().getOrigin())  // the ground's frame is the world's
             : from_bt(bodies_[foot_body(side)]->getCenterOfMassPosition());
}

void Ragdoll::knock_down() {
  if (knocked_down_) return;
  pin_foot(kLeft, false);
  pin_foot(kRight, false);
  knocked_down_ = true;
  gain_scale_ = 0.0f;
  const btVector3 gravity = world_.bullet().getGravity();
  for (size_t i = 0; i < kSegmentCount; ++i) {
    bodies_[i]->setGravity(gravity);
    // A falling limb meets the floor at several m/s, a centimetre or more per step: swept, it
    // stops on it instead of sinking in before the contact pushes it out.
    const float radius = capsules_[i]->getRadius();
    bodies_[i]->setCcdMotionThreshold(0.1f * radius);
    bodies_[i]->setCcdSweptSphereRadius(0.8f * radius);
  }
  // The joints go slack: a motor that only brakes the relative spin a little, so that the body
  // folds as a body does and not as a chain of free links.
  for (Segment s : all_segments()) {
    if (s == Segment::kPelvis) continue;
    btGeneric6DofSpring2Constraint& joint = *joints_[static_cast<size_t>(index_of(s))];
    for (int axis = 0; axis < 3; ++axis) {
      joint.enableMotor(3 + axis, true);
      joint.setTargetVelocity(3 + axis, 0.0f);
      joint.setMaxMotorForce(
          3 + axis, kFallenJointBrake * def_.joints[static_cast<size_t>(index_of(s))].strength);
    }
  }
}

void Ragdoll::apply_impulse(Segment s, const Vec3& point, const Vec3& impulse) {
  btRigidBody& body = *bodies_[static_cast<size_t>(index_of(s))];
  body.activate(true);
  body.applyImpulse(bt(impulse), bt(Vec3(point - from_bt(body.getCenterOfMassPosition()))));
  soften(def_.impact_gain_scale);
}

void Ragdoll::read_pose(const Skeleton& skeleton, std::span<const Transform> target_joint_model,
                        Pose& out) const {
  const int n = skeleton.joint_count();
  // Which body carries each joint (-1: none), from the body model.
  std::array<int, kRoleCount> carrier;
  carrier.fill(-1);
  for (Segment s : all_segments()) {
    carrier[static_cast<size_t>(index_of(body_model_.segment(s).joint))] = index_of(s);
  }
  std::array<Transform, kRoleCount> model;
  for (int j = 0; j < n; ++j) {
    const size_t jj = static_cast<size_t>(j);
    if (carrier[jj] >= 0) {
      const Segment s = segment_at(carrier[jj]);
      model[jj] = body_transform(s) * body_frame(body_model_.segment(s)).inverse();
    } else {
      const size_t p = static_cast<size_t>(skeleton.parent(j));
      model[jj] = model[p] * (target_joint_model[p].inverse() * target_joint_model[jj]);
    }
  }
  out.root_translation = model[0].translation;
  out.rotations[0] = model[0].rotation;
  for (int j = 1; j < n; ++j) {
    const size_t jj = static_cast<size_t>(j);
    const size_t p = static_cast<size_t>(skeleton.parent(j));
    out.rotations[jj] = (model[p].rotation.conjugate() * model[jj].rotation).normalized();
  }
}

Transform Ragdoll::body_transform(Segment s) const {
  return from_bt(bodies_[static_cast<size_t>(index_of(s))]->getWorldTransform());
}

float Ragdoll::threat_impulse(Segment s) const { return world_.ledger().magnitude(index_of(s)); }

Vec3 Ragdoll::body_velocity(Segment s) const {
  return from_bt(bodies_[static_cast<size_t>(index_of(s))]->getLinearVelocity());
}

float Ragdoll::joint_error(Segment s) const {
  if (s == Segment::kPelvis) {
    return body_transform(s).rotation.angularDistance(target_[0].rotation);
  }
  const size_t c = static_cast<size_t>(index_of(s));
  const size_t p = static_cast<size_t>(index_of(parent_segment(s)));
  const Quat rel =
      body_transform(parent_segment(s)).rotation.conjugate() * body_transform(s).rotation;
  const Quat rel_target = target_[p].rotation.conjugate() * target_[c].rotation;
  return rel.angularDistance(rel_target);
}

float Ragdoll::joint_gap(Segment s) const {
  if (s == Segment::kPelvis) return 0.0f;
  const size_t c = static_cast<size_t>(index_of(s));
  const Transform tp = body_transform(parent_segment(s));
  const Transform tc = body_transform(s);
  return (tp.apply(pivot_in_parent_[c]) - tc.apply(pivot_in_child_[c])).norm();
}

float Ragdoll::max_angular_speed() const {
  float m = 0.0f;
  for (const auto& b : bodies_) m = std::max(m, from_bt(b->getAngularVelocity()).norm());
  return m;
}

float Ragdoll::max_linear_speed() const {
  float m = 0.0f;
  for (const auto& b : bodies_) m = std::max(m, from_bt(b->getLinearVelocity()).norm());
  return m;
}

float Ragdoll::mass() const {
  float m = 0.0f;
  for (const auto& b : bodies_) m += 1.0f / b->getInvMass();
  return m;
}

Vec3 Ragdoll::com() const {
  Vec3 moment = Vec3::Zero();
  for (const auto& b : bodies_) moment += from_bt(b->getCenterOfMassPosition()) / b->getInvMass();
  return moment / mass();
}

Vec3 Ragdoll::com_velocity() const {
  Vec3 momentum = Vec3::Zero();
  for (const auto& b : bodies_) momentum += from_bt(b->getLinearVelocity()) / b->getInvMass();
  return momentum / mass();
}

bool Ragdoll::finite() const {
  for (const auto& b : bodies_) {
    const Transform t = from_bt(b->getWorldTransform());
    if (!is_finite(t.translation) || !is_finite(t.rotation)) return false;
    if (!from_bt(b->getLinearVelocity()).allFinite()) return false;
  }
  return true;
}

}  // namespace flinch
