# SPDX-License-Identifier: MIT
# Throws a seeded series of balls at the character from around it: RigidBodies of Godot's
# physics, which the FlinchWorld tracks, aimed at a bone (head, chest, hip, knee) so that they
# arrive there after their flight under gravity. Each ball is freed a few seconds after it is
# thrown (the world forgets it).
extends Spatial

signal thrown(index, aimed_at)

export var seed_value = 7
export var throws = 8
export var first_at = 1.0 # s
export var every = 2.6 # s
export var distance = Vector2(4.5, 6.0) # m, from the character
export var speed = Vector2(6.0, 9.0) # m/s: slow enough to watch the whole anticipation
export var azimuth_deg = 110.0 # either side of the character's front
export var ball_life = 4.0 # s

# Godot's glTF import lowercases CesiumMan's bone names.
const TARGETS = {
	"head": "skeleton_neck_joint_2",
	"chest": "torso_joint_3",
	"hip": "skeleton_torso_joint_1",
	"knee": "leg_joint_l_2",
}

var rng = RandomNumberGenerator.new()
var clock = 0.0
var done = 0
onready var world = get_node("../FlinchWorld")
onready var man = get_node("../FlinchWorld/CesiumMan")
onready var skeleton = get_node("../FlinchWorld/CesiumMan/Z_UP/Armature/Skeleton")
var ball_mesh = SphereMesh.new()
var ball_material = SpatialMaterial.new()

func _ready():
	var args = OS.get_cmdline_args()
	for i in range(args.size() - 1):
		if args[i] == "--throws":
			throws = int(args[i + 1])
	rng.seed = seed_value
	ball_mesh.radius = 0.11
	ball_mesh.height = 0.22
	ball_material.albedo_color = Color(0.95, 0.35, 0.1)

func _physics_process(delta):
	clock += delta
	if done < throws and clock >= first_at + done * every:
		throw_ball()
		done += 1

func throw_ball():
	var names = TARGETS.keys()
	var aimed_at = names[rng.randi_range(0, names.size() - 1)]
	var bone = skeleton.find_bone(TARGETS[aimed_at])
	var target = skeleton.global_transform.xform(skeleton.get_bone_global_pose(bone).origin)
	var front = man.global_transform.basis.z
	var azimuth = deg2rad(rng.randf_range(-azimuth_deg, azimuth_deg))
	var from = target + front.rotated(Vector3.UP, azimuth) * rng.randf_range(distance.x, distance.y)
	from.y = rng.randf_range(1.0, 1.8)
	var flight = from.distance_to(target) / rng.randf_range(speed.x, speed.y)
	var velocity = (target - from) / flight + Vector3(0, 0.5 * 9.8 * flight, 0)
	var ball = make_ball(from, velocity)
	get_parent().add_child(ball)
	world.track_body(ball)
	get_tree().create_timer(ball_life, false).connect("timeout", ball, "queue_free")
	emit_signal("thrown", done, aimed_at)

func make_ball(at, velocity):
	var ball = RigidBody.new()
	ball.mass = 0.45
	ball.physics_material_override = PhysicsMaterial.new()
	ball.physics_material_override.bounce = 0.6
	var shape = CollisionShape.new()
	shape.shape = SphereShape.new()
	shape.shape.radius = 0.11
	ball.add_child(shape)
	var mesh = MeshInstance.new()
	mesh.mesh = ball_mesh
	mesh.material_override = ball_material
	ball.add_child(mesh)
	ball.translation = at
	ball.linear_velocity = velocity
	ball.name = "Ball%d" % done
	return ball
