# SPDX-License-Identifier: MIT
# The rendered arena's check (godot_arena_render): in the frames samples/godot_arena/render.sh
# recorded, a frame a third of a second into each anticipation differs from the idle frame
# before the first throw where the character is, not only where the balls are: the pixels
# inside the character's screen box (the balls' discs and the caption left out) change, much
# more than the pixels around it, and at least twice as much as the idle's own sway changes them
# between idle frames as far apart. Run with godot3-server -s render_check.gd --record <dir>.
# Prints "FLINCH_RENDER_CHECK PASS" or what failed.
extends SceneTree

const INTO_ANTICIPATION = 10 # frames at 30 fps
const CHANGED = 0.1 # a pixel changed when a channel moved more than this
const MIN_INSIDE = 0.04 # share of the character's box that must change
const INSIDE_OVER_OUTSIDE = 4.0
const OVER_THE_IDLE = 2.0 # how much more than the idle's own change over as many frames

func _init():
	var dir = ""
	var args = OS.get_cmdline_args()
	for i in range(args.size() - 1):
		if args[i] == "--record":
			dir = args[i + 1]
	var failures = check(dir)
	if failures.empty():
		print("FLINCH_RENDER_CHECK PASS")
	else:
		print("FLINCH_RENDER_CHECK FAIL: ", failures)
		OS.exit_code = 1
	quit()

func check(dir):
	var file = File.new()
	if file.open(dir + "/record.json", File.READ) != OK:
		return ["no record.json in " + dir]
	var record = parse_json(file.get_as_text())
	file.close()
	if record.throws.empty():
		return ["nothing was thrown"]
	var idle = int(record.throws[0].frame) - 1
	var failures = []
	var checked = 0
	var sway = 0.0
	for earlier in [idle - INTO_ANTICIPATION, idle - 2 * INTO_ANTICIPATION]:
		if earlier >= 0:
			sway = max(sway, changed_shares(dir, record, earlier, idle)[0])
	print("the idle's own sway changes %.1f %% of the character's box over %d frames" % [100 * sway, INTO_ANTICIPATION])
	if idle < INTO_ANTICIPATION:
		failures.append("the first throw came before the idle was recorded")
	for e in record.events:
		if e.type != "anticipation_started":
			continue
		var later = int(e.frame) + INTO_ANTICIPATION
		if later >= record.frames.size():
			continue
		var shares = changed_shares(dir, record, idle, later)
		print("frame %d (%s) against the idle frame %d: %.1f %% of the character's box changed, %.2f %% around it" % [later, e.clip, idle, 100 * shares[0], 100 * shares[1]])
		if shares[0] < MIN_INSIDE:
			failures.append("frame %d: the character hardly changed" % later)
		if shares[0] < OVER_THE_IDLE * sway:
			failures.append("frame %d: the character changed no more than its idle does" % later)
		if shares[0] < INSIDE_OVER_OUTSIDE * shares[1]:
			failures.append("frame %d: the change is not where the character is" % later)
		checked += 1
	if checked == 0:
		failures.append("no anticipation was recorded")
	return failures

func load_frame(dir, index):
	var image = Image.new()
	image.load("%s/frame_%05d.png" % [dir, index])
	image.lock()
	return image

# [share of changed pixels inside the character's boxes, share outside], leaving out the balls
# of both frames and the caption band at the top.
func changed_shares(dir, record, a, b):
	var first = load_frame(dir, a)
	var second = load_frame(dir, b)
	var box = union(record.frames[a].character, record.frames[b].character)
	var balls = record.frames[a].balls + record.frames[b].balls
	var caption = 0.12 * first.get_height()
	var inside = [0, 0]
	var outside = [0, 0]
	for y in range(int(caption), first.get_height()):
		for x in range(first.get_width()):
			if near_a_ball(x, y, balls):
				continue
			var p = first.get_pixel(x, y)
			var q = second.get_pixel(x, y)
			var changed = max(abs(p.r - q.r), max(abs(p.g - q.g), abs(p.b - q.b))) > CHANGED
			var counts = inside if x >= box[0] and x <= box[2] and y >= box[1] and y <= box[3] else outside
			counts[0] += 1
			counts[1] += 1 if changed else 0
	return [float(inside[1]) / max(inside[0], 1), float(outside[1]) / max(outside[0], 1)]

func union(p, q):
	return [min(p[0], q[0]), min(p[1], q[1]), max(p[2], q[2]), max(p[3], q[3])]

func near_a_ball(x, y, balls):
	for ball in balls:
		var reach = 1.6 * ball[2] + 3
		if Vector2(x, y).distance_squared_to(Vector2(ball[0], ball[1])) < reach * reach:
			return true
	return false
