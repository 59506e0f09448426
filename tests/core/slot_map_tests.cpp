// SPDX-License-Identifier: MIT
// SlotMap: O(1) ids that never name a later object, and held ids, whose slot waits for release()
// after the object is erased (the C ABI's threat handles rely on it).
#include <doctest/doctest.h>

#include <optional>

#include "runtime/core/slot_map.h"

namespace flinch {

TEST_SUITE("slot_map") {
  TEST_CASE("an erased object's slot is reused lowest first, under a new generation") {
    SlotMap<int> map;
    const SlotId a = *map.insert(1);
    const SlotId b = *map.insert(2);
    REQUIRE(map.erase(a));
    const SlotId c = *map.insert(3);
    CHECK(slot_index(c) == slot_index(a));
    CHECK(slot_generation(c) != slot_generation(a));
    CHECK(map.find(a) == nullptr);
    CHECK(*map.find(b) == 2);
    CHECK(*map.find(c) == 3);
  }

  TEST_CASE("a held id's slot is not reused after the erase, until it is released") {
    SlotMap<int> map;
    const SlotId held = *map.insert(1);
    REQUIRE(map.hold(held));
    CHECK(map.held(held));
    REQUIRE(map.erase(held));
    CHECK(map.find(held) == nullptr);
    CHECK(map.held(held));
    const SlotId other = *map.insert(2);
    CHECK(slot_index(other) != slot_index(held));
    REQUIRE(map.release(held));
    CHECK_FALSE(map.held(held));
    CHECK_FALSE(map.release(held));
    const SlotId reuse = *map.insert(3);
    CHECK(slot_index(reuse) == slot_index(held));
    CHECK(slot_generation(reuse) != slot_generation(held));
    CHECK_FALSE(map.held(reuse));
  }

  TEST_CASE("releasing a live object's hold leaves it live, and its erase frees the slot") {
    SlotMap<int> map;
    const SlotId id = *map.insert(1);
    REQUIRE(map.hold(id));
    REQUIRE(map.release(id));
    CHECK(*map.find(id) == 1);
    REQUIRE(map.erase(id));
    CHECK(slot_index(*map.insert(2)) == slot_index(id));
  }

  TEST_CASE("only a live object's id can be held") {
    SlotMap<int> map;
    CHECK_FALSE(map.hold(0));
    const SlotId id = *map.insert(1);
    REQUIRE(map.erase(id));
    CHECK_FALSE(map.hold(id));
    CHECK_FALSE(map.held(id));
  }
}

}  // namespace flinch
