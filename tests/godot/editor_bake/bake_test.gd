# SPDX-License-Identifier: MIT
# The editor's bake action, headless: the entry point the "Bake Flinch classifier" button calls
# (addons/flinch/bake.gd), on CesiumMan in a FlinchWorld, with a quick bake (40 throws).
#   1. tools that are not there: a Godot error names where it looked; nothing is written.
#   2. a model flinch-bake cannot read: the error names the tool and the model, no .flib or
#      .fcls is written, and the world keeps the library and classifier it had.
#   The model is found through a scene inherited from it, and an idle of its own is reported.
#   A skeleton Flinch cannot map: the error names the model and the roles it lacks.
#   Library sources flinch-author cannot read: the error names the tool and the folder.
#   3. the bake itself (its library built by flinch-author from Flinch's sources), on a thread, polled every frame as the editor does: cancelled after a
#      few throws it fails saying so, started again it resumes them; its progress rises to the
#      count, the .flib and .fcls are written in res://flinch/ for CesiumMan's own
#      skeleton, the world is pointed at them, loads them (is_ready) and the character
#      anticipates balls thrown at its head and chest.
# Prints "FLINCH_GODOT_TEST PASS editor_bake" and exits 0, or names what failed and exits 1.
extends SceneTree

const Bake = preload("res://addons/flinch/bake.gd")
const Scene = preload("res://flinch_scene.gd")
const FRAMES_PER_THROW = 150
const THROWS = 3

var world
var character
var skeleton
var bake
var failures = []
var events = []
var frame = 0
var progress_seen = []
var first_throw = -1
var cancelled = false
var restarted = false
var timed_out = false
var library_sources = ""  # Flinch's library sources (assets/library): flinch-author builds it

func check(condition, what):
	if not condition:
		failures.append(what)

func record(a, b, name):
	events.append([name, a, b, frame])

func count(name):
	return Scene.count_events(events, name)

func exists(path):
	return File.new().file_exists(path)

func _init():
	var args = OS.get_cmdline_args()
	for i in range(args.size()):
		if args[i] == "--library-sources" and i + 1 < args.size():
			library_sources = args[i + 1]
	# Out of the tree until the bake is done, so that the world loads what the bake made.
	var scene = Scene.cesium_man("res://addons/flinch/default.flib", "res://flinch/none_yet.fcls")
	world = scene.world
	skeleton = scene.skeleton
	character = scene.character
	character.follow_animation = false
	for s in ["threat_recognised", "anticipation_started"]:
		character.connect(s, self, "record", [s])

	# 1. No tools where it is told to look.
	var missing = Bake.new()
	missing.for_character(character)
	missing.tools_dir = "/nonexistent/flinch-tools"
	check(not missing.start(), "a bake without its tools does not start")
	check(missing.error.find("flinch-bake not found") >= 0 and
			missing.error.find("/nonexistent/flinch-tools") >= 0,
			"the error names the missing tool and where it looked: " + missing.error)

	# 2. A model the tools cannot read (a glTF that is not one).
	var d = Directory.new()
	d.make_dir_recursive("res://.test")
	var f = File.new()
	f.open("res://.test/broken.glb", File.WRITE)
	f.store_string("not a glTF")
	f.close()
	var broken = Bake.new()
	broken.model_path = "res://.test/broken.glb"
	broken.quick = true
	check(broken.run() == false, "a bake of a broken model fails")
	check(broken.error.find("flinch-bake failed") >= 0 and broken.error.find("broken.glb") >= 0,
			"the error names the tool and the model: " + broken.error)
	check(not broken.apply(world), "a failed bake applies nothing")
	check(not exists("res://flinch/broken.flib") and not exists("res://flinch/broken.fcls"),
			"a failed bake writes no library or classifier")
	check(world.library == "res://addons/flinch/default.flib" and
			world.classifier == "res://flinch/none_yet.fcls",
			"after a failed bake the world keeps its library and classifier")

	# A skeleton Flinch cannot map (two bones, no humanoid roles).
	f.open("res://.test/tentacle.bvh", File.WRITE)
	f.store_string("HIERARCHY\nROOT Base\n{\n  OFFSET 0 0 0\n" +
			"  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n" +
			"  JOINT Tip\n  {\n    OFFSET 0 1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n" +
			"    End Site\n    {\n      OFFSET 0 1 0\n    }\n  }\n}\n" +
			"MOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0 0 0 0 0 0 0 0\n")
	f.close()
	var unmappable = Bake.new()
	unmappable.model_path = "res://.test/tentacle.bvh"
	unmappable.quick = true
	check(unmappable.run() == false, "a bake of a skeleton Flinch cannot map fails")
	check(unmappable.error.find("tentacle.bvh") >= 0 and unmappable.error.find("lacks") >= 0,
			"the error names the model and the roles it lacks: " + unmappable.error)
	check(not exists("res://flinch/tentacle.fcls"), "and writes no classifier")

	# Library sources flinch-author cannot read.
	var bad_sources = Bake.new()
	bad_sources.for_character(character)
	bad_sources.library_sources = "/nonexistent/library"
	check(bad_sources.run() == false, "a bake from unreadable library sources fails")
	check(bad_sources.error.find("flinch-author failed") >= 0 and
			bad_sources.error.find("/nonexistent/library") >= 0,
			"the error names flinch-author and the sources: " + bad_sources.error)
	check(not exists("res://flinch/CesiumMan.flib"), "and writes no library")

	# The model is found from a scene inherited from it too, and its own idle is reported.
	f.open("res://.test/inherited.tscn", File.WRITE)
	f.store_string("[gd_scene load_steps=2 format=2]\n\n" +
			"[ext_resource path=\"res://CesiumMan.glb\" type=\"PackedScene\" id=1]\n\n" +
			"[node name=\"Inherited\" instance=ExtResource( 1 )]\n")
	f.close()
	var inherited = load("res://.test/inherited.tscn").instance()
	var other = Node.new()
	inherited.find_node("Skeleton", true, false).add_child(other)
	var player = inherited.find_node("AnimationPlayer", true, false)
	player.rename_animation(player.get_animation_list()[0], "Idle")
	var from_inherited = Bake.new()
	from_inherited.for_character(other)
	check(from_inherited.model_path == "res://CesiumMan.glb",
			"the model is found through an inherited scene: " + from_inherited.model_path)
	check(from_inherited.idle_animation == "Idle", "the model's own idle is found")
	inherited.free()

	# 3. The bake of CesiumMan's classifier, on its thread: cancelled once it has baked a few
	# throws (as the dialog's Cancel button does), then started again.
	check(Bake.world_of(character) == world, "the character's world is found")
	start_bake()

