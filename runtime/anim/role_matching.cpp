// SPDX-License-Identifier: MIT
#include "runtime/anim/role_matching.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <optional>

namespace flinch {
namespace {

// ---- reading a name ----------------------------------------------------------------------------

bool is_upper(char c) { return std::isupper(static_cast<unsigned char>(c)) != 0; }
bool is_lower(char c) { return std::islower(static_cast<unsigned char>(c)) != 0; }
bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// The name's words: split at separators, at lower-to-upper case changes ("LeftUpLeg"), before
// the last capital of a capital run followed by a lower-case letter ("LHipJoint" -> L, Hip,
// Joint) and between letters and digits ("Spine1"); lower-cased.
std::vector<std::string> split_words(std::string_view name) {
  std::vector<std::string> words;
  std::string word;
  auto flush = [&] {
    if (!word.empty()) words.push_back(std::move(word));
    word.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '_' || c == ' ' || c == '-' || c == '.' || c == ':' || c == '|') {
      flush();
      continue;
    }
    if (!word.empty()) {
      const char prev = name[i - 1];
      const bool case_change = is_upper(c) && (is_lower(prev) || is_digit(prev));
      const bool run_end =
          is_upper(c) && is_upper(prev) && i + 1 < name.size() && is_lower(name[i + 1]);
      const bool digit_change = is_digit(c) != is_digit(prev);
      if (case_change || run_end || digit_change) flush();
    }
    word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  flush();
  return words;
}

// What each word of the body is, as a role's part. Joints whose word is none of these play no
// role by name.
enum class Part : uint8_t {
  kNone,
  kPelvis,
  kTorso,
  kNeck,
  kHead,
  kClavicle,  // "shoulder" is both a clavicle and an upper-arm word: the chain decides
  kUpperArm,
  kForearm,
  kHand,
  kThigh,  // "hip" with a side is a thigh word (3ds Max "LeftHip"), without one the pelvis
  kShin,
  kFoot,
  kToe,
};

struct PartWord {
  std::string_view word;
  Part part;
};

// clang-format off
constexpr std::array<PartWord, 55> kPartWords = {{
    {"hips", Part::kPelvis}, {"pelvis", Part::kPelvis},
    {"spine", Part::kTorso}, {"back", Part::kTorso}, {"lowerback", Part::kTorso},
    {"upperback", Part::kTorso}, {"ab", Part::kTorso}, {"abs", Part::kTorso},
    {"abdomen", Part::kTorso}, {"abdomenlower", Part::kTorso}, {"abdomenupper", Part::kTorso},
    {"chest", Part::kTorso}, {"chestlower", Part::kTorso}, {"chestupper", Part::kTorso},
    {"upperchest", Part::kTorso}, {"torso", Part::kTorso}, {"waist", Part::kTorso},
    {"neck", Part::kNeck}, {"lowerneck", Part::kNeck}, {"upperneck", Part::kNeck},
    {"necklower", Part::kNeck}, {"neckupper", Part::kNeck},
    {"head", Part::kHead},
    {"clavicle", Part::kClavicle}, {"collar", Part::kClavicle}, {"collarbone", Part::kClavicle},
    {"shoulder", Part::kClavicle},
    {"upperarm", Part::kUpperArm}, {"uparm", Part::kUpperArm}, {"arm", Part::kUpperArm},
    {"shldr", Part::kUpperArm}, {"shldrbend", Part::kUpperArm}, {"humerus", Part::kUpperArm},
    {"forearm", Part::kForearm}, {"forearmbend", Part::kForearm}, {"lowerarm", Part::kForearm},
    {"lowarm", Part::kForearm}, {"elbow", Part::kForearm},
    {"hand", Part::kHand}, {"wrist", Part::kHand},
    {"thigh", Part::kThigh}, {"thighbend", Part::kThigh}, {"upleg", Part::kThigh},
    {"upperleg", Part::kThigh},
    {"shin", Part::kShin}, {"leg", Part::kShin}, {"lowerleg", Part::kShin},
    {"lowleg", Part::kShin}, {"calf", Part::kShin}, {"knee", Part::kShin},
    {"foot", Part::kFoot}, {"ankle", Part::kFoot},
    {"toe", Part::kToe}, {"toes", Part::kToe}, {"toebase", Part::kToe},
}};
// clang-format on

// Words that make a joint a helper: it moves with a role's joint but is never one.
constexpr std::array<std::string_view, 9> kHelperWords = {"twist", "ik",     "end",  "nub", "site",
                                                          "pole",  "target", "roll", "mch"};

Part part_of(std::string_view word, int side) {
  if (word == "hip") return side != 0 ? Part::kThigh : Part::kPelvis;
  if (word == "ball") return side != 0 ? Part::kToe : Part::kNone;
  for (const PartWord& w : kPartWords) {
    if (w.word == word) return w.part;
  }
  return Part::kNone;
}

bool known_word(std::string_view word) { return word == "hip" || part_of(word, 0) != Part::kNone; }

int side_word(std::string_view w) {
  if (w == "l" || w == "left") return 1;
  if (w == "r" || w == "right") return -1;
  return 0;
}

}  // namespace

JointName read_joint_name(std::string_view name) {
  const size_t sep = name.find_last_of(":|");
  if (sep != std::string_view::npos) name.remove_prefix(sep + 1);
  JointName out;
  std::vector<std::string> words = split_words(name);
  // 3ds Max Biped ("Bip01 L Thigh") and Mixamo ("mixamorig_Hips") prefixes.
  if (words.size() > 1 && (words[0] == "bip" || words[0] == "mixamorig")) {
    words.erase(words.begin());
    if (!words.empty() && std::all_of(words[0].begin(), words[0].end(), is_digit)) {
      words.erase(words.begin());
    }
  }
  for (const std::string& w : words) {
    if (const int side = side_word(w); side != 0 && out.side == 0) {
      out.side = side;
    } else if (std::find(kHelperWords.begin(), kHelperWords.end(), w) != kHelperWords.end()) {
      out.helper = true;
    } else if (!std::all_of(w.begin(), w.end(), is_digit)) {
      out.word += w;
    }
  }
  // A side glued to the word ("lhand", "leftarm", "footl"): split it off when the rest is a word
  // of the body.
  if (out.side == 0 && !known_word(out.word)) {
    for (std::string_view prefix : {"left", "right", "l", "r"}) {
      const std::string_view w = out.word;
      if (w.size() > prefix.size() && w.starts_with(prefix) &&
          known_word(w.substr(prefix.size()))) {
        out.side = side_word(prefix);
        out.word.erase(0, prefix.size());
        break;
      }
      if (w.size() > prefix.size() && w.ends_with(prefix) &&
          known_word(w.substr(0, w.size() - prefix.size()))) {
        out.side = side_word(prefix);
        out.word.resize(w.size() - prefix.size());
        break;
      }
    }
  }
  return out;
}

namespace {

// ---- the skeleton, read joint by joint ---------------------------------------------------------

class WordIndex {
 public:
  explicit WordIndex(const SourceSkeleton& s) : geometry_(s) {
    const int n = s.joint_count();
    names_.reserve(static_cast<size_t>(n));
    for (const std::string& name : s.names) names_.push_back(read_joint_name(name));
    sides_.resize(static_cast<size_t>(n));
    sided_by_geometry_.assign(static_cast<size_t>(n), false);
    for (int j = 0; j < n; ++j)
      sides_[static_cast<size_t>(j)] = names_[static_cast<size_t>(j)].side;
  }

