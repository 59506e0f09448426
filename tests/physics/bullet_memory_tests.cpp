// SPDX-License-Identifier: MIT
// Where a Bullet world's memory lives (runtime/physics/bullet_memory.h): every block of a world
// comes from its own arena, freed blocks are reused, a long simulation does not grow the arena,
// and blocks made outside any world, or freed from another world's scope, still go home.
#include <btBulletDynamicsCommon.h>
#include <doctest/doctest.h>

#include <future>
#include <memory>
#include <thread>
#include <vector>

#include "runtime/physics/ragdoll.h"
#include "tests/support/default_character.h"

namespace flinch {
namespace {

using Character = testing::DefaultCharacter;

const Character& character() {
  static const std::unique_ptr<Character> c = testing::load_default_character();
  return *c;
}

std::vector<Transform> idle_pose(const Character& c, float t) {
  const Skeleton& skeleton = c.library.skeleton();
  Pose pose(skeleton.joint_count());
  c.library.clip(c.library.idle_index()).sample(t, pose);
  std::vector<Transform> model(static_cast<size_t>(skeleton.joint_count()));
  local_to_model(skeleton, pose, model);
  return model;
}

TEST_SUITE("bullet memory") {
  TEST_CASE(
      "a world and its ragdoll live in the world's arena, which a long response does not grow") {
    const Character& c = character();
    const float step = 1.0f / 240.0f;
    PhysicsWorld world(step);
    const size_t empty_blocks = world.arena().live_blocks();
    CHECK(empty_blocks > 0);  // the collision configuration, dispatcher, broadphase, solver...
    auto ragdoll = Ragdoll::build(world, c.library.skeleton(), c.body, RagdollDef{},
                                  idle_pose(c, step), idle_pose(c, 0.0f));
    REQUIRE(ragdoll.ok());
    CHECK(world.arena().live_blocks() > empty_blocks + 16 * 3);  // bodies, shapes, joints
    ThreatDef ball;
    ball.position = Vec3(0.0f, 1.3f, 2.0f);
    ball.velocity = Vec3(0.0f, 1.0f, -12.0f);
    REQUIRE(world.add_threat(ball).ok());
    // Four seconds, the longest response: the ball hits, bounces on the floor and rolls.
    size_t reserved_after_hit = 0;
    for (int k = 0; k < 960; ++k) {
      (*ragdoll)->track(idle_pose(c, step * static_cast<float>(k + 2)));
      world.step();
      if (k == 240) reserved_after_hit = world.arena().reserved_bytes();
    }
    CHECK(world.ledger().contact);
    CHECK((*ragdoll)->finite());
    CHECK(world.arena().reserved_bytes() == reserved_after_hit);
    MESSAGE("arena: " << world.arena().reserved_bytes() << " bytes reserved");
    CHECK(world.arena().reserved_bytes() < 400 * 1024);
    const size_t simulated_blocks = world.arena().live_blocks();
    ragdoll->reset();
    // Its 16 bodies, 32 shapes and 15 joints went back (the solver keeps its grown arrays).
    CHECK(world.arena().live_blocks() + 16 + 32 + 15 <= simulated_blocks);
  }

  TEST_CASE("freed blocks are reused, and a block freed in another scope goes back to its arena") {
    WorldArena::install_hook();
    WorldArena a, b;
    void* first = nullptr;
    {
      WorldArena::Scope in_a(a);
      first = btAlignedAlloc(200, 16);
      REQUIRE(first != nullptr);
      CHECK(reinterpret_cast<uintptr_t>(first) % 16 == 0);
      CHECK(a.live_blocks() == 1);
    }
    {
      WorldArena::Scope in_b(b);
      btAlignedFree(first);  // owned by a, whichever scope frees it
      CHECK(a.live_blocks() == 0);
      CHECK(b.live_blocks() == 0);
    }
    {
      WorldArena::Scope in_a(a);
      void* again = btAlignedAlloc(195, 16);  // the same size class: the same block
      CHECK(again == first);
      // Larger than the largest class: from the heap, still freed correctly.
      void* large = btAlignedAlloc(300 * 1024, 16);
      REQUIRE(large != nullptr);
      CHECK(a.live_blocks() == 1);
      btAlignedFree(large);
      btAlignedFree(again);
    }
    CHECK(a.live_blocks() == 0);
  }

  TEST_CASE("Bullet objects made outside any world's scope work as before") {
    WorldArena::install_hook();
    auto shape = std::make_unique<btSphereShape>(0.2f);  // through the hook, to the heap
    btRigidBody::btRigidBodyConstructionInfo info(1.0f, nullptr, shape.get());
    auto body = std::make_unique<btRigidBody>(info);
    PhysicsWorld world(1.0f / 240.0f);
    world.bullet().addRigidBody(body.get());
    for (int k = 0; k < 60; ++k) world.step();
    CHECK(body->getWorldTransform().getOrigin().y() < -0.25f);  // it fell for 0.25 s
    world.bullet().removeRigidBody(body.get());
    body.reset();
    shape.reset();
  }

  TEST_CASE("the current arena is the calling thread's own") {
    // Thread one holds a scope on `a` while thread two allocates in a scope on `b`.
    WorldArena::install_hook();
    WorldArena a, b;
    std::promise<void> a_entered, b_done;
    size_t a_blocks_seen_by_b = 99, b_blocks = 0, a_blocks = 0;
    std::thread one([&] {
      WorldArena::Scope in_a(a);
      a_entered.set_value();
      b_done.get_future().wait();
      void* block = btAlignedAlloc(64, 16);
      a_blocks = a.live_blocks();
      btAlignedFree(block);
    });
    a_entered.get_future().wait();
    {
      WorldArena::Scope in_b(b);
      void* block = btAlignedAlloc(64, 16);
      b_blocks = b.live_blocks();
      a_blocks_seen_by_b = a.live_blocks();
      btAlignedFree(block);
    }
    b_done.set_value();
    one.join();
    CHECK(b_blocks == 1);
    CHECK(a_blocks_seen_by_b == 0);
    CHECK(a_blocks == 1);
    CHECK(a.live_blocks() == 0);
    CHECK(b.live_blocks() == 0);
  }

  TEST_CASE("worlds on two threads each use their own arena") {
    struct Outcome {
      float height = 0.0f;
      size_t blocks = 0;  // what the world's arena holds at the end
    };
    auto simulate = [](Outcome* out) {
      PhysicsWorld world(1.0f / 240.0f);
      ThreatDef ball;
      ball.position = Vec3(0.0f, 2.0f, 0.0f);
      ball.velocity = Vec3(1.0f, 0.0f, 0.0f);
      (void)world.add_threat(ball);
      for (int k = 0; k < 480; ++k) world.step();
      *out = {world.threat_position(0).y(), world.arena().live_blocks()};
    };
    Outcome a, b, alone;
    std::thread ta(simulate, &a), tb(simulate, &b);
    ta.join();
    tb.join();
    simulate(&alone);
    CHECK(alone.blocks > 0);
    // Had one thread's blocks gone to the other's arena, the counts would differ.
    CHECK(a.blocks == alone.blocks);
    CHECK(b.blocks == alone.blocks);
    CHECK(a.height == alone.height);
    CHECK(b.height == alone.height);
  }
}

}  // namespace
}  // namespace flinch