func start_bake():
	bake = Bake.new()
	bake.for_character(character)
	bake.quick = true
	bake.threads = 2
	bake.library_sources = library_sources
	check(bake.model_path == "res://CesiumMan.glb", "the model is found from the character: " +
			bake.model_path)
	if not bake.start():
		check(false, "the bake started: " + bake.error)
		bake = null

func _idle(_delta):
	frame += 1
	if bake != null:
		var running = bake.poll()
		if progress_seen.empty() or progress_seen[-1] != bake.done:
			progress_seen.append(bake.done)
		if running and not cancelled and bake.done >= 5:
			cancelled = true
			bake.cancel()
		elif not running and cancelled and not restarted:
			check(not bake.succeeded and bake.error.find("cancelled") >= 0,
					"a cancelled bake fails and says so: " + bake.error)
			check(not exists("res://flinch/CesiumMan.fcls"), "a cancelled bake writes no classifier")
			restarted = true
			progress_seen = []
			start_bake()
		elif not running:
			bake_ended()
		elif OS.get_ticks_msec() > 120000 and not timed_out:
			check(false, "the quick bake took more than 2 minutes")
			timed_out = true
			bake.cancel()
		return
	if first_throw < 0:
		finish()
		return
	if frame == first_throw - 10:
		check(world.is_ready(), "the world loaded the baked library and classifier")
		check(character.state() == 0, "the character was created and is idle")
	var t = frame - first_throw
	if t >= 0 and t % FRAMES_PER_THROW == 0 and t / FRAMES_PER_THROW < THROWS:
		throw(t / FRAMES_PER_THROW)
	if frame == first_throw + THROWS * FRAMES_PER_THROW:
		finish()

func bake_ended():
	print("Flinch bake: progress seen ", progress_seen, ", stage ", bake.stage)
	check(bake.succeeded, "the bake succeeded: " + bake.error)
	if not bake.succeeded:
		bake = null
		return
	check(progress_seen.size() >= 3 and progress_seen[-1] == Bake.QUICK_COUNT and
			bake.total == Bake.QUICK_COUNT, "the progress rose to the bake's count")
	check(bake.library_path == "res://flinch/CesiumMan.flib" and
			bake.classifier_path == "res://flinch/CesiumMan.fcls", "the results are named for the model")
	check(exists(bake.library_path) and exists(bake.classifier_path), "the .flib and .fcls exist")
	var log_text = File.new()
	log_text.open(bake.log_path, File.READ)
	var text = log_text.get_as_text()
	check(text.find("size_scale 0.754") >= 0,
			"the classifier was baked for CesiumMan's skeleton (its size_scale is in the log)")
	check(library_sources != "" and text.find("flinch-author: wrote") >= 0,
			"flinch-author built the library from its sources")
	if bake.idle_animation != "":
		print("Flinch bake: the model's own idle animation '", bake.idle_animation, "' is the library's")
		check(text.find("wrote") >= 0 and text.find("own_idle.flib: 1 clips") >= 0,
				"flinch-import read the model's own idle")
		check(text.find("--idle-from") >= 0, "flinch-author put it in the library")
	var resumed = RegEx.new()
	resumed.compile("\\(([0-9]+) resumed from the journal\\)")
	var m = resumed.search(text)
	check(m != null and int(m.get_string(1)) >= 5,
			"the bake started again resumed the cancelled one's throws from its journal")
	log_text.close()
	check(bake.apply(world), "the bake applies to the world")
	check(world.library == bake.library_path and world.classifier == bake.classifier_path,
			"the world names the baked files")
	bake = null
	get_root().add_child(world)
	first_throw = frame + 30

func throw(k):
	check(Scene.throw(world, skeleton, k) >= 0, "throw %d was thrown" % k)

func finish():
	if first_throw >= 0:
		print("events: ", events)
		check(count("threat_recognised") >= THROWS, "every throw was recognised")
		check(count("anticipation_started") >= 1, "the character anticipated with the baked classifier")
	if failures.empty():
		print("FLINCH_GODOT_TEST PASS editor_bake")
	else:
		print("FLINCH_GODOT_TEST FAIL editor_bake: ", failures)
		OS.exit_code = 1
	quit()