  int count() const { return geometry_.count(); }
  int parent(int j) const { return geometry_.parent(j); }
  Vec3 position(int j) const { return geometry_.position(j); }
  int side(int j) const { return sides_[static_cast<size_t>(j)]; }
  bool sided_by_geometry(int j) const { return sided_by_geometry_[static_cast<size_t>(j)]; }

  Part part(int j) const {
    const JointName& n = names_[static_cast<size_t>(j)];
    return n.helper ? Part::kNone : part_of(n.word, side(j));
  }
  bool is(int j, Part p) const {
    if (part(j) == p) return true;
    // "shoulder" is an upper-arm word too (3ds Max CMU's LeftShoulder is the upper arm).
    return p == Part::kUpperArm && part(j) == Part::kClavicle &&
           names_[static_cast<size_t>(j)].word == "shoulder";
  }
  bool centred(int j) const { return side(j) == 0; }

  bool descends_from(int j, int ancestor) const { return geometry_.descends_from(j, ancestor); }
  bool coincide(int a, int b) const { return geometry_.coincide(a, b); }

  // The first joint (parents come first, so the one nearest the root) of `part` on `side`
  // below `under`; side 0 asks for a joint without a side.
  int first(Part p, int want_side, int under) const {
    for (int j = 0; j < count(); ++j) {
      if (is(j, p) && side(j) == want_side && j != under && descends_from(j, under)) return j;
    }
    return -1;
  }
  // The nearest ancestor of `below` of `part` on `side`, not above `stop` (-1: any).
  int nearest_above(Part p, int want_side, int below, int stop) const {
    for (int a = parent(below); a >= 0 && a != stop; a = parent(a)) {
      if (is(a, p) && side(a) == want_side) return a;
    }
    return -1;
  }

