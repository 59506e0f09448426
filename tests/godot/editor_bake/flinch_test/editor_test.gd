# SPDX-License-Identifier: MIT
# The bake action in the editor itself (the editor never exits: run_editor_bake.sh waits for
# res://.test/editor_result.txt and stops it). Scripts do not run in the editor, so the nodes
# here are what a user's scene is there: NativeScript placeholders holding properties. It finds
# the Flinch editor plugin the editor enabled, presses its action for a FlinchCharacter (a quick bake),
# and checks that the inspector offers the action for the character only, the progress dialog
# shows, the editor keeps running while it bakes, its progress bar fills, the world's library and classifier are the baked files afterwards, and that one undo
# gives the previous ones back.
tool
extends EditorPlugin

var flinch
var world
var character
var failures = []
var started_ms = 0
var frames_while_baking = 0

func check(condition, what):
	if not condition:
		failures.append(what)

func _enter_tree():
	set_process(false)
	call_deferred("begin")

# The Flinch plugin the editor enabled (a sibling: the editor holds its plugins as children).
func begin():
	for n in get_parent().get_children():
		var s = n.get_script()
		if s != null and s.resource_path == "res://addons/flinch/flinch_editor_plugin.gd":
			flinch = n
	if flinch == null:
		failures.append("the editor has not enabled the Flinch plugin")
		finish()
		return
	var scene = load("res://flinch_scene.gd").cesium_man("res://addons/flinch/default.flib",
			"res://flinch/before.fcls")
	world = scene.world
	character = scene.character
	add_child(world)
	check(world.library == "res://addons/flinch/default.flib",
			"a FlinchWorld in the editor holds its library property")
	check(flinch.inspector.can_handle(character), "the inspector offers the bake for a FlinchCharacter")
	check(not flinch.inspector.can_handle(world), "and not for a FlinchWorld")
	ProjectSettings.set_setting("flinch/quick_bake", true)
	flinch.bake_character(character)
	check(flinch.bake != null, "the action started a bake: " + flinch.label.text)
	check(flinch.dialog.visible, "the progress dialog shows")
	started_ms = OS.get_ticks_msec()
	set_process(true)

func _process(_delta):
	if flinch.bake != null and OS.get_ticks_msec() - started_ms < 120000:
		frames_while_baking += 1
		return
	set_process(false)
	check(flinch.bake == null, "the quick bake ended within 2 minutes")
	print("Flinch editor test: the dialog says: ", flinch.label.text, "; the editor ran ",
			frames_while_baking, " frames during the bake")
	check(frames_while_baking > 30, "the editor kept running while it baked")
	check(flinch.bar.value == 40 and flinch.bar.max_value == 40, "the progress bar is full")
	check(world.library == "res://flinch/CesiumMan.flib" and
			world.classifier == "res://flinch/CesiumMan.fcls",
			"the world names the baked files: %s, %s" % [world.library, world.classifier])
	get_undo_redo().undo()
	check(world.library == "res://addons/flinch/default.flib" and
			world.classifier == "res://flinch/before.fcls", "one undo gives the previous files back")
	finish()

func finish():
	var f = File.new()
	f.open("res://.test/editor_result.txt", File.WRITE)
	f.store_string("PASS\n" if failures.empty() else "FAIL " + str(failures) + "\n")
	f.close()
