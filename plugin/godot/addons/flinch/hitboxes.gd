# SPDX-License-Identifier: MIT
# Colliders on a character's bones, so that the game's physics finds the contacts of the balls
# a FlinchWorld tracks (track_body): a KinematicBody with a capsule along every bone to each of
# its children, and a ball on each leaf, held by a BoneAttachment, so they follow the pose Flinch
# shows. Any PhysicsBody under the character's Skeleton or root counts as the character's; these
# are for a model that has none of its own.
#
#   const Hitboxes = preload("res://addons/flinch/hitboxes.gd")
#   Hitboxes.add_to(skeleton)
extends Reference

# A capsule's radius is this share of its bone's length, within the limits (metres).
const RADIUS_SHARE = 0.35
const MIN_RADIUS = 0.04
const MAX_RADIUS = 0.13
const LEAF_RADIUS = 0.09

# Adds the colliders under `skeleton`; returns the BoneAttachments made (one per bone).
static func add_to(skeleton):
	var made = []
	for bone in range(skeleton.get_bone_count()):
		var children = []
		for other in range(skeleton.get_bone_count()):
			if skeleton.get_bone_parent(other) == bone:
				children.append(other)
		var body = KinematicBody.new()
		body.name = "Hitbox"
		for child in children:
			var along = skeleton.get_bone_rest(child).origin
			if along.length() > 0.02:
				body.add_child(_capsule(along))
		if children.empty():
			body.add_child(_leaf_ball(skeleton, bone))
		if body.get_child_count() == 0:
			body.free()
			continue
		var attachment = BoneAttachment.new()
		attachment.bone_name = skeleton.get_bone_name(bone)
		attachment.name = "Hitbox_" + attachment.bone_name
		attachment.add_child(body)
		skeleton.add_child(attachment)
		made.append(attachment)
	return made

# A capsule from the bone's origin to `along` (the child's origin, in the bone's frame). Godot's
# capsule lies along its own Z, its height without the caps.
static func _capsule(along):
	var length = along.length()
	var radius = clamp(RADIUS_SHARE * length, MIN_RADIUS, MAX_RADIUS)
	var capsule = CapsuleShape.new()
	capsule.radius = radius
	capsule.height = max(length - radius, 0.01)
	var shape = CollisionShape.new()
	shape.shape = capsule
	var z = along / length
	var x = z.cross(Vector3.UP if abs(z.y) < 0.9 else Vector3.RIGHT).normalized()
	shape.transform = Transform(Basis(x, z.cross(x), z), along * 0.5)
	return shape

# A ball on a leaf bone (a head, a hand, a toe), just past its end along its parent's bone.
static func _leaf_ball(skeleton, bone):
	var ball = SphereShape.new()
	ball.radius = LEAF_RADIUS
	var shape = CollisionShape.new()
	shape.shape = ball
	var rest = skeleton.get_bone_rest(bone)
	if rest.origin.length() > 1e-4:
		var onward = rest.basis.xform_inv(rest.origin.normalized())  # in the bone's own frame
		shape.transform.origin = onward * LEAF_RADIUS * 0.8
	return shape