  // Limb words without a side marker take the side of the body they are on. The body's left is
  // the mean of the marked left joints minus the marked right ones, or, with no marker at all,
  // up (pelvis to head) crossed with forward (the feet's rest direction to their children).
  void side_unmarked_joints(int pelvis, int head) {
    const std::optional<Vec3> left = body_left(pelvis, head);
    if (!left || pelvis < 0) return;
    for (int j = 0; j < count(); ++j) {
      if (side(j) != 0 || !is_limb(j)) continue;
      const float across = (position(j) - position(pelvis)).dot(*left);
      if (std::abs(across) <= geometry_.near()) continue;  // on the mid-plane: no side
      sides_[static_cast<size_t>(j)] = across > 0.0f ? 1 : -1;
      sided_by_geometry_[static_cast<size_t>(j)] = true;
    }
  }

 private:
  bool is_limb(int j) const {
    const JointName& n = names_[static_cast<size_t>(j)];
    if (n.helper) return false;
    const Part p = part_of(n.word, 1);
    return p >= Part::kClavicle;
  }

  std::optional<Vec3> body_left(int pelvis, int head) const {
    Vec3 left_sum = Vec3::Zero(), right_sum = Vec3::Zero();
    int lefts = 0, rights = 0;
    for (int j = 0; j < count(); ++j) {
      if (!is_limb(j)) continue;
      if (side(j) > 0) left_sum += position(j), ++lefts;
      if (side(j) < 0) right_sum += position(j), ++rights;
    }
    if (lefts > 0 && rights > 0) {
      const Vec3 left =
          left_sum / static_cast<float>(lefts) - right_sum / static_cast<float>(rights);
      if (left.norm() > geometry_.near()) return left.normalized();
    }
    if (pelvis < 0 || head < 0) return std::nullopt;
    const Vec3 up = (position(head) - position(pelvis)).normalized();
    Vec3 forward = Vec3::Zero();
    for (int j = 0; j < count(); ++j) {
      const int foot = parent(j);
      if (foot < 0 || part_of(names_[static_cast<size_t>(foot)].word, 1) != Part::kFoot) continue;
      const Vec3 d = position(j) - position(foot);
      forward += d - d.dot(up) * up;
    }
    if (forward.norm() <= geometry_.near()) return std::nullopt;
    return up.cross(forward.normalized()).normalized();
  }

