# SPDX-License-Identifier: MIT
# What the Godot tests share (the run scripts copy it into each test project as
# res://flinch_scene.gd): CesiumMan in a FlinchWorld with a FlinchCharacter on its Skeleton, and
# the throws at it.
extends Reference

# The scene as a user builds it: the world above the model, the character on its Skeleton.
# {"world", "man", "skeleton", "character"}; not in the tree yet.
static func cesium_man(library, classifier):
	var world = Node.new()
	world.set_script(load("res://addons/flinch/FlinchWorld.gdns"))
	world.library = library
	world.classifier = classifier
	var man = load("res://CesiumMan.glb").instance()
	world.add_child(man)
	var skeleton = man.find_node("Skeleton", true, false)
	var character = Node.new()
	character.set_script(load("res://addons/flinch/FlinchCharacter.gdns"))
	skeleton.add_child(character)
	return {"world": world, "man": man, "skeleton": skeleton, "character": character}

static func bone_origin(skeleton, b):
	return skeleton.global_transform.xform(skeleton.get_bone_global_pose(b).origin)

# Throw k: at the head, then the chest, from the front, the right and the left, 5 m away at
# 9 m/s, aimed against gravity: [where it starts, its velocity].
static func throw_aim(skeleton, k):
	var head = bone_origin(skeleton, skeleton.find_bone("skeleton_neck_joint_2"))
	var chest = bone_origin(skeleton, skeleton.find_bone("torso_joint_3"))
	var target = head if k % 2 == 0 else chest
	var from_dir = [Vector3(0, 0, 1), Vector3(1, 0, 0), Vector3(-1, 0, 0)][k % 3]
	var flight = 5.0 / 9.0
	var velocity = -from_dir * 9.0 + Vector3(0, 0.5 * 9.81 * flight, 0)
	return [target + from_dir * 5.0, velocity]

# Throw k as a ball Flinch flies: its index, or -1 when it was not thrown.
static func throw(world, skeleton, k):
	var aim = throw_aim(skeleton, k)
	return world.throw_ball(aim[0], aim[1])

# How many of the recorded events ([name, ...] each) are named `name`.
static func count_events(events, name):
	var n = 0
	for e in events:
		if e[0] == name:
			n += 1
	return n
