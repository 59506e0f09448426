# SPDX-License-Identifier: MIT
# The bake of one character's classifier, as the editor's "Bake Flinch classifier" action runs it
# and as a headless script can (it uses no editor class):
#
#   var bake = load("res://addons/flinch/bake.gd").new()
#   bake.for_character(flinch_character)           # or: bake.model_path = "res://CesiumMan.glb"
#   bake.quick = true                              # a few dozen throws, for a try or a test
#   if bake.start():                               # false: bake.error says why (push_error too)
#       while bake.poll():                         # call once a frame; false once it has ended
#           show(bake.done, bake.total, bake.stage)
#   if bake.succeeded: bake.apply(bake.world_of(flinch_character))  # library and classifier
#
# It writes, under output_dir (res://flinch): <name>.flib (the clip library: the default
# anticipation clips, which Flinch retargets onto the character's skeleton as it plays them, or
# the library flinch-author builds from `library_sources`), <name>.fcls (the classifier baked for
# the model's own skeleton, its proportions and size), and keeps its work in .bake/<name>/ (a
# hidden folder: the bake config, the observations, the journal a bake stopped part way resumes
# from, the progress file and the tools' log). The .flib and .fcls are replaced only once both
# are made: a bake that fails leaves the previous ones, and the properties naming them, as they
# were. When the model has an idle animation of its own (named "idle", in any case), the
# library's idle is that one: flinch-import reads it from the model and flinch-author puts it in
# place of Flinch's, so that the character is baked anticipating from the poses it stands in.
tool
extends Reference

const ADDON_DIR = "res://addons/flinch"
const TOOLS_SETTING = "flinch/tools_dir"
const LIBRARY_SOURCES_SETTING = "flinch/library_sources"
const QUICK_COUNT = 40

# What to bake.
var model_path = ""        # res:// or absolute path of the .glb/.gltf (required)
var character_name = ""    # the output's base name; empty: the model file's
var output_dir = "res://flinch"
var quick = false          # QUICK_COUNT throws instead of the default bake's 8,200
var count = 0              # > 0: this many throws
var threads = 0            # 0: every core
var tools_dir = ""         # empty: the project setting flinch/tools_dir, then the addon's
                           # tools_path.txt (written by Flinch's build), then PATH
var library_sources = ""   # empty: the project setting flinch/library_sources, then the
                           # addon's default.flib; else a folder for flinch-author

# What came of it.
var library_path = ""      # res://flinch/<name>.flib once it succeeded
var classifier_path = ""   # res://flinch/<name>.fcls
var work_dir = ""
var log_path = ""
var idle_animation = ""    # the model's own idle animation, if it has one: the library's idle
var error = ""
var done = 0
var total = 0
var stage = ""             # "starting", "library", "baking", "training", "done", "failed"
var succeeded = false

var _thread = null
var _mutex = null
var _finished = false
var _cancelled = false
var _thread_stage = ""
var _progress_file = ""
var _tool = {}

# --- public ------------------------------------------------------------------------------------

# Checks the inputs and the tools, writes the bake config and starts the tools on a thread, so
# that the caller (the editor) keeps running. False, with `error` set and pushed, when it cannot.
func start():
	if not _prepare():
		return false
	_mutex = Mutex.new()
	_thread = Thread.new()
	if _thread.start(self, "_run", null) != OK:
		return _fail("cannot start the bake's thread")
	return true

# Reads the bake's progress; true while it runs. Once it has ended, joins the thread, moves the
# results into place and returns false (`succeeded`, or `error` set and pushed).
func poll():
	if _thread == null:
		return false
	_mutex.lock()
	var finished = _finished
	stage = _thread_stage
	_mutex.unlock()
	_read_progress()
	if not finished:
		return true
	var result = _thread.wait_to_finish()
	_thread = null
	if result != "":
		_fail(result)
		return false
	return _install()

# The same bake, on the caller's thread (it blocks until the bake has ended).
func run():
	if not _prepare():
		return false
	var result = _run(null)
	if result != "":
		return _fail(result)
	return _install()

# Stops a running bake (the tool is killed; its journal keeps what it had baked). poll() then
# ends it with an error that says so; the previous library and classifier stay.
func cancel():
	if _thread == null:
		return
	_mutex.lock()
	_cancelled = true
	_mutex.unlock()
	var f = File.new()
	if f.open(work_dir.plus_file("pid.txt"), File.READ) == OK:
		var pid = int(f.get_line())
		f.close()
		if pid > 0:
			OS.kill(pid)