  SkeletonGeometry geometry_;
  std::vector<JointName> names_;
  std::vector<int> sides_;
  std::vector<bool> sided_by_geometry_;
};

// Maps `role` to `joint` (-1: leaves it unmapped): by name, or by geometry when the joint's side
// or its place in the chain decided.
void set_found(RoleMap& map, Role role, int joint, const WordIndex& w, bool chain_decided = false) {
  if (joint < 0) return;
  const bool geometry = chain_decided || w.sided_by_geometry(joint);
  map.set(role, joint, geometry ? RoleMatch::kGeometry : RoleMatch::kName);
}

// Pelvis, head, and the spine, chest and neck between them (positions as match_convention).
void match_centre(const WordIndex& w, RoleMap& map) {
  const int pelvis = w.first(Part::kPelvis, 0, -1);
  if (pelvis < 0) return;
  map.set(Role::kPelvis, pelvis, RoleMatch::kName);
  const int head = w.first(Part::kHead, 0, pelvis);
  map.set(Role::kHead, head, RoleMatch::kName);
  if (head < 0) return;
  std::vector<int> path;  // pelvis (excluded) to head (excluded), root first
  for (int a = w.parent(head); a >= 0 && a != pelvis; a = w.parent(a)) path.push_back(a);
  std::reverse(path.begin(), path.end());
  pick_torso_chain(
      path, pelvis, [&](int j) { return w.centred(j) && w.is(j, Part::kTorso); },
      [&](int j) { return w.centred(j) && w.is(j, Part::kNeck); },
      [&](int a, int b) { return w.coincide(a, b); }, map);
}

struct ArmRoles {
  Role clavicle, upper_arm, forearm, hand;
};
struct LegRoles {
  Role thigh, shin, foot, toe;
};

// The forearm first (the one nearest the chest), then up the chain to the upper arm and the
// clavicle (the nearest joints of their words above it), then down to the hand.
void match_arm(const WordIndex& w, RoleMap& map, int side, const ArmRoles& r) {
  const int chest = map.joint(Role::kChest);
  int forearm = w.first(Part::kForearm, side, chest);
  if (forearm < 0) forearm = w.first(Part::kForearm, side, -1);
  if (forearm < 0) return;
  set_found(map, r.forearm, forearm, w);
  int upper = w.nearest_above(Part::kUpperArm, side, forearm, chest);
  bool chain = false;
  if (upper < 0 && w.parent(forearm) >= 0 && w.parent(forearm) != chest) {
    upper = w.parent(forearm);  // an upper arm of no known word: the forearm's parent
    chain = true;
  }
  if (upper < 0) return;
  set_found(map, r.upper_arm, upper, w, chain);
  const int clavicle = w.nearest_above(Part::kClavicle, side, upper, chest);
  set_found(map, r.clavicle, clavicle, w);
  const int hand = w.first(Part::kHand, side, forearm);
  set_found(map, r.hand, hand, w);
}

// The shin first, then up to the thigh (the nearest thigh word above it, which skips CMU's
// LHipJoint and Daz's twist bones), then down to the foot and the toe.
void match_leg(const WordIndex& w, RoleMap& map, int side, const LegRoles& r) {
  const int pelvis = map.joint(Role::kPelvis);
  int shin = w.first(Part::kShin, side, pelvis);
  if (shin < 0) return;
  set_found(map, r.shin, shin, w);
  int thigh = w.nearest_above(Part::kThigh, side, shin, pelvis);
  bool chain = false;
  if (thigh < 0 && w.parent(shin) >= 0 && w.parent(shin) != pelvis) {
    thigh = w.parent(shin);
    chain = true;
  }
  set_found(map, r.thigh, thigh, w, chain);
  int foot = w.first(Part::kFoot, side, shin);
  if (foot < 0) foot = w.first(Part::kFoot, side, -1);  // IK feet parented elsewhere
  if (foot < 0) return;
  set_found(map, r.foot, foot, w);
  const int toe = w.first(Part::kToe, side, foot);
  set_found(map, r.toe, toe, w);
}

// ---- derivation ----------------------------------------------------------------------------

// Body proportions (Winter 2009, Table 4.1, as fractions of height H): the forearm is 0.146 H and
// the upper arm 0.186 H; the metatarsal heads sit about 0.075 H ahead of the ankle and 0.025 H
// below it; the ankle is 0.039 H above the floor and the head joint about 0.87 H.
constexpr float kForearmOverUpperArm = 0.146f / 0.186f;
constexpr float kToeAhead = 0.075f;
constexpr float kToeBelow = 0.025f;
constexpr float kAnkleToHeadJoint = 0.87f - 0.039f;
constexpr float kChestAlongSpine = 0.5f;
constexpr float kNeckAlongChestToHead = 0.6f;

// The joint's only child, when it has exactly one (a BVH End Site, a glTF end node).
int only_child(const SourceSkeleton& s, int joint) {
  int child = -1;
  for (int j = 0; j < s.joint_count(); ++j) {
    if (s.parents[static_cast<size_t>(j)] != joint) continue;
    if (child >= 0) return -1;
    child = j;
  }
  return child;
}

class Deriver {
 public:
  Deriver(const SourceSkeleton& s, RoleMap& map, bool may_add)
      : s_(s), map_(map), may_add_(may_add) {}

