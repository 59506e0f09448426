// SPDX-License-Identifier: MIT
// What a character needs, from the committed assets: the default library, its body model, the
// default classifier (assets/default.fcls) and the what-if context of the library with the
// classifier's response model (as the C ABI builds it). For tests and benchmarks of
// the controller. Aborts with the reader's message when an asset is missing or unreadable.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "runtime/control/scene.h"
#include "runtime/core/random.h"
#include "runtime/io/classifier_archive.h"
#include "tests/support/default_library.h"

namespace flinch::testing {

struct DefaultCharacter {
  Library library;
  BodyModel body;
  WhatIfContext what_if;
  Classifier classifier;

  CharacterAssets assets() const { return {&library, &body, &classifier, &what_if}; }
};

/// The body a test character stands on: the one its classifier was baked on (the pushable body
/// since issue 19), or the body held in place the classifiers before it were labelled on, to
/// measure the one beside the other.
enum class TestBody { kAsBaked, kHeld };

inline std::unique_ptr<DefaultCharacter> load_default_character(
    TestBody body_choice = TestBody::kAsBaked) {
  Library library = load_default_library();
  auto body = BodyModel::build(library.skeleton());
  auto archive = load_classifier(read_source_file("assets/default.fcls"));
  if (!body.ok() || !archive.ok()) {
    std::fprintf(stderr, "default character: %s\n",
                 (!body.ok() ? body.error() : archive.error()).message.c_str());
    std::abort();
  }
  ResponseModel model = archive->response_model;
  if (body_choice == TestBody::kHeld) model.ragdoll.pushable = false;
  auto classifier = Classifier::build(std::move(archive->def));
  if (!classifier.ok()) std::abort();
  auto* c = new DefaultCharacter{std::move(library), std::move(body).value(), WhatIfContext{},
                                 std::move(classifier).value()};
  auto what_if = make_what_if_context(c->library, c->body, model);
  if (!what_if.ok()) std::abort();
  c->what_if = std::move(what_if).value();
  return std::unique_ptr<DefaultCharacter>(c);
}

/// The default character, loaded once per test process and shared by the tests that only read it.
inline const DefaultCharacter& shared_default_character() {
  static const std::unique_ptr<DefaultCharacter> c = load_default_character();
  return *c;
}

/// A ball thrown from `distance` metres away at azimuth `azimuth_deg` (0 = in front, +Z; 90 = the
/// character's left, +X) from 1.5 m high, aimed with gravity to pass `height` metres above the
/// ground at the character's position + `side_offset` (sideways), arriving after `flight` s.
inline ThreatDef throw_at(const Vec3& character, float azimuth_deg, float distance, float height,
                          float flight, float side_offset = 0.0f) {
  const float a = azimuth_deg * 3.14159265f / 180.0f;
  const Vec3 dir(std::sin(a), 0.0f, std::cos(a));
  const Vec3 side(dir.z(), 0.0f, -dir.x());
  const Vec3 target = character + Vec3(0.0f, height, 0.0f) + side_offset * side;
  const Vec3 from = character + Vec3(0.0f, 1.5f, 0.0f) + distance * dir;
  ThreatDef ball;
  ball.position = from;
  ball.velocity = (target - from) / flight + Vec3(0.0f, 0.5f * 9.81f * flight, 0.0f);
  return ball;
}

/// A throw at a character at the origin for parity tests, seeded: from 4 to 8 m at any azimuth,
/// 0.2 to 1.8 m high, arriving in 0.5 to 1 s, up to 25 cm to either side.
inline ThreatDef seeded_throw(uint64_t seed) {
  SplitMix64 rng = SplitMix64::for_item(seed, 0);
  const float azimuth = rng.uniform(0.0f, 360.0f);
  const float distance = rng.uniform(4.0f, 8.0f);
  const float height = rng.uniform(0.2f, 1.8f);
  const float flight = rng.uniform(0.5f, 1.0f);
  const float side = rng.uniform(-0.25f, 0.25f);
  return throw_at(Vec3::Zero(), azimuth, distance, height, flight, side);
}

}  // namespace flinch::testing
