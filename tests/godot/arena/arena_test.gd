# SPDX-License-Identifier: MIT
# The Godot plugin, headless: CesiumMan (glTF, skinned) stands in a FlinchWorld with a
# FlinchCharacter on its Skeleton. Balls are thrown at its head and chest from around it; the
# test asserts that the signals came and that the skeleton's bones moved away from the idle and
# came back. The world has the hit reactions (res://flinch/reactions.flib): a hit is followed by
# the `reacted` signal naming the reaction's clip. Scenarios (the first user argument, after "--"):
#   anticipate  Flinch plays its idle (follow_animation off) and the character anticipates.
#   animation   the character follows its AnimationPlayer's walk in place, and anticipates.
#   own_idle    the character follows an idle of its own (res://CesiumManIdle.glb: CesiumMan with
#               Flinch's idle as its animation "idle", as the arena sample plays it), anticipates,
#               and comes back to the animation's own pose.
#   rigid_body  the balls are RigidBodies that Godot's physics flies (FlinchWorld.track_body),
#               bouncing off colliders on the bones (hitboxes.gd): the character anticipates
#               them, and their contacts reach Flinch as hits. A ball freed in flight is
#               forgotten.
#   bad_input   a missing library, missing hit reactions, a reactions file that is no clip
#               library, a Skeleton Flinch cannot map, and (when the test project has
#               res://flinch/other.flib, a library the classifier was not baked on) a classifier
#               that does not fit its library: clear errors, no crash, and CesiumMan under the
#               unfit world keeps playing its own walk.
# Prints "FLINCH_GODOT_TEST PASS <scenario>" and exits 0, or names what failed and exits 1.
extends SceneTree

const Scene = preload("res://flinch_scene.gd")

const FRAMES_PER_THROW = 240
const THROWS = 3

var scenario = "anticipate"
var world
var character
var skeleton
var player
var events = []
var frame = 0
var idle_pose = []
# Flinch's idle over one whole cycle (every IDLE_SAMPLE_EVERY frames from frame 20), for a
# character that plays it: after a response the idle goes on at another phase than the clock's,
# so the end of a throw is compared with the nearest phase of it, not with frame 20's pose.
var idle_cycle = []
const IDLE_SECONDS = 8.0
const IDLE_SAMPLE_EVERY = 4
var farthest = 0.0
var back_within = 1e9
var failures = []
var man
var first_throw = 30
# The animation scenario: the walk in place is moved along at its own speed, as a game moves a
# character whose walk has no root motion (standing still, its stance foot would slide back).
var walk_velocity = Vector3()
var stance_samples = 0
var last_feet = []
var balls = []
var unfit_character
var hand_at_5
var freed_in_flight

func record(a, b, name):
	events.append([name, a, b, frame])

func record_hit(segment, name):
	events.append([name, segment, null, frame])

func record_recovered(name):
	events.append([name, null, null, frame])

func check(condition, what):
	if not condition:
		failures.append(what)

func bone_origin(b):
	return skeleton.global_transform.xform(skeleton.get_bone_global_pose(b).origin)

# A point of the world in the character's own frame: its root node, which the plugin moves where
# Flinch's motion takes it (a reaction may end a step away from where the character stood).
func in_character(point):
	return man.global_transform.affine_inverse().xform(point)

func make_world(library, classifier, reactions = ""):
	var w = Node.new()
	w.set_script(load("res://addons/flinch/FlinchWorld.gdns"))
	w.library = library
	w.classifier = classifier
	w.reactions = reactions
	get_root().add_child(w)
	return w

func make_character(parent_skeleton, follow):
	var c = Node.new()
	c.set_script(load("res://addons/flinch/FlinchCharacter.gdns"))
	c.follow_animation = follow
	parent_skeleton.add_child(c)
	c.connect("threat_recognised", self, "record", ["threat_recognised"])
	c.connect("anticipation_started", self, "record", ["anticipation_started"])
	c.connect("contact", self, "record", ["contact"])
	c.connect("host_hit", self, "record_hit", ["host_hit"])
	c.connect("reacted", self, "record", ["reacted"])
	c.connect("recovered", self, "record_recovered", ["recovered"])
	return c