func _is_cancelled():
	if _mutex == null:
		return false
	_mutex.lock()
	var c = _cancelled
	_mutex.unlock()
	return c

# The model, its name and idle, from a FlinchCharacter node (below the Skeleton it drives).
func for_character(character):
	var model = model_of(character)
	model_path = model[1]
	if model[0] == null:
		return
	character_name = model_path.get_file().get_basename()
	idle_animation = idle_of(model[0])

# The FlinchWorld a character registers with: the nearest one above it.
static func world_of(character):
	var n = character.get_parent()
	while n != null:
		var s = n.get_script()
		if s != null and s.resource_path.get_file() == "FlinchWorld.gdns":
			return n
		n = n.get_parent()
	return null

# Points a FlinchWorld at the baked library and classifier (the next world it starts loads them).
func apply(world):
	if not succeeded:
		push_error("Flinch bake: nothing to apply, the bake did not succeed: " + error)
		return false
	world.library = library_path
	world.classifier = classifier_path
	return true

# The model a character's Skeleton came from, [node, file]: the nearest node above it (or
# itself) instanced from a .glb or .gltf, or from a scene inherited from one (a "New Inherited
# Scene" of the model); [null, ""] when there is none.
static func model_of(node):
	var n = node
	while n != null:
		var file = _model_file(n.filename, 0)
		if file != "":
			return [n, file]
		n = n.get_parent()
	return [null, ""]

static func _model_file(scene, depth):
	var ext = scene.get_extension().to_lower()
	if ext in ["glb", "gltf"]:
		return scene
	if depth > 8 or not ext in ["tscn", "scn"]:
		return ""
	var packed = load(scene)
	if packed == null or packed.get_state().get_node_count() == 0:
		return ""
	var base = packed.get_state().get_node_instance(0)
	return _model_file(base.resource_path, depth + 1) if base != null else ""

# The name of the model's own idle animation (any AnimationPlayer below `root` with an
# animation named "idle", in any case), or "".
static func idle_of(root):
	if root == null:
		return ""
	var stack = [root]
	while not stack.empty():
		var n = stack.pop_back()
		if n is AnimationPlayer:
			for a in n.get_animation_list():
				if a.to_lower() == "idle":
					return a
		for c in n.get_children():
			stack.append(c)
	return ""

# --- steps ---------------------------------------------------------------------------------------

func _fail(message):
	error = message
	stage = "failed"
	succeeded = false
	push_error("Flinch bake: " + message)
	return false

func _setting(name):
	if ProjectSettings.has_setting(name):
		return str(ProjectSettings.get_setting(name))
	return ""

# The folder holding flinch-bake (and flinch-author), and where it looked when it found none.
func _find_tools():
	var looked = []
	var candidates = []
	if tools_dir != "":
		candidates.append(["the bake's tools_dir", tools_dir])
	elif _setting(TOOLS_SETTING) != "":
		candidates.append(["Project Settings > " + TOOLS_SETTING, _setting(TOOLS_SETTING)])
	else:
		var f = File.new()
		if f.open(ADDON_DIR + "/tools_path.txt", File.READ) == OK:
			candidates.append([ADDON_DIR + "/tools_path.txt", f.get_as_text().strip_edges()])
			f.close()
		for d in OS.get_environment("PATH").split(":", false):
			candidates.append(["PATH", d])
	for c in candidates:
		var dir = ProjectSettings.globalize_path(c[1])
		if File.new().file_exists(dir.plus_file("flinch-bake")):
			return [dir, ""]
		if c[0] != "PATH":
			looked.append("%s (%s)" % [dir, c[0]])
	if candidates.size() > 0 and candidates[-1][0] == "PATH":
		looked.append("PATH")
	var message = ("flinch-bake not found; looked in " + PoolStringArray(looked).join(", ") +
			". Set Project Settings > " + TOOLS_SETTING + " to the folder of Flinch's tools")
	return ["", message]

func _read_json(path):
	var f = File.new()
	if f.open(path, File.READ) != OK:
		return null
	var parsed = JSON.parse(f.get_as_text())
	f.close()
	return parsed.result if parsed.error == OK else null

func _write_text(path, text):
	var f = File.new()
	if f.open(path, File.WRITE) != OK:
		return false
	f.store_string(text)
	f.close()
	return true