  Vec3 position(int j) const {
    const int n = s_.joint_count();
    return j < n ? s_.rest_global[static_cast<size_t>(j)].translation
                 : added_global_[static_cast<size_t>(j - n)].translation;
  }
  const Transform& global(int j) const {
    const int n = s_.joint_count();
    return j < n ? s_.rest_global[static_cast<size_t>(j)]
                 : added_global_[static_cast<size_t>(j - n)];
  }
  bool has(Role r) const { return map_.joint(r) >= 0; }
  Vec3 at(Role r) const { return position(map_.joint(r)); }

  // A point fixed in `parent`'s frame at `where`, carrying `role`.
  void add(Role role, int parent, const Vec3& where) {
    if (!may_add_) return;
    const Transform& p = global(parent);
    AddedJoint joint{role, parent, Transform::identity(),
                     "flinch_derived_" + std::string(role_name(role))};
    joint.rest_local.translation = p.rotation.conjugate() * (where - p.translation);
    added_global_.push_back({p.rotation, where});
    map_.set(role, s_.joint_count() + static_cast<int>(added_.size()), RoleMatch::kDerived);
    added_.push_back(std::move(joint));
  }

  void chest() {
    if (!has(Role::kSpine)) return;
    const bool shared = map_.joint(Role::kChest) == map_.joint(Role::kSpine);
    if (has(Role::kChest) && !shared) return;
    const std::optional<Role> top = has(Role::kNeck)   ? std::optional(Role::kNeck)
                                    : has(Role::kHead) ? std::optional(Role::kHead)
                                                       : std::nullopt;
    if (!top) return;
    add(Role::kChest, map_.joint(Role::kSpine),
        at(Role::kSpine) + kChestAlongSpine * (at(*top) - at(Role::kSpine)));
  }

  void neck() {
    if (has(Role::kNeck) || !has(Role::kChest) || !has(Role::kHead)) return;
    add(Role::kNeck, map_.joint(Role::kChest),
        at(Role::kChest) + kNeckAlongChestToHead * (at(Role::kHead) - at(Role::kChest)));
  }

  void clavicle(Role clavicle) {
    if (!has(clavicle) && has(Role::kChest)) {
      map_.set(clavicle, map_.joint(Role::kChest), RoleMatch::kDerived);
    }
  }

  void hand(Role hand, Role forearm, Role upper_arm) {
    if (has(hand) || !has(forearm)) return;
    if (const int child = only_child(s_, map_.joint(forearm)); child >= 0) {
      map_.set(hand, child, RoleMatch::kDerived);
    } else if (has(upper_arm)) {
      add(hand, map_.joint(forearm),
          at(forearm) + kForearmOverUpperArm * (at(forearm) - at(upper_arm)));
    }
  }

  void toe(Role toe, Role foot) {
    if (has(toe) || !has(foot)) return;
    if (const int child = only_child(s_, map_.joint(foot)); child >= 0) {
      map_.set(toe, child, RoleMatch::kDerived);
      return;
    }
    const std::optional<Vec3> hips_left = left_across_hips();
    if (!has(Role::kHead) || !has(Role::kPelvis) || !hips_left) return;
    // Up along the trunk (the foot is off the body's axis), the height from the foot to the head.
    const Vec3 up = (at(Role::kHead) - at(Role::kPelvis)).normalized();
    const float height = (at(Role::kHead) - at(foot)).dot(up) / kAnkleToHeadJoint;
    Vec3 left = *hips_left;
    left -= left.dot(up) * up;
    if (left.norm() <= 1e-6f * height) return;
    const Vec3 forward = left.normalized().cross(up);
    add(toe, map_.joint(foot), at(foot) + height * (kToeAhead * forward - kToeBelow * up));
  }

  std::vector<AddedJoint> take_added() { return std::move(added_); }

 private:
  // The body's left at the hips: right thigh to left thigh, or one thigh against the pelvis.
  std::optional<Vec3> left_across_hips() const {
    if (has(Role::kThighL) && has(Role::kThighR)) return at(Role::kThighL) - at(Role::kThighR);
    if (!has(Role::kPelvis)) return std::nullopt;
    if (has(Role::kThighL)) return at(Role::kThighL) - at(Role::kPelvis);
    if (has(Role::kThighR)) return at(Role::kPelvis) - at(Role::kThighR);
    return std::nullopt;
  }

