# SPDX-License-Identifier: MIT
# The "Bake Flinch classifier" button, at the top of a FlinchCharacter's inspector.
tool
extends EditorInspectorPlugin

var plugin  # the EditorPlugin that runs the bake

func can_handle(object):
	if not object is Node or object.get_script() == null:
		return false
	return object.get_script().resource_path.get_file() == "FlinchCharacter.gdns"

func parse_begin(object):
	var button = Button.new()
	button.text = "Bake Flinch classifier"
	button.hint_tooltip = ("Bakes the classifier for this character's skeleton (the model it was " +
			"instanced from) into res://flinch/ and points the FlinchWorld above it at it.\n" +
			"Project Settings > flinch/tools_dir: where flinch-bake is; flinch/quick_bake: a " +
			"bake of 40 throws to try things, not the full 8,200.")
	button.connect("pressed", plugin, "bake_character", [object])
	add_custom_control(button)