func _init():
	var args = OS.get_cmdline_args()
	for i in range(args.size()):
		if args[i] == "--scenario" and i + 1 < args.size():
			scenario = args[i + 1]
	if scenario == "bad_input":
		bad_input()
		return
	world = make_world("res://flinch/default.flib", "res://flinch/default.fcls",
			"res://flinch/reactions.flib")
	man = load("res://CesiumManIdle.glb" if scenario == "own_idle" else "res://CesiumMan.glb").instance()
	world.add_child(man)
	skeleton = man.find_node("Skeleton", true, false)
	player = man.find_node("AnimationPlayer", true, false)
	if scenario == "own_idle":
		check(player.has_animation("idle"), "the model has its own idle")
		player.get_animation("idle").loop = true
		player.playback_process_mode = AnimationPlayer.ANIMATION_PROCESS_PHYSICS
		player.play("idle")
	if not follows_animation() and scenario != "bad_input":
		first_throw = 20 + int(IDLE_SECONDS * 60.0) + 10  # after one whole idle cycle
	if scenario == "animation":
		first_throw = 160
		var names = player.get_animation_list()
		player.get_animation(names[0]).loop = true
		player.playback_process_mode = AnimationPlayer.ANIMATION_PROCESS_PHYSICS
		player.play(names[0])
	character = make_character(skeleton, follows_animation())
	if scenario == "rigid_body":
		add_floor()
		preload("res://addons/flinch/hitboxes.gd").add_to(skeleton)

func follows_animation():
	return scenario == "animation" or scenario == "own_idle"

func add_floor():
	var floor_body = StaticBody.new()
	var shape = CollisionShape.new()
	shape.shape = PlaneShape.new()
	floor_body.add_child(shape)
	get_root().add_child(floor_body)

# A ball of Godot's physics that the world tracks.
func rigid_ball(at, velocity):
	var ball = RigidBody.new()
	ball.mass = 0.45
	var shape = CollisionShape.new()
	shape.shape = SphereShape.new()
	shape.shape.radius = 0.11
	ball.add_child(shape)
	ball.translation = at
	ball.linear_velocity = velocity
	get_root().add_child(ball)
	check(world.track_body(ball), "the world tracks the ball")
	return ball

# The error paths: each must print a Godot error and leave the scene running.
func bad_input():
	var w = make_world("res://flinch/missing.flib", "res://flinch/default.fcls")
	check(not w.is_ready(), "a world with a missing library is not ready")
	check(w.reactions == "", "a world has no hit reactions by default")
	var no_reactions = make_world("res://flinch/default.flib", "res://flinch/default.fcls",
			"res://flinch/missing_reactions.flib")
	check(not no_reactions.is_ready(), "a world with missing hit reactions is not ready")
	var not_a_library = make_world("res://flinch/default.flib", "res://flinch/default.fcls",
			"res://flinch/default.fcls")
	check(not not_a_library.is_ready(), "a world whose reactions file is no library is not ready")
	var checked = make_world("res://flinch/default.flib", "res://flinch/default.fcls")
	check(checked.verify_budget_us == 1000.0, "a world checks choices in 1000 us a step by default")
	checked.verify_budget_us = -5.0
	check(not checked.is_ready(), "a world with a negative verification budget is not ready")
	var unchecked = make_world("res://flinch/default.flib", "res://flinch/default.fcls")
	unchecked.verify_budget_us = 0.0
	check(unchecked.is_ready(), "a world with verification off is ready")
	var w2 = make_world("res://flinch/default.flib", "res://flinch/default.fcls")
	var skel = Skeleton.new()
	skel.add_bone("root")
	skel.add_bone("tip")
	skel.set_bone_parent(1, 0)
	skel.set_bone_rest(1, Transform(Basis(), Vector3(0, 1, 0)))
	var holder = Spatial.new()
	holder.add_child(skel)
	w2.add_child(holder)
	character = make_character(skel, false)
	skeleton = skel
	if File.new().file_exists("res://flinch/other.flib"):
		unfit_world()

# A classifier baked on another library: the world says so and is not made; the character's
# own animation plays on untouched.
func unfit_world():
	var w3 = make_world("res://flinch/other.flib", "res://flinch/default.fcls")
	check(not w3.is_ready(), "a world whose classifier does not fit its library is not ready")
	man = load("res://CesiumMan.glb").instance()
	w3.add_child(man)
	player = man.find_node("AnimationPlayer", true, false)
	var names = player.get_animation_list()
	player.get_animation(names[0]).loop = true
	player.play(names[0])
	var man_skeleton = man.find_node("Skeleton", true, false)
	unfit_character = make_character(man_skeleton, true)