  const SourceSkeleton& s_;
  RoleMap& map_;
  bool may_add_;
  std::vector<AddedJoint> added_;
  std::vector<Transform> added_global_;
};

}  // namespace

SkeletonGeometry::SkeletonGeometry(const SourceSkeleton& skeleton) : skeleton_(skeleton) {
  Vec3 lo = Vec3::Constant(1e30f), hi = Vec3::Constant(-1e30f);
  for (const Transform& t : skeleton.rest_global) {
    lo = lo.cwiseMin(t.translation);
    hi = hi.cwiseMax(t.translation);
  }
  near_ = skeleton.rest_global.empty() ? 0.0f : 0.01f * (hi - lo).maxCoeff();
}

bool SkeletonGeometry::descends_from(int j, int ancestor) const {
  if (ancestor < 0) return true;
  for (int a = parent(j); a >= 0; a = parent(a)) {
    if (a == ancestor) return true;
  }
  return false;
}

void pick_torso_chain(std::span<const int> path, int pelvis,
                      const std::function<bool(int)>& is_torso,
                      const std::function<bool(int)>& is_neck,
                      const std::function<bool(int, int)>& coincide, RoleMap& map) {
  std::vector<int> torso, necks;
  for (int j : path) {
    if (is_neck(j)) {
      necks.push_back(j);
    } else if (necks.empty() && is_torso(j)) {
      torso.push_back(j);  // torso joints count only below the first neck joint
    }
  }
  if (!torso.empty()) {
    auto spine = std::find_if(torso.begin(), torso.end(),
                              [&](int j) { return pelvis < 0 || !coincide(j, pelvis); });
    map.set(Role::kSpine, spine != torso.end() ? *spine : torso.front(), RoleMatch::kName);
    map.set(Role::kChest, torso.back(), RoleMatch::kName);
  }
  if (!necks.empty()) {
    const int chest = map.joint(Role::kChest);
    auto neck = std::find_if(necks.begin(), necks.end(),
                             [&](int j) { return chest < 0 || !coincide(j, chest); });
    map.set(Role::kNeck, neck != necks.end() ? *neck : necks.front(), RoleMatch::kName);
  }
}

RoleMap match_joint_words(const SourceSkeleton& skeleton) {
  WordIndex words(skeleton);
  RoleMap map;
  map.convention = "joint_names";
  const int pelvis = words.first(Part::kPelvis, 0, -1);
  words.side_unmarked_joints(pelvis, pelvis < 0 ? -1 : words.first(Part::kHead, 0, pelvis));
  match_centre(words, map);
  match_arm(words, map, 1, {Role::kClavicleL, Role::kUpperArmL, Role::kForearmL, Role::kHandL});
  match_arm(words, map, -1, {Role::kClavicleR, Role::kUpperArmR, Role::kForearmR, Role::kHandR});
  match_leg(words, map, 1, {Role::kThighL, Role::kShinL, Role::kFootL, Role::kToeL});
  match_leg(words, map, -1, {Role::kThighR, Role::kShinR, Role::kFootR, Role::kToeR});
  return map;
}

bool role_is_required(Role role) {
  switch (role) {
    case Role::kChest:
    case Role::kNeck:
    case Role::kClavicleL:
    case Role::kClavicleR:
    case Role::kHandL:
    case Role::kHandR:
    case Role::kToeL:
    case Role::kToeR:
      return false;
    default:
      return true;
  }
}

std::vector<AddedJoint> derive_missing_roles(const SourceSkeleton& skeleton, RoleMap& map,
                                             bool may_add_joints) {
  Deriver d(skeleton, map, may_add_joints);
  d.chest();
  d.neck();
  d.clavicle(Role::kClavicleL);
  d.clavicle(Role::kClavicleR);
  d.hand(Role::kHandL, Role::kForearmL, Role::kUpperArmL);
  d.hand(Role::kHandR, Role::kForearmR, Role::kUpperArmR);
  d.toe(Role::kToeL, Role::kFootL);
  d.toe(Role::kToeR, Role::kFootR);
  return d.take_added();
}

}  // namespace flinch