func _prepare():
	error = ""
	succeeded = false
	done = 0
	total = 0
	stage = "starting"
	_finished = false
	_cancelled = false
	if model_path == "":
		return _fail("no model: the character's Skeleton must come from an instanced .glb or " +
				".gltf (or set the bake's model_path)")
	var model = ProjectSettings.globalize_path(model_path)
	if not File.new().file_exists(model):
		return _fail("the model '%s' does not exist (%s)" % [model_path, model])
	for p in ['"', "$", "`", "'"]:
		if (ProjectSettings.globalize_path(output_dir) + model).find(p) >= 0:
			return _fail("the project's or the model's path holds a %s, which Godot 3.2 cannot " % p +
					"pass to a tool: " + model)
	if character_name == "":
		character_name = model.get_file().get_basename()
	var found = _find_tools()
	if found[0] == "":
		return _fail(found[1])
	var tools = found[0]
	var sources = library_sources if library_sources != "" else _setting(LIBRARY_SOURCES_SETTING)
	_tool = {"bake": tools.plus_file("flinch-bake"), "author": "", "sources": ""}
	if sources != "":
		_tool.sources = ProjectSettings.globalize_path(sources)
		_tool.author = tools.plus_file("flinch-author")
		if not File.new().file_exists(_tool.author):
			return _fail("flinch-author not found beside flinch-bake in " + tools +
					" (needed for the library sources " + sources + ")")
	elif not File.new().file_exists(ADDON_DIR + "/default.flib"):
		return _fail("the addon has no default library (%s/default.flib)" % ADDON_DIR)
	if idle_animation != "":
		_tool.author = tools.plus_file("flinch-author")
		_tool.importer = tools.plus_file("flinch-import")
		for t in [_tool.author, _tool.importer]:
			if not File.new().file_exists(t):
				return _fail("%s not found beside flinch-bake in %s (needed for the model's own " % [
						t.get_file(), tools] + "idle animation '%s')" % idle_animation)

	work_dir = output_dir.plus_file(".bake").plus_file(character_name)
	var d = Directory.new()
	if d.make_dir_recursive(work_dir) != OK:
		return _fail("cannot create the folder " + ProjectSettings.globalize_path(work_dir))
	log_path = work_dir.plus_file("bake.log")
	_progress_file = work_dir.plus_file("progress.txt")
	for stale in [_progress_file, work_dir.plus_file("pid.txt"), log_path]:
		d.remove(stale)  # the log is this bake's

	# The default bake's distribution, for this model's skeleton.
	var config = _read_json(ADDON_DIR + "/default.json")
	if typeof(config) != TYPE_DICTIONARY:
		return _fail("cannot read the default bake config " + ADDON_DIR + "/default.json")
	config["note"] = "Written by the Flinch editor bake for " + model_path + "."
	config["character"] = {"skeleton": model}
	if count > 0:
		config["count"] = count
	elif quick:
		config["count"] = QUICK_COUNT
	total = int(config["count"])
	if not _write_text(work_dir.plus_file("bake.json"), JSON.print(config, "  ") + "\n"):
		return _fail("cannot write " + ProjectSettings.globalize_path(work_dir.plus_file("bake.json")))
	var pid_file = ProjectSettings.globalize_path(work_dir.plus_file("pid.txt"))
	if not _write_text(work_dir.plus_file("run.sh"), "echo $$ > '%s'\nexec \"$@\"\n" % pid_file):
		return _fail("cannot write " + ProjectSettings.globalize_path(work_dir.plus_file("run.sh")))
	return true