func walk_hand_origin():
	var s = man.find_node("Skeleton", true, false)
	return s.get_bone_global_pose(s.find_bone("skeleton_arm_joint_l_2_")).origin

func _idle(_delta):
	frame += 1
	if scenario == "bad_input":
		if frame == 5 and unfit_character != null:
			hand_at_5 = walk_hand_origin()
		if frame == 20:
			check(character.state() == -1, "a character on an unmappable skeleton is not created")
			if unfit_character != null:
				check(unfit_character.state() == -1, "a character of the unfit world is not created")
				var moved = walk_hand_origin().distance_to(hand_at_5)
				print("the walk moved the hand by ", moved, " m under the unfit world")
				check(moved > 0.02, "the character under the unfit world plays its own walk")
			finish()
		return
	if frame == 20:
		check(world.is_ready(), "the world loaded its library and classifier")
		check(character.state() == 0, "the character was created and is idle")
		check(not character.get_up(), "get_up() on a standing character does nothing")
		check(character.has_signal("knocked_down"), "the character has the knocked_down signal")
		check(character.has_signal("reacted"), "the character has the reacted signal")
		check(world.reactions == "res://flinch/reactions.flib", "the world keeps its reactions path")
		for b in range(skeleton.get_bone_count()):
			idle_pose.append(in_character(bone_origin(b)))
	if not follows_animation() and frame >= 20 and frame < 20 + int(IDLE_SECONDS * 60.0) \
			and (frame - 20) % IDLE_SAMPLE_EVERY == 0:
		var pose = []
		for b in range(skeleton.get_bone_count()):
			pose.append(in_character(bone_origin(b)))
		idle_cycle.append(pose)
	if scenario == "animation":
		walk_along()
	var t = frame - first_throw
	if t >= 0 and t % FRAMES_PER_THROW == 0 and t / FRAMES_PER_THROW < THROWS:
		throw(t / FRAMES_PER_THROW)
	if frame > first_throw and idle_pose.size() > 0:
		measure()
	if scenario == "rigid_body":
		free_one_in_flight()
	if frame == first_throw + THROWS * FRAMES_PER_THROW:
		finish()

# Frames 20 to 140 measure how fast the stance foot slides back in the character's own frame
# (the lower foot); from then on the character is moved forward at that speed while it is idle
# (while Flinch acts, the plugin moves it).
func walk_along():
	var feet = []
	var to_root = man.global_transform.affine_inverse()
	for name in ["leg_joint_l_3", "leg_joint_r_3"]:
		feet.append(to_root.xform(bone_origin(skeleton.find_bone(name))))
	if frame > 20 and frame <= 140 and last_feet.size() == 2:
		var stance = 0 if feet[0].y < feet[1].y else 1
		var slide = feet[stance] - last_feet[stance]
		walk_velocity -= Vector3(slide.x, 0, slide.z) * 60.0
		stance_samples += 1
	if frame == 140:
		walk_velocity /= max(stance_samples, 1)
		print("the walk in place moves at ", walk_velocity.length(), " m/s")
	last_feet = feet
	if frame > 140 and character.state() == 0:
		man.global_translate(man.global_transform.basis.xform(walk_velocity) / 60.0)

func throw(k):
	if scenario == "rigid_body":
		var aim = Scene.throw_aim(skeleton, k)
		balls.append(rigid_ball(aim[0], aim[1]))
		return
	check(Scene.throw(world, skeleton, k) >= 0, "throw %d was thrown" % k)

# In the rigid_body scenario, one more ball, freed in flight before it arrives: the world must
# forget it (no crash, no anticipation left hanging); and untrack_body forgets a live one.
func free_one_in_flight():
	var end = first_throw + THROWS * FRAMES_PER_THROW
	if frame == end - 40:
		freed_in_flight = rigid_ball(Vector3(0, 1.5, 6), Vector3(0, 2.7, -9))
	if frame == end - 35:
		freed_in_flight.queue_free()
	if frame == end - 30:
		var live = rigid_ball(Vector3(6, 1.5, 0), Vector3(-9, 2.7, 0))
		check(world.untrack_body(live), "untrack_body forgets a tracked ball")
		check(not world.untrack_body(live), "untrack_body says when a ball is not tracked")
		live.queue_free()

