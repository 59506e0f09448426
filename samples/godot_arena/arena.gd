# SPDX-License-Identifier: MIT
# The arena: CesiumMan in a FlinchWorld. It plays its own idle when its AnimationPlayer has one
# (the FlinchCharacter follows it), else Flinch's idle; colliders on its bones let Godot's physics
# bounce the launcher's balls off it, and a caption says what Flinch chose, what hit and how the
# character reacted to the hit (the world's hit reactions, res://flinch/reactions.flib).
extends Spatial

const Hitboxes = preload("res://addons/flinch/hitboxes.gd")
const CAMERA_AT = Vector3(1.5, 1.15, 3.3)
const CAMERA_LOOKS_AT = Vector3(0, 0.68, 0)

onready var world = $FlinchWorld
onready var man = $FlinchWorld/CesiumMan
onready var skeleton = $FlinchWorld/CesiumMan/Z_UP/Armature/Skeleton
onready var character = $FlinchWorld/CesiumMan/Z_UP/Armature/Skeleton/FlinchCharacter
onready var caption = $Caption
var throw_index = 0

func _ready():
	$Camera.look_at_from_position(CAMERA_AT, CAMERA_LOOKS_AT, Vector3.UP)
	Hitboxes.add_to(skeleton)
	play_own_idle()
	character.connect("anticipation_started", self, "_on_anticipation")
	character.connect("threat_recognised", self, "_on_recognised")
	character.connect("host_hit", self, "_on_hit")
	character.connect("reacted", self, "_on_reacted")
	character.connect("recovered", self, "_on_recovered")
	$Launcher.connect("thrown", self, "_on_thrown")

# The model's own idle, looped, as the base pose Flinch follows; without one, Flinch's idle.
func play_own_idle():
	var player = man.get_node("AnimationPlayer")
	character.follow_animation = player.has_animation("idle")
	print("the character plays ", "its own idle" if character.follow_animation else "Flinch's idle")
	if character.follow_animation:
		player.get_animation("idle").loop = true
		player.playback_process_mode = AnimationPlayer.ANIMATION_PROCESS_PHYSICS
		player.play("idle")

func _on_thrown(index, aimed_at):
	throw_index = index
	caption.text = "throw %d: a ball at the %s" % [index + 1, aimed_at]

func _on_recognised(clip, segment):
	if clip == "":
		caption.text = "throw %d: the ball will miss, or it keeps idling" % (throw_index + 1)

func _on_anticipation(clip, segment):
	caption.text = "throw %d: %s, to protect the %s" % [throw_index + 1, clip.replace("_", " "), segment]

func _on_hit(segment):
	caption.text += "  -  hit: %s" % segment

func _on_reacted(clip, segment):
	caption.text += "  -  reacts: %s" % clip.replace("_", " ")

func _on_recovered():
	caption.text += "  -  recovered"
