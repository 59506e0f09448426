# SPDX-License-Identifier: MIT
# The Flinch editor plugin: a "Bake Flinch classifier" button in a FlinchCharacter's inspector
# runs bake.gd for the character on a thread, with a progress dialog the editor keeps drawing,
# and points the FlinchWorld above it at the new library and classifier (one undoable action).
# Project settings: flinch/tools_dir (where flinch-bake is; empty: the folder the addon's build
# wrote in tools_path.txt, then PATH), flinch/library_sources (a folder of library sources for
# flinch-author; empty: the addon's default library), flinch/quick_bake (40 throws, to try).
tool
extends EditorPlugin

const Bake = preload("bake.gd")
const SETTINGS = [
	[Bake.TOOLS_SETTING, TYPE_STRING, PROPERTY_HINT_GLOBAL_DIR, ""],
	[Bake.LIBRARY_SOURCES_SETTING, TYPE_STRING, PROPERTY_HINT_GLOBAL_DIR, ""],
	["flinch/quick_bake", TYPE_BOOL, PROPERTY_HINT_NONE, false],
]

var inspector
var dialog
var label
var bar
var bake = null
var world = null

func _enter_tree():
	for s in SETTINGS:
		if not ProjectSettings.has_setting(s[0]):
			ProjectSettings.set_setting(s[0], s[3])
		ProjectSettings.set_initial_value(s[0], s[3])
		ProjectSettings.add_property_info({"name": s[0], "type": s[1], "hint": s[2]})
	inspector = preload("flinch_inspector_plugin.gd").new()
	inspector.plugin = self
	add_inspector_plugin(inspector)
	dialog = AcceptDialog.new()
	dialog.window_title = "Bake Flinch classifier"
	dialog.popup_exclusive = true
	var box = VBoxContainer.new()
	box.rect_min_size = Vector2(420, 0)
	label = Label.new()
	label.autowrap = true
	bar = ProgressBar.new()
	box.add_child(label)
	box.add_child(bar)
	dialog.add_child(box)
	dialog.connect("confirmed", self, "_on_button")
	get_editor_interface().get_base_control().add_child(dialog)
	set_process(false)

func _exit_tree():
	if bake != null:
		# The tool is stopped; its journal lets the next bake of this character resume.
		bake.cancel()
		while bake.poll():
			OS.delay_msec(50)
		bake = null
	remove_inspector_plugin(inspector)
	dialog.queue_free()

func bake_character(character):
	if bake != null:
		push_warning("Flinch bake: a bake is running already (%s)" % bake.model_path)
		dialog.popup_centered()
		return
	world = Bake.world_of(character)
	if world == null:
		push_error(("Flinch bake: %s has no FlinchWorld above it: add one, the bake sets its " +
				"library and classifier") % character.get_path())
		return
	bake = Bake.new()
	bake.for_character(character)
	bake.quick = bool(ProjectSettings.get_setting("flinch/quick_bake"))
	var started = bake.start()
	label.text = ("Baking %s (%s)…" % [bake.model_path, character.get_path()]) if started \
			else bake.error
	bar.value = 0
	dialog.get_ok().text = "Cancel" if started else "Close"
	dialog.popup_centered()
	if not started:
		bake = null
		return
	set_process(true)

func _on_button():
	if bake != null:
		bake.cancel()  # poll() ends it, with an error that says so

func _process(_delta):
	if bake == null:
		set_process(false)
		return
	var running = bake.poll()
	bar.max_value = max(bake.total, 1)
	bar.value = bake.done
	if running:
		var what = {"starting": "starting", "library": "building the clip library",
				"baking": "baking: %d of %d throws" % [bake.done, bake.total],
				"training": "training the classifier", "done": "finishing"}
		label.text = "%s: %s" % [bake.model_path, what.get(bake.stage, bake.stage)]
		return
	set_process(false)
	dialog.get_ok().text = "Close"
	if bake.succeeded:
		var undo = get_undo_redo()
		undo.create_action("Bake Flinch classifier")
		undo.add_do_property(world, "library", bake.library_path)
		undo.add_do_property(world, "classifier", bake.classifier_path)
		undo.add_undo_property(world, "library", world.library)
		undo.add_undo_property(world, "classifier", world.classifier)
		undo.commit_action()
		get_editor_interface().get_resource_filesystem().scan()
		label.text = "Baked %d throws for %s: %s and %s, now the FlinchWorld's (%s)." % [
				bake.total, bake.model_path, bake.library_path, bake.classifier_path,
				world.name]
		print("Flinch bake: " + label.text)
	else:
		label.text = bake.error + "\nThe FlinchWorld keeps its library and classifier."
	dialog.popup_centered()
	bake = null