# The skeleton's own pose of bone b, as its animation sets it (without Flinch's overrides).
func animated_origin(b, cache):
	if cache.has(b):
		return cache[b]
	var local = skeleton.get_bone_rest(b) * skeleton.get_bone_pose(b)
	var parent = skeleton.get_bone_parent(b)
	var g = local if parent < 0 else animated_transform(parent, cache) * local
	cache[b] = g
	return g

func animated_transform(b, cache):
	return animated_origin(b, cache)

# How far the bones are, in the character's own frame, from what it shows without Flinch (its
# idle, or its own animation this frame): the most over the run, and the most at the end of
# each throw's time. Where a push made the body step, it stands where and as its feet took it:
# the pose is compared with the pelvis moved over the floor, and turned about it, by as much.
func measure():
	var references = []
	if follows_animation():
		var cache = {}
		for b in range(skeleton.get_bone_count()):
			references.append(in_character(skeleton.global_transform.xform(animated_origin(b, cache).origin)))
	else:
		references = idle_pose
	var now = []
	for b in range(skeleton.get_bone_count()):
		now.append(in_character(bone_origin(b)))
	var most = farthest_bone(now, references)
	farthest = max(farthest, most)
	var t = frame - first_throw
	if t % FRAMES_PER_THROW == FRAMES_PER_THROW - 1:
		# A character on Flinch's idle is back when it stands as the idle does at some phase.
		if not follows_animation():
			for pose in idle_cycle:
				most = min(most, farthest_bone(now, pose))
		back_within = most if back_within >= 1e9 else max(back_within, most)

# The largest distance of a bone of `now` from `references`, the pose compared with the pelvis
# moved over the floor, and turned about it, by as much as the hips' line turned.
func farthest_bone(now, references):
	var pelvis = skeleton.find_bone("skeleton_torso_joint_1")
	var hips = [skeleton.find_bone("leg_joint_l_1"), skeleton.find_bone("leg_joint_r_1")]
	# Godot's bone names are case-sensitive; a name not found (-1) would index the last bone.
	check(pelvis >= 0 and hips[0] >= 0 and hips[1] >= 0, "the pelvis and hip bones are found")
	var across_now = now[hips[1]] - now[hips[0]]
	var across_then = references[hips[1]] - references[hips[0]]
	var turn = atan2(across_now.x, across_now.z) - atan2(across_then.x, across_then.z)
	var pelvis_floor = Vector3(now[pelvis].x, 0.0, now[pelvis].z)
	var reference_floor = Vector3(references[pelvis].x, 0.0, references[pelvis].z)
	var most = 0.0
	for b in range(skeleton.get_bone_count()):
		var standing = (now[b] - pelvis_floor).rotated(Vector3.UP, -turn) + reference_floor
		most = max(most, standing.distance_to(references[b]))
	return most

func count(name):
	return Scene.count_events(events, name)

func finish():
	if scenario != "bad_input":
		var timing = world.timing()
		print("frame cost over %d frames: median %.1f us in FlinchWorld._physics_process, %.1f us of it in flinch_* calls" % [timing[0], timing[1], timing[2]])
		print("events: ", events)
		check(count("threat_recognised") >= THROWS, "every throw was recognised")
		check(count("anticipation_started") >= 1, "the character anticipated")
		check(count("recovered") >= 1, "the character recovered")
		if scenario == "rigid_body":
			check(count("host_hit") >= 1, "a ball's contact with the colliders reached Flinch")
			check(count("contact") >= 1, "the response to it reported its damage")
			check(count("reacted") >= 1, "the character reacted to a hit")
		for e in events:
			if e[0] == "reacted":
				check(e[1] != "" and e[2] != "", "a reaction names its clip and segment: %s" % [e])
		print("bones moved up to ", farthest, " m from the character's own motion; back within ",
				back_within, " m at the end of each throw")
		check(farthest > 0.15, "the bones moved away from the character's own motion")
		check(back_within < 0.01, "the bones came back to the character's own motion (within 1 cm, at its nearest idle phase)")
	if failures.empty():
		print("FLINCH_GODOT_TEST PASS ", scenario)
	else:
		print("FLINCH_GODOT_TEST FAIL ", scenario, ": ", failures)
		OS.exit_code = 1
	quit()