# The tool, with its output kept in the log; "" or what went wrong.
# It runs through run.sh, which writes its process id for cancel() before it becomes the tool.
# (Godot 3.2 hands a blocking command to a shell, each argument in double quotes: a path must not
# hold a '"', '$' or '`'.)
func _execute(what, path, args):
	var output = []
	var script = ProjectSettings.globalize_path(work_dir.plus_file("run.sh"))
	var code = OS.execute("/bin/sh", PoolStringArray([script, path] + args), true, output, true)
	Directory.new().remove(work_dir.plus_file("pid.txt"))
	var text = PoolStringArray(output).join("")
	var f = File.new()
	if f.open(log_path, File.READ_WRITE if f.file_exists(log_path) else File.WRITE) == OK:
		f.seek_end()
		f.store_string("$ %s %s\n%s\n" % [path, PoolStringArray(args).join(" "), text])
		f.close()
	if code == 0:
		return ""
	if _is_cancelled():
		return "%s was cancelled; baking %s again resumes from its journal (%s)" % [what,
				model_path, ProjectSettings.globalize_path(work_dir)]
	# The tool's own message (its last lines) names the file and what is wrong with it.
	var lines = []
	for line in text.split("\n", false):
		if not line.begins_with("[") and not line.begins_with("\r"):
			lines.append(line.strip_edges())
	var tail = ""
	if not lines.empty():
		tail = PoolStringArray(lines.slice(max(0, lines.size() - 3), lines.size() - 1)).join(" / ")
	if code == 127:
		tail = "it could not be run: " + tail
	return "%s failed (exit code %d) for %s: %s (log: %s)" % [what, code, model_path, tail,
			ProjectSettings.globalize_path(log_path)]

# The thread's stage; poll() copies it into `stage` on the caller's thread.
func _set_stage(name):
	if _mutex != null:
		_mutex.lock()
	_thread_stage = name
	if _mutex != null:
		_mutex.unlock()

# The tools, on the bake's thread: the library, then the bake and its training. "" on success.
func _run(_unused):
	var work = ProjectSettings.globalize_path(work_dir)
	var library = work.plus_file(character_name + ".flib")
	var result = ""
	_set_stage("library")
	if _tool.sources != "":
		result = _execute("flinch-author", _tool.author, ["--library", _tool.sources, "-o", library])
	elif Directory.new().copy(ADDON_DIR + "/default.flib", library) != OK:
		result = "cannot copy the default library to " + library
	if result == "" and idle_animation != "":
		result = _put_own_idle(work, library)
	if result == "" and _is_cancelled():
		result = "the bake of %s was cancelled before it began" % model_path
	if result == "":
		_set_stage("baking")
		var threads_used = threads if threads > 0 else OS.get_processor_count()
		result = _execute("flinch-bake", _tool.bake, [
				"--config", work.plus_file("bake.json"), "--library", library,
				"-o", work.plus_file(character_name + ".fobs"),
				"--classifier", work.plus_file(character_name + ".fcls"),
				"--threads", str(threads_used),
				"--progress-file", ProjectSettings.globalize_path(_progress_file)])
	if _mutex != null:
		_mutex.lock()
	_finished = true
	if _mutex != null:
		_mutex.unlock()
	return result

# The model's own idle animation in place of the library's: flinch-import reads it (a manifest
# of one clip tagged idle), flinch-author swaps it in. "" on success.
func _put_own_idle(work, library):
	var model = ProjectSettings.globalize_path(model_path)
	var manifest = {"clips": [{"file": model, "take": idle_animation, "name": "idle",
			"idle": true}]}
	if not _write_text(work_dir.plus_file("own_idle.json"), JSON.print(manifest, "  ") + "\n"):
		return "cannot write " + work.plus_file("own_idle.json")
	var own_idle = work.plus_file("own_idle.flib")
	var result = _execute("flinch-import", _tool.importer,
			["--manifest", work.plus_file("own_idle.json"), "-o", own_idle])
	if result == "":
		result = _execute("flinch-author", _tool.author,
				["--base", library, "--idle-from", own_idle, "-o", library])
	return result

func _read_progress():
	var f = File.new()
	if f.open(_progress_file, File.READ) != OK:
		return
	var words = f.get_line().split(" ", false)
	f.close()
	if words.size() == 3:
		done = int(words[0])
		total = int(words[1])
		stage = words[2]

# Both results made: they replace the previous ones.
func _install():
	stage = _thread_stage
	_read_progress()
	var d = Directory.new()
	if d.make_dir_recursive(output_dir) != OK:
		return _fail("cannot create " + ProjectSettings.globalize_path(output_dir))
	var lib = output_dir.plus_file(character_name + ".flib")
	var cls = output_dir.plus_file(character_name + ".fcls")
	for pair in [[work_dir.plus_file(character_name + ".flib"), lib],
			[work_dir.plus_file(character_name + ".fcls"), cls]]:
		if d.copy(pair[0], pair[1]) != OK:
			return _fail("cannot copy %s to %s" % [pair[0], pair[1]])
	library_path = lib
	classifier_path = cls
	stage = "done"
	succeeded = true
	return true
