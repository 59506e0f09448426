# SPDX-License-Identifier: MIT
# Records the arena when the command line says `--record <dir> [--frames N]`: every rendered
# frame as <dir>/frame_NNNNN.png, the character's events and, per frame, where the character
# and the balls are on the screen in <dir>/record.json (what the rendered test compares), and
# <dir>/contact_sheet.png, a row of frames around each anticipation and hit; then it quits.
# Without --record it does nothing.
extends Node

const SHEET_COLUMNS = [-3, 6, 12, "hit", 24, 45] # frames after the anticipation started
const TILE = Vector2(400, 225)

var out_dir = ""
var frames = 300
var frame = 0
var record = {"frames": [], "events": [], "throws": []}
onready var arena = get_parent()

func _ready():
	var args = OS.get_cmdline_args()
	for i in range(args.size() - 1):
		if args[i] == "--record":
			out_dir = args[i + 1]
		elif args[i] == "--frames":
			frames = int(args[i + 1])
	if out_dir == "":
		set_process(false)
		return
	Directory.new().make_dir_recursive(out_dir)
	yield(arena, "ready") # the arena's nodes are found in its own _ready, which comes after this
	var character = arena.character
	character.connect("threat_recognised", self, "_event", ["threat_recognised"])
	character.connect("anticipation_started", self, "_event", ["anticipation_started"])
	character.connect("host_hit", self, "_event", ["", "host_hit"])
	character.connect("contact", self, "_event", ["contact"])
	character.connect("reacted", self, "_event", ["reacted"])
	character.connect("recovered", self, "_event", ["", "", "recovered"])
	arena.get_node("Launcher").connect("thrown", self, "_thrown")

func _event(a, b, type):
	record.events.append({"frame": frame, "type": type, "clip": str(a), "segment": str(b)})

func _thrown(index, aimed_at):
	record.throws.append({"frame": frame, "index": index, "aimed_at": aimed_at})

func _process(_delta):
	var index = frame
	frame += 1
	record.frames.append(screen_boxes())
	yield(VisualServer, "frame_post_draw")
	var image = get_viewport().get_texture().get_data()
	image.flip_y()
	image.save_png("%s/frame_%05d.png" % [out_dir, index])
	if index == frames - 1:
		finish()

# Where the character (its bones, padded by a body's half width) and each ball are on screen.
func screen_boxes():
	var camera = get_viewport().get_camera()
	var skeleton = arena.skeleton
	var lo = Vector2(1e9, 1e9)
	var hi = Vector2(-1e9, -1e9)
	var pad = 0.0
	for b in range(skeleton.get_bone_count()):
		var at = skeleton.global_transform.xform(skeleton.get_bone_global_pose(b).origin)
		var on_screen = camera.unproject_position(at)
		lo = Vector2(min(lo.x, on_screen.x), min(lo.y, on_screen.y))
		hi = Vector2(max(hi.x, on_screen.x), max(hi.y, on_screen.y))
		pad = max(pad, pixels_across(camera, at, 0.2))
	var balls = []
	for node in arena.get_children():
		if node is RigidBody and not node.is_queued_for_deletion():
			var centre = camera.unproject_position(node.global_transform.origin)
			balls.append([centre.x, centre.y, pixels_across(camera, node.global_transform.origin, 0.11)])
	return {"character": [lo.x - pad, lo.y - pad, hi.x + pad, hi.y + pad], "balls": balls}

func pixels_across(camera, at, metres):
	var side = camera.global_transform.basis.x * metres
	return camera.unproject_position(at + side).distance_to(camera.unproject_position(at))

func finish():
	var file = File.new()
	file.open("%s/record.json" % out_dir, File.WRITE)
	file.store_string(to_json(record))
	file.close()
	write_contact_sheet()
	get_tree().quit()

# One row per anticipation: frames from just before it to its settling, the hit in between.
func write_contact_sheet():
	var rows = []
	for e in record.events:
		if e.type == "anticipation_started":
			rows.append(sheet_row(e.frame))
	if rows.empty():
		return
	var sheet = Image.new()
	sheet.create(int(TILE.x) * SHEET_COLUMNS.size(), int(TILE.y) * rows.size(), false, Image.FORMAT_RGB8)
	for r in range(rows.size()):
		for c in range(rows[r].size()):
			var index = clamp(rows[r][c], 0, frames - 1)
			var tile = Image.new()
			if tile.load("%s/frame_%05d.png" % [out_dir, index]) != OK:
				continue
			tile.convert(Image.FORMAT_RGB8)
			tile.resize(int(TILE.x), int(TILE.y), Image.INTERPOLATE_BILINEAR)
			sheet.blit_rect(tile, Rect2(Vector2(), TILE), Vector2(c * TILE.x, r * TILE.y))
	sheet.save_png("%s/contact_sheet.png" % out_dir)

func sheet_row(started):
	var hit = -1
	for e in record.events:
		if e.type == "host_hit" and e.frame >= started and e.frame < started + 60 and hit < 0:
			hit = e.frame
	var row = []
	for column in SHEET_COLUMNS:
		if typeof(column) == TYPE_STRING:
			row.append(hit if hit >= 0 else started + 18)
		else:
			row.append(started + column)
	return row
