/* SPDX-License-Identifier: MIT */
/* Flinch for Godot 3.2: a GDNative NativeScript library over the C ABI (flinch.h only).
 *
 * Two nodes:
 * - FlinchWorld (a Node): owns the Flinch context, the clip library and classifier it loads from
 *   the project (`library` and `classifier`, res:// paths) and, when `reactions` names one, the
 *   hit reactions' library that every character of the world plays after a hit, and the world;
 *   it steps the world in _physics_process, and throws balls (throw_ball) that Flinch flies.
 * - FlinchCharacter (a Node, the child of a Skeleton): maps the skeleton's bones onto Flinch's
 *   roles by name, follows the pose the skeleton's AnimationPlayer gives it as the host's base
 *   pose and the transform of `character_root` (the node the game moves) as the character's
 *   placement, and shows Flinch's pose through the skeleton's global pose overrides, so that the
 *   animation's own bone poses are never overwritten. Flinch's events become its signals.
 *
 * Godot's axes are Flinch's own (metres, +Y up, right-handed); a glTF character faces +Z, as a
 * Flinch character does. The world steps its characters in one place, in order: every
 * character hands in its placement and pose, the world steps, every character shows its pose
 * and emits its signals. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <gdnative_api_struct.gen.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "flinch/flinch.h"

/* The build hides every symbol but these entry points, which Godot looks up by name. */
#define FLINCH_GODOT_ENTRY __attribute__((visibility("default")))

static const godot_gdnative_core_api_struct* api = NULL;
static const godot_gdnative_ext_nativescript_api_struct* nsapi = NULL;
static const godot_gdnative_ext_nativescript_1_1_api_struct* ns11 = NULL; /* type tags */
static const godot_gdnative_core_1_2_api_struct* core12 = NULL; /* objects by instance id */
static int world_type_tag; /* its address tags FlinchWorld instances */

/* ---- Godot method binds, looked up once ------------------------------------------------------ */

static struct {
  godot_method_bind* get_parent;
  godot_method_bind* get_node;
  godot_method_bind* is_class;
  godot_method_bind* emit_signal;
  godot_method_bind* global_transform;
  godot_method_bind* set_global_transform;
  godot_method_bind* bone_count;
  godot_method_bind* bone_name;
  godot_method_bind* bone_parent;
  godot_method_bind* bone_rest;
  godot_method_bind* bone_pose;
  godot_method_bind* set_override;
  godot_method_bind* clear_overrides;
  godot_method_bind* file_open;
  godot_method_bind* file_len;
  godot_method_bind* file_buffer;
  godot_method_bind* file_close;
  godot_method_bind* bone_global_pose;
  godot_method_bind* instance_id;
  godot_method_bind* child_count;
  godot_method_bind* child;
  godot_method_bind* shape;
  godot_method_bind* sphere_radius;
  godot_method_bind* linear_velocity;
  godot_method_bind* mass;
  godot_method_bind* set_contact_monitor;
  godot_method_bind* get_max_contacts;
  godot_method_bind* set_max_contacts;
  godot_method_bind* colliding_bodies;
  godot_method_bind* gravity_scale;
  godot_method_bind* get_setting;
} mb;

static void bind_methods(void) {
  mb.get_parent = api->godot_method_bind_get_method("Node", "get_parent");
  mb.get_node = api->godot_method_bind_get_method("Node", "get_node");
  mb.is_class = api->godot_method_bind_get_method("Object", "is_class");
  mb.emit_signal = api->godot_method_bind_get_method("Object", "emit_signal");
  mb.global_transform = api->godot_method_bind_get_method("Spatial", "get_global_transform");
  mb.set_global_transform = api->godot_method_bind_get_method("Spatial", "set_global_transform");
  mb.bone_count = api->godot_method_bind_get_method("Skeleton", "get_bone_count");
  mb.bone_name = api->godot_method_bind_get_method("Skeleton", "get_bone_name");
  mb.bone_parent = api->godot_method_bind_get_method("Skeleton", "get_bone_parent");
  mb.bone_rest = api->godot_method_bind_get_method("Skeleton", "get_bone_rest");
  mb.bone_pose = api->godot_method_bind_get_method("Skeleton", "get_bone_pose");
  mb.set_override = api->godot_method_bind_get_method("Skeleton", "set_bone_global_pose_override");
  mb.clear_overrides =
      api->godot_method_bind_get_method("Skeleton", "clear_bones_global_pose_override");
  mb.file_open = api->godot_method_bind_get_method("_File", "open");
  mb.file_len = api->godot_method_bind_get_method("_File", "get_len");
  mb.file_buffer = api->godot_method_bind_get_method("_File", "get_buffer");
  mb.file_close = api->godot_method_bind_get_method("_File", "close");
  mb.bone_global_pose = api->godot_method_bind_get_method("Skeleton", "get_bone_global_pose");
  mb.instance_id = api->godot_method_bind_get_method("Object", "get_instance_id");
  mb.child_count = api->godot_method_bind_get_method("Node", "get_child_count");
  mb.child = api->godot_method_bind_get_method("Node", "get_child");
  mb.shape = api->godot_method_bind_get_method("CollisionShape", "get_shape");
  mb.sphere_radius = api->godot_method_bind_get_method("SphereShape", "get_radius");
  mb.linear_velocity = api->godot_method_bind_get_method("RigidBody", "get_linear_velocity");
  mb.mass = api->godot_method_bind_get_method("RigidBody", "get_mass");
  mb.set_contact_monitor = api->godot_method_bind_get_method("RigidBody", "set_contact_monitor");
  mb.get_max_contacts = api->godot_method_bind_get_method("RigidBody", "get_max_contacts_reported");
  mb.set_max_contacts = api->godot_method_bind_get_method("RigidBody", "set_max_contacts_reported");
  mb.colliding_bodies = api->godot_method_bind_get_method("RigidBody", "get_colliding_bodies");
  mb.gravity_scale = api->godot_method_bind_get_method("RigidBody", "get_gravity_scale");
  mb.get_setting = api->godot_method_bind_get_method("ProjectSettings", "get_setting");
}

/* ---- the frame's cost: all of FlinchWorld._physics_process, and the flinch_* calls in it ---- */

static double now_seconds(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double abi_seconds; /* in flinch_* calls, this frame (Godot calls nodes on one thread) */
static double abi_mark;
static flinch_result timed_end(flinch_result r) {
  abi_seconds += now_seconds() - abi_mark;
  return r;
}
/* A flinch_* call of the per-frame path, timed. */
#define TIMED(call) (abi_mark = now_seconds(), timed_end(call))

#define kTimedFrames 4096

/* ---- small helpers ------------------------------------------------------------------------ */

static void print_error(const char* node, const char* message) {
  char text[2400];
  snprintf(text, sizeof text, "Flinch: %s: %s", node, message);
  api->godot_print_error(text, node, __FILE__, __LINE__);
}

static void print_flinch_error(const char* node, flinch_context ctx, const char* what,
                               flinch_result r) {
  char text[1024];
  snprintf(text, sizeof text, "%s failed (%s): %s", what, flinch_result_string(r),
           ctx.generation != 0 ? flinch_context_last_error(ctx) : flinch_last_create_error());
  print_error(node, text);
}

static godot_variant nil_variant(void) {
  godot_variant v;
  api->godot_variant_new_nil(&v);
  return v;
}

static godot_variant string_variant(const char* text) {
  godot_variant v;
  godot_string s;
  api->godot_string_new(&s);
  api->godot_string_parse_utf8(&s, text != NULL ? text : "");
  api->godot_variant_new_string(&v, &s);
  api->godot_string_destroy(&s);
  return v;
}

/* A Godot String as UTF-8 into `out` (cut to its size). */
static void string_to_utf8(const godot_string* s, char* out, size_t size) {
  godot_char_string utf8 = api->godot_string_utf8(s);
  const char* data = api->godot_char_string_get_data(&utf8);
  snprintf(out, size, "%s", data != NULL ? data : "");
  api->godot_char_string_destroy(&utf8);
}

static godot_object* node_parent(godot_object* node) {
  godot_object* parent = NULL;
  api->godot_method_bind_ptrcall(mb.get_parent, node, NULL, &parent);
  return parent;
}

static int object_is_class(godot_object* object, const char* class_name) {
  godot_string name;
  godot_bool is = 0;
  const void* args[1];
  api->godot_string_new(&name);
  api->godot_string_parse_utf8(&name, class_name);
  args[0] = &name;
  api->godot_method_bind_ptrcall(mb.is_class, object, args, &is);
  api->godot_string_destroy(&name);
  return is;
}

static godot_transform global_transform(godot_object* spatial) {
  godot_transform t;
  api->godot_method_bind_ptrcall(mb.global_transform, spatial, NULL, &t);
  return t;
}

/* ---- transforms: Godot's basis and origin against Flinch's rotation and translation --------- */

typedef struct {
  float q[4]; /* x, y, z, w */
  float t[3];
} rigid;

static void basis_to_quat(float m[3][3], float q[4]) {
  /* m[row][column]; the rotation taken as orthonormal. */
  const float trace = m[0][0] + m[1][1] + m[2][2];
  if (trace > 0.0f) {
    const float s = 2.0f * sqrtf(trace + 1.0f);
    q[3] = 0.25f * s;
    q[0] = (m[2][1] - m[1][2]) / s;
    q[1] = (m[0][2] - m[2][0]) / s;
    q[2] = (m[1][0] - m[0][1]) / s;
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const float s = 2.0f * sqrtf(1.0f + m[0][0] - m[1][1] - m[2][2]);
    q[3] = (m[2][1] - m[1][2]) / s;
    q[0] = 0.25f * s;
    q[1] = (m[0][1] + m[1][0]) / s;
    q[2] = (m[0][2] + m[2][0]) / s;
  } else if (m[1][1] > m[2][2]) {
    const float s = 2.0f * sqrtf(1.0f + m[1][1] - m[0][0] - m[2][2]);
    q[3] = (m[0][2] - m[2][0]) / s;
    q[0] = (m[0][1] + m[1][0]) / s;
    q[1] = 0.25f * s;
    q[2] = (m[1][2] + m[2][1]) / s;
  } else {
    const float s = 2.0f * sqrtf(1.0f + m[2][2] - m[0][0] - m[1][1]);
    q[3] = (m[1][0] - m[0][1]) / s;
    q[0] = (m[0][2] + m[2][0]) / s;
    q[1] = (m[1][2] + m[2][1]) / s;
    q[2] = 0.25f * s;
  }
  {
    const float n = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int i = 0; i < 4; ++i) q[i] /= n;
  }
}

static void quat_to_basis(const float q[4], float m[3][3]) {
  const float x = q[0], y = q[1], z = q[2], w = q[3];
  m[0][0] = 1 - 2 * (y * y + z * z);
  m[0][1] = 2 * (x * y - z * w);
  m[0][2] = 2 * (x * z + y * w);
  m[1][0] = 2 * (x * y + z * w);
  m[1][1] = 1 - 2 * (x * x + z * z);
  m[1][2] = 2 * (y * z - x * w);
  m[2][0] = 2 * (x * z - y * w);
  m[2][1] = 2 * (y * z + x * w);
  m[2][2] = 1 - 2 * (x * x + y * y);
}

/* Godot's Transform; a scaled basis is taken without its scale (a bone's rotation). */
static rigid from_godot(const godot_transform* t) {
  rigid r;
  godot_basis basis = api->godot_transform_get_basis(t);
  godot_vector3 origin = api->godot_transform_get_origin(t);
  godot_vector3 rows[3];
  float m[3][3];
  api->godot_basis_get_elements(&basis, rows);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[i][j] = api->godot_vector3_get_axis(&rows[i], j);
  }
  for (int j = 0; j < 3; ++j) {
    const float n = sqrtf(m[0][j] * m[0][j] + m[1][j] * m[1][j] + m[2][j] * m[2][j]);
    if (n > 0.0f) {
      for (int i = 0; i < 3; ++i) m[i][j] /= n;
    }
  }
  basis_to_quat(m, r.q);
  for (int i = 0; i < 3; ++i) r.t[i] = api->godot_vector3_get_axis(&origin, i);
  return r;
}

static godot_transform to_godot(const rigid* r) {
  float m[3][3];
  godot_vector3 rows[3], origin;
  godot_basis basis;
  godot_transform t;
  quat_to_basis(r->q, m);
  for (int i = 0; i < 3; ++i) api->godot_vector3_new(&rows[i], m[i][0], m[i][1], m[i][2]);
  api->godot_basis_new_with_rows(&basis, &rows[0], &rows[1], &rows[2]);
  api->godot_vector3_new(&origin, r->t[0], r->t[1], r->t[2]);
  api->godot_transform_new(&t, &basis, &origin);
  return t;
}

static void quat_mul(const float a[4], const float b[4], float out[4]) {
  const float x = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
  const float y = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
  const float z = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
  const float w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
  out[0] = x, out[1] = y, out[2] = z, out[3] = w;
}

static void quat_rotate(const float q[4], const float v[3], float out[3]) {
  const float p[4] = {v[0], v[1], v[2], 0.0f};
  const float c[4] = {-q[0], -q[1], -q[2], q[3]};
  float t[4], r[4];
  quat_mul(q, p, t);
  quat_mul(t, c, r);
  out[0] = r[0], out[1] = r[1], out[2] = r[2];
}

static rigid compose(const rigid* a, const rigid* b) {
  rigid r;
  float moved[3];
  quat_mul(a->q, b->q, r.q);
  quat_rotate(a->q, b->t, moved);
  for (int i = 0; i < 3; ++i) r.t[i] = a->t[i] + moved[i];
  return r;
}

static rigid inverse(const rigid* a) {
  rigid r;
  float minus[3] = {-a->t[0], -a->t[1], -a->t[2]};
  r.q[0] = -a->q[0], r.q[1] = -a->q[1], r.q[2] = -a->q[2], r.q[3] = a->q[3];
  quat_rotate(r.q, minus, r.t);
  return r;
}

static flinch_transform to_flinch(const rigid* r) {
  flinch_transform f;
  memcpy(f.translation, r->t, sizeof f.translation);
  memcpy(f.rotation, r->q, sizeof f.rotation);
  return f;
}

static rigid from_flinch(const flinch_transform* f) {
  rigid r;
  memcpy(r.t, f->translation, sizeof r.t);
  memcpy(r.q, f->rotation, sizeof r.q);
  return r;
}

/* A node's frame as a Flinch placement: its heading about +Y (from where its +Z points) at its
 * point on the ground (y = 0). */
static rigid placement_of(const rigid* frame) {
  const float forward_in[3] = {0.0f, 0.0f, 1.0f};
  float forward[3];
  rigid p;
  quat_rotate(frame->q, forward_in, forward);
  {
    const float yaw = atan2f(forward[0], forward[2]);
    p.q[0] = 0.0f, p.q[1] = sinf(0.5f * yaw), p.q[2] = 0.0f, p.q[3] = cosf(0.5f * yaw);
  }
  p.t[0] = frame->t[0], p.t[1] = 0.0f, p.t[2] = frame->t[2];
  return p;
}

/* ---- FlinchWorld -------------------------------------------------------------------------- */

#define kMaxCharacters 64
#define kMaxBalls 64

struct character;

/* A RigidBody the game's physics flies, seen by Flinch as a host-flown threat. */
typedef struct tracked_body {
  uint64_t instance_id; /* the body, looked up each frame: it may be freed at any time */
  flinch_threat threat;
  float mass, radius;
  float last_velocity[3]; /* at the last frame: a contact's impulse is what it took away */
  uint64_t touching;      /* a bit per character whose colliders it touched last frame */
} tracked_body;

typedef struct world {
  godot_object* owner;
  godot_string library_path;
  godot_string classifier_path;
  godot_string reactions_path; /* the hit reactions' library; empty: none */
  /* CPU per world step for checking choices against the throw (flinch_world_def's); read when
   * the world is created. */
  double verify_budget_us;
  flinch_context ctx;
  flinch_library library;
  flinch_classifier classifier;
  flinch_library reactions; /* the null handle without reactions_path */
  flinch_world world;
  int ready;  /* loaded and created */
  int failed; /* loading failed: said once */
  struct character* characters[kMaxCharacters];
  int character_count;
  flinch_threat balls[kMaxBalls];
  int ball_count;
  tracked_body bodies[kMaxBalls];
  int body_count;
  float frame_us[kTimedFrames]; /* each frame's whole _physics_process, the first kTimedFrames */
  float abi_us[kTimedFrames];   /* and the flinch_* calls in it */
  int timed_frames;
} world;

typedef struct character {
  godot_object* owner;
  godot_object* skeleton; /* the parent Skeleton, or NULL when it is not one */
  godot_node_path root_path;
  godot_object* default_root; /* the scene root above the skeleton, found once (it outlives us) */
  int follow_animation;
  int following; /* the animation source Flinch was last given: 1 the host's pose */
  world* host;
  flinch_character handle;
  uint32_t bone_count;
  rigid* rest;                 /* each bone's rest, in its parent */
  unsigned char* is_root;      /* each bone: 1 for a root */
  flinch_transform* pose;      /* scratch: the pose in and out */
  rigid skeleton_in_character; /* the skeleton's frame in the character's */
  int showing;                 /* global pose overrides are set */
  int failed;
} character;

static void* world_new(godot_object* instance, void* method_data) {
  world* w = api->godot_alloc(sizeof(world));
  (void)method_data;
  memset(w, 0, sizeof *w);
  w->owner = instance;
  api->godot_string_new(&w->library_path);
  api->godot_string_new(&w->classifier_path);
  api->godot_string_new(&w->reactions_path);
  w->verify_budget_us = flinch_default_world_def().verify_budget_us;
  return w;
}

static void character_forget_world(character* c);

static void world_free(godot_object* instance, void* method_data, void* user_data) {
  world* w = user_data;
  (void)instance, (void)method_data;
  for (int i = 0; i < w->character_count; ++i) character_forget_world(w->characters[i]);
  if (w->ctx.generation != 0) {
    /* The world with its characters, then the reactions they used; the rest goes with the
     * context. */
    if (w->world.generation != 0) flinch_world_destroy(w->world);
    if (w->reactions.generation != 0) flinch_library_destroy(w->ctx, w->reactions);
    flinch_context_destroy(w->ctx);
  }
  api->godot_string_destroy(&w->library_path);
  api->godot_string_destroy(&w->classifier_path);
  api->godot_string_destroy(&w->reactions_path);
  api->godot_free(w);
}

/* A project file (res://, user://) read whole through Godot's File, so that it also reads from
 * an exported project's pack. NULL, with *size 0, when it cannot be read. */
static void* read_project_file(const godot_string* path, size_t* size) {
  godot_object* file = api->godot_get_class_constructor("_File")();
  int64_t mode = 1; /* File.READ */
  int64_t error = 0, length = 0;
  const void* open_args[2] = {path, &mode};
  void* bytes = NULL;
  *size = 0;
  api->godot_method_bind_ptrcall(mb.file_open, file, open_args, &error);
  if (error == 0) {
    api->godot_method_bind_ptrcall(mb.file_len, file, NULL, &length);
    if (length > 0) {
      godot_pool_byte_array buffer;
      const void* buffer_args[1] = {&length};
      api->godot_pool_byte_array_new(&buffer); /* assigned to by the ptrcall */
      api->godot_method_bind_ptrcall(mb.file_buffer, file, buffer_args, &buffer);
      {
        godot_pool_byte_array_read_access* read = api->godot_pool_byte_array_read(&buffer);
        const uint8_t* data = api->godot_pool_byte_array_read_access_ptr(read);
        const godot_int got = api->godot_pool_byte_array_size(&buffer);
        bytes = malloc((size_t)got);
        if (bytes != NULL) {
          memcpy(bytes, data, (size_t)got);
          *size = (size_t)got;
        }
        api->godot_pool_byte_array_read_access_destroy(read);
      }
      api->godot_pool_byte_array_destroy(&buffer);
    }
    api->godot_method_bind_ptrcall(mb.file_close, file, NULL, NULL);
  }
  api->godot_object_destroy(file);
  return bytes;
}

static void log_to_godot(void* user_data, flinch_log_level level, const char* message) {
  (void)user_data;
  if (level >= FLINCH_LOG_WARNING) {
    api->godot_print_warning(message, "Flinch", __FILE__, __LINE__);
  }
}

#define kPathBytes 1024

/* The file a FlinchWorld property names, read whole; NULL after a Godot error naming it.
 * `path_utf8` receives the path (kPathBytes). */
static void* read_property_file(const godot_string* path, const char* what, const char* property,
                                char* path_utf8, size_t* size) {
  void* bytes;
  string_to_utf8(path, path_utf8, kPathBytes);
  bytes = read_project_file(path, size);
  if (bytes == NULL) {
    char text[kPathBytes + 200];
    snprintf(text, sizeof text, "cannot read %s '%s' (property '%s')", what, path_utf8, property);
    print_error("FlinchWorld", text);
  }
  return bytes;
}

/* Loads the library and classifier and creates the world; says what failed, once. */
static int world_start(world* w) {
  char path[kPathBytes];
  size_t size = 0;
  void* bytes;
  flinch_result r;
  if (w->ready) return 1;
  if (w->failed) return 0;
  w->failed = 1;
  {
    flinch_context_def def = flinch_default_context_def();
    def.log = log_to_godot;
    if ((r = flinch_context_create(&def, &w->ctx)) != FLINCH_OK) {
      print_flinch_error("FlinchWorld", w->ctx, "creating the context", r);
      return 0;
    }
  }
  bytes = read_property_file(&w->library_path, "the clip library", "library", path, &size);
  if (bytes == NULL) return 0;
  r = flinch_library_load(w->ctx, bytes, size, &w->library);
  free(bytes);
  if (r != FLINCH_OK) {
    print_flinch_error("FlinchWorld", w->ctx, path, r);
    return 0;
  }
  bytes = read_property_file(&w->classifier_path, "the classifier", "classifier", path, &size);
  if (bytes == NULL) return 0;
  r = flinch_classifier_load(w->ctx, bytes, size, &w->classifier);
  free(bytes);
  if (r != FLINCH_OK) {
    print_flinch_error("FlinchWorld", w->ctx, path, r);
    return 0;
  }
  if ((r = flinch_classifier_check_library(w->ctx, w->classifier, w->library)) != FLINCH_OK) {
    print_flinch_error("FlinchWorld", w->ctx, "the classifier against the library", r);
    return 0;
  }
  if (api->godot_string_length(&w->reactions_path) > 0) {
    bytes = read_property_file(&w->reactions_path, "the hit reactions", "reactions", path, &size);
    if (bytes == NULL) return 0;
    r = flinch_library_load(w->ctx, bytes, size, &w->reactions);
    free(bytes);
    if (r != FLINCH_OK) {
      print_flinch_error("FlinchWorld", w->ctx, path, r);
      return 0;
    }
  }
  {
    flinch_world_def def = flinch_default_world_def();
    def.axes = FLINCH_AXES_FLINCH; /* Godot's: metres, +Y up, right-handed */
    def.verify_budget_us = (float)w->verify_budget_us;
    if ((r = flinch_world_create(w->ctx, &def, &w->world)) != FLINCH_OK) {
      print_flinch_error("FlinchWorld", w->ctx, "creating the world", r);
      return 0;
    }
  }
  w->failed = 0;
  w->ready = 1;
  return 1;
}

static int character_start(character* c);
static void character_before_step(character* c);
static void character_after_step(character* c);
static void character_event(character* c, const flinch_event* e);
static void update_tracked_bodies(world* w);

static godot_variant world_physics_process(godot_object* instance, void* method_data,
                                           void* user_data, int argc, godot_variant** argv) {
  world* w = user_data;
  const float dt = argc > 0 ? (float)api->godot_variant_as_real(argv[0]) : 1.0f / 60.0f;
  flinch_result r;
  const double frame_start = now_seconds();
  (void)instance, (void)method_data;
  if (!world_start(w)) return nil_variant();
  abi_seconds = 0.0;
  for (int i = 0; i < w->character_count; ++i) {
    character* c = w->characters[i];
    if (character_start(c)) character_before_step(c);
  }
  update_tracked_bodies(w);
  if ((r = TIMED(flinch_world_step(w->world, dt))) != FLINCH_OK) {
    print_flinch_error("FlinchWorld", w->ctx, "stepping the world", r);
    return nil_variant();
  }
  for (int i = 0; i < w->character_count; ++i) {
    if (w->characters[i]->handle.generation != 0) character_after_step(w->characters[i]);
  }
  {
    flinch_event e;
    int32_t has = 0;
    while (TIMED(flinch_world_poll_event(w->world, &e, &has)) == FLINCH_OK && has) {
      for (int i = 0; i < w->character_count; ++i) {
        character* c = w->characters[i];
        if (c->handle.index == e.character.index &&
            c->handle.generation == e.character.generation) {
          character_event(c, &e);
        }
      }
    }
  }
  if (w->timed_frames < kTimedFrames) {
    w->frame_us[w->timed_frames] = (float)(1e6 * (now_seconds() - frame_start));
    w->abi_us[w->timed_frames] = (float)(1e6 * abi_seconds);
    ++w->timed_frames;
  }
  return nil_variant();
}

static int compare_floats(const void* a, const void* b) {
  const float x = *(const float*)a, y = *(const float*)b;
  return (x > y) - (x < y);
}

static float median_of(const float* values, int count) {
  float sorted[kTimedFrames];
  if (count == 0) return 0.0f;
  memcpy(sorted, values, (size_t)count * sizeof *sorted);
  qsort(sorted, (size_t)count, sizeof *sorted, compare_floats);
  return sorted[count / 2];
}

/* timing() -> [frames, median µs of the whole frame, median µs in flinch_* calls]: what the
 * node costs over the C ABI calls it makes (its first 4096 frames with a world). */
static godot_variant world_timing(godot_object* instance, void* method_data, void* user_data,
                                  int argc, godot_variant** argv) {
  world* w = user_data;
  godot_array out;
  godot_variant v;
  (void)instance, (void)method_data, (void)argc, (void)argv;
  api->godot_array_new(&out);
  api->godot_variant_new_int(&v, w->timed_frames);
  api->godot_array_append(&out, &v);
  api->godot_variant_new_real(&v, median_of(w->frame_us, w->timed_frames));
  api->godot_array_append(&out, &v);
  api->godot_variant_new_real(&v, median_of(w->abi_us, w->timed_frames));
  api->godot_array_append(&out, &v);
  api->godot_variant_new_array(&v, &out);
  api->godot_array_destroy(&out);
  return v;
}

static void vector3_to_floats(const godot_variant* v, float out[3]) {
  godot_vector3 x = api->godot_variant_as_vector3(v);
  for (int i = 0; i < 3; ++i) out[i] = api->godot_vector3_get_axis(&x, i);
}

/* throw_ball(position: Vector3, velocity: Vector3) -> int: a ball Flinch flies (its index for
 * ball_position), or -1 when it cannot be thrown (the error says why). */
static godot_variant world_throw_ball(godot_object* instance, void* method_data, void* user_data,
                                      int argc, godot_variant** argv) {
  world* w = user_data;
  godot_variant out;
  int64_t index = -1;
  (void)instance, (void)method_data;
  if (argc < 2) {
    print_error("FlinchWorld", "throw_ball(position, velocity) takes two Vector3");
  } else if (world_start(w) && w->ball_count < kMaxBalls) {
    flinch_threat_def def = flinch_default_threat_def();
    flinch_threat threat;
    flinch_result r;
    vector3_to_floats(argv[0], def.position);
    vector3_to_floats(argv[1], def.velocity);
    if ((r = flinch_threat_spawn(w->world, &def, &threat)) == FLINCH_OK) {
      w->balls[w->ball_count] = threat;
      index = w->ball_count++;
    } else {
      print_flinch_error("FlinchWorld", w->ctx, "throw_ball", r);
    }
  } else if (w->ball_count >= kMaxBalls) {
    print_error("FlinchWorld", "throw_ball: 64 balls thrown already");
  }
  api->godot_variant_new_int(&out, index);
  return out;
}

/* ball_position(index: int) -> Vector3: where a thrown ball is now (Vector3.ZERO for none). */
static godot_variant world_ball_position(godot_object* instance, void* method_data, void* user_data,
                                         int argc, godot_variant** argv) {
  world* w = user_data;
  godot_variant out;
  godot_vector3 at;
  const int64_t index = argc > 0 ? api->godot_variant_as_int(argv[0]) : -1;
  flinch_threat_state state;
  (void)instance, (void)method_data;
  api->godot_vector3_new(&at, 0.0f, 0.0f, 0.0f);
  if (index >= 0 && index < w->ball_count &&
      flinch_threat_get_state(w->world, w->balls[index], &state) == FLINCH_OK) {
    api->godot_vector3_new(&at, state.position[0], state.position[1], state.position[2]);
  }
  api->godot_variant_new_vector3(&out, &at);
  return out;
}

static godot_variant world_is_ready(godot_object* instance, void* method_data, void* user_data,
                                    int argc, godot_variant** argv) {
  godot_variant out;
  (void)instance, (void)method_data, (void)argc, (void)argv;
  api->godot_variant_new_bool(&out, world_start(user_data));
  return out;
}

/* ---- RigidBody threats: the game's physics flies the ball, Flinch sees it coming ----------- */

static godot_object* character_root(character* c);

/* The Variant a method returns, called by name (for returns a ptrcall cannot hold, as Ref). */
static godot_variant call_method(godot_object* object, godot_method_bind* method) {
  godot_variant_call_error error;
  return api->godot_method_bind_call(method, object, NULL, 0, &error);
}

static void vector3_to_array(const godot_vector3* v, float out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = api->godot_vector3_get_axis(v, i);
}

static void body_state(godot_object* body, float position[3], float velocity[3]) {
  godot_transform t = global_transform(body);
  godot_vector3 origin = api->godot_transform_get_origin(&t), v;
  api->godot_method_bind_ptrcall(mb.linear_velocity, body, NULL, &v);
  vector3_to_array(&origin, position);
  vector3_to_array(&v, velocity);
}

/* The radius of the body's first SphereShape child, or 0 when it has none. */
static float body_sphere_radius(godot_object* body) {
  int64_t count = 0;
  float radius = 0.0f;
  api->godot_method_bind_ptrcall(mb.child_count, body, NULL, &count);
  for (int64_t i = 0; i < count && radius == 0.0f; ++i) {
    godot_object* child = NULL;
    const void* args[1] = {&i};
    api->godot_method_bind_ptrcall(mb.child, body, args, &child);
    if (child == NULL || !object_is_class(child, "CollisionShape")) continue;
    {
      godot_variant shape_variant = call_method(child, mb.shape);
      godot_object* shape = api->godot_variant_as_object(&shape_variant);
      if (shape != NULL && object_is_class(shape, "SphereShape")) {
        double r = 0.0;
        api->godot_method_bind_ptrcall(mb.sphere_radius, shape, NULL, &r);
        radius = (float)r;
      }
      api->godot_variant_destroy(&shape_variant);
    }
  }
  return radius;
}

/* The index in the world of the character whose nodes hold `node` (its skeleton's subtree, or
 * its root's), or -1. */
static int character_holding(world* w, godot_object* node) {
  for (godot_object* n = node; n != NULL; n = node_parent(n)) {
    for (int i = 0; i < w->character_count; ++i) {
      character* c = w->characters[i];
      if (c->handle.generation != 0 && (n == c->skeleton || n == character_root(c))) return i;
    }
  }
  return -1;
}

/* Where bone b is in the world, as the skeleton shows it (with Flinch's overrides). */
static void bone_world_origin(character* c, uint32_t b, float out[3]) {
  godot_transform s = global_transform(c->skeleton), pose;
  int64_t index = b;
  const void* args[1] = {&index};
  godot_vector3 local, at;
  api->godot_method_bind_ptrcall(mb.bone_global_pose, c->skeleton, args, &pose);
  local = api->godot_transform_get_origin(&pose);
  at = api->godot_transform_xform_vector3(&s, &local);
  vector3_to_array(&at, out);
}

/* The skeleton bone nearest a point in the world. */
static uint32_t nearest_bone(character* c, const float point[3]) {
  uint32_t best = 0;
  float best_distance = 1e30f;
  for (uint32_t b = 0; b < c->bone_count; ++b) {
    float at[3], d = 0.0f;
    bone_world_origin(c, b, at);
    for (int k = 0; k < 3; ++k) d += (at[k] - point[k]) * (at[k] - point[k]);
    if (d < best_distance) best_distance = d, best = b;
  }
  return best;
}

/* A ball's contact with character c, reported: the impulse is what the contact took from the
 * ball since the last frame, the point the ball's surface toward the nearest bone. */
static void report_body_hit(world* w, const tracked_body* t, character* c, const float position[3],
                            const float velocity[3]) {
  float impulse[3], point[3], toward[3], length = 0.0f;
  const uint32_t bone = nearest_bone(c, position);
  bone_world_origin(c, bone, toward);
  for (int a = 0; a < 3; ++a) {
    impulse[a] = t->mass * (t->last_velocity[a] - velocity[a]);
    toward[a] -= position[a];
    length += toward[a] * toward[a];
  }
  length = sqrtf(length);
  for (int a = 0; a < 3; ++a) {
    point[a] = position[a] + (length > 1e-6f ? toward[a] / length * t->radius : 0.0f);
  }
  if (flinch_character_report_threat_hit(w->world, c->handle, t->threat, bone, point, impulse) !=
      FLINCH_OK) {
    print_error("FlinchWorld", flinch_context_last_error(w->ctx));
  }
}

/* Reports the contacts the game's physics found between a ball and characters' colliders, once
 * per contact (a bit per character while they touch). */
static void report_body_contacts(world* w, tracked_body* t, godot_object* body,
                                 const float position[3], const float velocity[3]) {
  godot_variant colliders_variant = call_method(body, mb.colliding_bodies);
  godot_array colliders = api->godot_variant_as_array(&colliders_variant);
  const godot_int count = api->godot_array_size(&colliders);
  uint64_t touching = 0;
  for (godot_int i = 0; i < count; ++i) {
    godot_variant item = api->godot_array_get(&colliders, i);
    godot_object* collider = api->godot_variant_as_object(&item);
    const int k = collider != NULL ? character_holding(w, collider) : -1;
    api->godot_variant_destroy(&item);
    if (k < 0 || (touching & ((uint64_t)1 << k))) continue;
    touching |= (uint64_t)1 << k;
    if (!(t->touching & ((uint64_t)1 << k))) {
      report_body_hit(w, t, w->characters[k], position, velocity);
    }
  }
  t->touching = touching;
  api->godot_array_destroy(&colliders);
  api->godot_variant_destroy(&colliders_variant);
}

/* Hands Flinch every tracked body's state and contacts; forgets the bodies that were freed. */
static void update_tracked_bodies(world* w) {
  for (int i = 0; i < w->body_count;) {
    tracked_body* t = &w->bodies[i];
    /* NULL once the body is freed: the id is never reused for another object. */
    godot_object* body = core12->godot_instance_from_id((godot_int)t->instance_id);
    float position[3], velocity[3];
    if (body == NULL) {
      TIMED(flinch_threat_destroy(w->world, t->threat));
      *t = w->bodies[--w->body_count];
      continue;
    }
    body_state(body, position, velocity);
    report_body_contacts(w, t, body, position, velocity);
    if (TIMED(flinch_threat_update(w->world, t->threat, position, velocity)) != FLINCH_OK) {
      print_error("FlinchWorld", flinch_context_last_error(w->ctx));
    }
    memcpy(t->last_velocity, velocity, sizeof t->last_velocity);
    ++i;
  }
}

/* The downward pull Godot's physics gives a body: the project's 3D gravity (a Vector3 area
 * default of 9.8 m/s² down unless the project says otherwise) times its gravity scale. */
static float body_gravity(godot_object* body) {
  godot_object* settings = api->godot_global_get_singleton("ProjectSettings");
  godot_variant name = string_variant("physics/3d/default_gravity"), value;
  const godot_variant* args[1] = {&name};
  godot_variant_call_error error;
  double scale = 1.0, gravity = 9.8;
  value = api->godot_method_bind_call(mb.get_setting, settings, args, 1, &error);
  if (error.error == GODOT_CALL_ERROR_CALL_OK &&
      (api->godot_variant_get_type(&value) == GODOT_VARIANT_TYPE_REAL ||
       api->godot_variant_get_type(&value) == GODOT_VARIANT_TYPE_INT)) {
    gravity = api->godot_variant_as_real(&value);
  }
  api->godot_variant_destroy(&value);
  api->godot_variant_destroy(&name);
  api->godot_method_bind_ptrcall(mb.gravity_scale, body, NULL, &scale);
  return (float)(gravity * scale);
}

/* Spawns the Flinch threat of a body and keeps it; 0 after a Godot error naming what failed. */
static int start_tracking(world* w, godot_object* body, const godot_variant* kind) {
  tracked_body t;
  flinch_threat_def def = flinch_default_threat_def();
  flinch_result r;
  double mass = 0.0;
  memset(&t, 0, sizeof t);
  api->godot_method_bind_ptrcall(mb.instance_id, body, NULL, &t.instance_id);
  for (int i = 0; i < w->body_count; ++i) {
    if (w->bodies[i].instance_id == t.instance_id) return 1; /* tracked already */
  }
  body_state(body, def.position, def.velocity);
  api->godot_method_bind_ptrcall(mb.mass, body, NULL, &mass);
  def.mass = (float)mass;
  def.radius = body_sphere_radius(body);
  if (def.radius <= 0.0f) {
    api->godot_print_warning(
        "Flinch: FlinchWorld: track_body: the body has no SphereShape child; "
        "Flinch sees it as a ball of 0.11 m",
        "FlinchWorld", __FILE__, __LINE__);
    def.radius = 0.11f;
  }
  if ((r = flinch_threat_spawn_hosted(w->world, &def, FLINCH_CONTACT_BY_HOST, &t.threat)) !=
      FLINCH_OK) {
    print_flinch_error("FlinchWorld", w->ctx, "track_body", r);
    return 0;
  }
  if ((r = flinch_threat_set_gravity(w->world, t.threat, body_gravity(body))) != FLINCH_OK) {
    print_flinch_error("FlinchWorld", w->ctx, "track_body's gravity", r);
    flinch_threat_destroy(w->world, t.threat);
    return 0;
  }
  if (kind != NULL && api->godot_variant_get_type(kind) == GODOT_VARIANT_TYPE_STRING) {
    godot_string name = api->godot_variant_as_string(kind);
    char text[128];
    string_to_utf8(&name, text, sizeof text);
    api->godot_string_destroy(&name);
    if (text[0] != '\0' && (r = flinch_threat_set_kind(w->world, t.threat, text)) != FLINCH_OK) {
      print_flinch_error("FlinchWorld", w->ctx, "track_body's kind", r);
      flinch_threat_destroy(w->world, t.threat);
      return 0;
    }
  }
  {
    /* The game's physics reports the body's contacts only when asked to. */
    godot_bool yes = 1;
    int64_t reported = 0;
    const void* monitor_args[1] = {&yes};
    api->godot_method_bind_ptrcall(mb.set_contact_monitor, body, monitor_args, NULL);
    api->godot_method_bind_ptrcall(mb.get_max_contacts, body, NULL, &reported);
    if (reported < 4) {
      const void* reported_args[1] = {&reported};
      reported = 4;
      api->godot_method_bind_ptrcall(mb.set_max_contacts, body, reported_args, NULL);
    }
  }
  t.mass = def.mass;
  t.radius = def.radius;
  memcpy(t.last_velocity, def.velocity, sizeof t.last_velocity);
  w->bodies[w->body_count++] = t;
  return 1;
}

/* track_body(body: RigidBody, kind: String = "") -> bool: the characters anticipate a ball the
 * game's physics flies. Its state goes to Flinch every physics frame and its contacts with a
 * character's colliders (any PhysicsBody under the character's skeleton or root) are reported
 * as hits; it is forgotten when it is freed or untracked. Its radius is its SphereShape's. */
static godot_variant world_track_body(godot_object* instance, void* method_data, void* user_data,
                                      int argc, godot_variant** argv) {
  world* w = user_data;
  godot_object* body = argc > 0 ? api->godot_variant_as_object(argv[0]) : NULL;
  godot_variant out;
  int tracked = 0;
  (void)instance, (void)method_data;
  if (body == NULL || !object_is_class(body, "RigidBody")) {
    print_error("FlinchWorld", "track_body(body, kind) takes a RigidBody");
  } else if (core12 == NULL) {
    print_error("FlinchWorld", "track_body needs Godot 3.2's GDNative core API 1.2");
  } else if (!world_start(w)) {
    /* the world's error is said */
  } else if (w->body_count >= kMaxBalls) {
    print_error("FlinchWorld", "track_body: 64 bodies are tracked already");
  } else {
    tracked = start_tracking(w, body, argc > 1 ? argv[1] : NULL);
  }
  api->godot_variant_new_bool(&out, tracked);
  return out;
}

/* untrack_body(body: RigidBody) -> bool: Flinch forgets the body (false: it was not tracked). */
static godot_variant world_untrack_body(godot_object* instance, void* method_data, void* user_data,
                                        int argc, godot_variant** argv) {
  world* w = user_data;
  godot_object* body = argc > 0 ? api->godot_variant_as_object(argv[0]) : NULL;
  godot_variant out;
  int found = 0;
  (void)instance, (void)method_data;
  if (body != NULL) {
    uint64_t id = 0;
    api->godot_method_bind_ptrcall(mb.instance_id, body, NULL, &id);
    for (int i = 0; i < w->body_count && !found; ++i) {
      if (w->bodies[i].instance_id != id) continue;
      flinch_threat_destroy(w->world, w->bodies[i].threat);
      w->bodies[i] = w->bodies[--w->body_count];
      found = 1;
    }
  }
  api->godot_variant_new_bool(&out, found);
  return out;
}

static void set_string_property(godot_string* target, godot_variant* value) {
  api->godot_string_destroy(target);
  *target = api->godot_variant_as_string(value);
}

static void world_set_library(godot_object* o, void* m, void* user_data, godot_variant* value) {
  (void)o, (void)m;
  set_string_property(&((world*)user_data)->library_path, value);
}
static godot_variant world_get_library(godot_object* o, void* m, void* user_data) {
  godot_variant v;
  (void)o, (void)m;
  api->godot_variant_new_string(&v, &((world*)user_data)->library_path);
  return v;
}
static void world_set_classifier(godot_object* o, void* m, void* user_data, godot_variant* value) {
  (void)o, (void)m;
  set_string_property(&((world*)user_data)->classifier_path, value);
}
static godot_variant world_get_classifier(godot_object* o, void* m, void* user_data) {
  godot_variant v;
  (void)o, (void)m;
  api->godot_variant_new_string(&v, &((world*)user_data)->classifier_path);
  return v;
}
static void world_set_reactions(godot_object* o, void* m, void* user_data, godot_variant* value) {
  (void)o, (void)m;
  set_string_property(&((world*)user_data)->reactions_path, value);
}
static godot_variant world_get_reactions(godot_object* o, void* m, void* user_data) {
  godot_variant v;
  (void)o, (void)m;
  api->godot_variant_new_string(&v, &((world*)user_data)->reactions_path);
  return v;
}

static void world_set_verify_budget(godot_object* o, void* m, void* user_data,
                                    godot_variant* value) {
  (void)o, (void)m;
  ((world*)user_data)->verify_budget_us = api->godot_variant_as_real(value);
}
static godot_variant world_get_verify_budget(godot_object* o, void* m, void* user_data) {
  godot_variant v;
  (void)o, (void)m;
  api->godot_variant_new_real(&v, ((world*)user_data)->verify_budget_us);
  return v;
}

/* ---- FlinchCharacter ---------------------------------------------------------------------- */

static void* character_new(godot_object* instance, void* method_data) {
  character* c = api->godot_alloc(sizeof(character));
  godot_string empty;
  (void)method_data;
  memset(c, 0, sizeof *c);
  c->owner = instance;
  c->follow_animation = 1;
  api->godot_string_new(&empty);
  api->godot_node_path_new(&c->root_path, &empty);
  api->godot_string_destroy(&empty);
  return c;
}

static void character_forget_world(character* c) {
  c->host = NULL;
  c->handle.generation = 0;
}

static void character_free(godot_object* instance, void* method_data, void* user_data) {
  character* c = user_data;
  (void)instance, (void)method_data;
  if (c->host != NULL) {
    world* w = c->host;
    if (c->handle.generation != 0) flinch_character_destroy(w->world, c->handle);
    for (int i = 0; i < w->character_count; ++i) {
      if (w->characters[i] == c) {
        w->characters[i] = w->characters[--w->character_count];
        break;
      }
    }
  }
  api->godot_node_path_destroy(&c->root_path);
  free(c->rest);
  free(c->pose);
  free(c->is_root);
  api->godot_free(c);
}

/* The nearest ancestor that is a FlinchWorld. */
static world* find_world(godot_object* node) {
  for (godot_object* n = node_parent(node); n != NULL; n = node_parent(n)) {
    if (ns11->godot_nativescript_get_type_tag(n) == &world_type_tag) {
      return nsapi->godot_nativescript_get_userdata(n);
    }
  }
  return NULL;
}

static godot_variant character_ready(godot_object* instance, void* method_data, void* user_data,
                                     int argc, godot_variant** argv) {
  character* c = user_data;
  world* w;
  (void)method_data, (void)argc, (void)argv;
  c->skeleton = node_parent(instance);
  if (c->skeleton == NULL || !object_is_class(c->skeleton, "Skeleton")) {
    print_error("FlinchCharacter", "must be the child of a Skeleton; it does nothing");
    c->skeleton = NULL;
    c->failed = 1;
    return nil_variant();
  }
  w = find_world(instance);
  if (w == NULL) {
    print_error("FlinchCharacter", "has no FlinchWorld above it; it does nothing");
    c->failed = 1;
    return nil_variant();
  }
  if (w->character_count >= kMaxCharacters) {
    print_error("FlinchCharacter", "the FlinchWorld has 64 characters already");
    c->failed = 1;
    return nil_variant();
  }
  c->host = w;
  w->characters[w->character_count++] = c;
  return nil_variant();
}

/* The node the game moves: `character_root`, or the skeleton's scene root when it is empty. */
static godot_object* character_root(character* c) {
  godot_string path = api->godot_node_path_as_string(&c->root_path);
  const godot_int length = api->godot_string_length(&path);
  godot_object* root = NULL;
  api->godot_string_destroy(&path);
  if (length > 0) {
    /* A path may name any node, which may go: looked up each time. */
    const void* args[1] = {&c->root_path};
    api->godot_method_bind_ptrcall(mb.get_node, c->owner, args, &root);
    return root;
  }
  /* The topmost Spatial above the skeleton below the world: an ancestor of this node, so it
   * lives as long as this node does. */
  if (c->default_root == NULL) {
    for (godot_object* n = c->skeleton; n != NULL; n = node_parent(n)) {
      if (ns11->godot_nativescript_get_type_tag(n) == &world_type_tag) break;
      if (object_is_class(n, "Spatial")) c->default_root = n;
    }
  }
  return c->default_root;
}

static rigid bone_pose_in_parent(character* c, uint32_t bone) {
  godot_transform pose;
  int64_t index = bone;
  const void* args[1] = {&index};
  api->godot_method_bind_ptrcall(mb.bone_pose, c->skeleton, args, &pose);
  {
    const rigid p = from_godot(&pose);
    return compose(&c->rest[bone], &p);
  }
}

/* Creates the Flinch character from the skeleton; says what failed, once. */
static int character_start(character* c) {
  world* w = c->host;
  flinch_character_def def;
  char** names;
  int32_t* parents;
  godot_object* root;
  flinch_result r;
  if (c->handle.generation != 0) return 1;
  if (c->failed || w == NULL || !w->ready) return 0;
  c->failed = 1;
  root = character_root(c);
  if (root == NULL) {
    print_error("FlinchCharacter", "has no character_root (a Spatial) to take the placement from");
    return 0;
  }
  {
    godot_int count = 0;
    api->godot_method_bind_ptrcall(mb.bone_count, c->skeleton, NULL, &count);
    c->bone_count = (uint32_t)count;
  }
  if (c->bone_count == 0) {
    print_error("FlinchCharacter", "the Skeleton has no bones");
    return 0;
  }
  c->rest = calloc(c->bone_count, sizeof *c->rest);
  c->pose = calloc(c->bone_count, sizeof *c->pose);
  c->is_root = calloc(c->bone_count, 1);
  names = calloc(c->bone_count, sizeof *names);
  parents = calloc(c->bone_count, sizeof *parents);
  if (c->rest == NULL || c->pose == NULL || c->is_root == NULL || names == NULL ||
      parents == NULL) {
    free(names), free(parents);
    print_error("FlinchCharacter", "out of memory");
    return 0;
  }
  {
    godot_transform s = global_transform(c->skeleton), p = global_transform(root);
    const rigid skeleton = from_godot(&s), placed = from_godot(&p);
    const rigid placement = placement_of(&placed);
    const rigid to_character = inverse(&placement);
    c->skeleton_in_character = compose(&to_character, &skeleton);
  }
  for (uint32_t b = 0; b < c->bone_count; ++b) {
    int64_t index = b;
    const void* args[1] = {&index};
    godot_string name;
    godot_transform rest;
    int64_t parent = -1;
    char text[256];
    api->godot_string_new(&name); /* a ptrcall assigns to the String it returns into */
    api->godot_method_bind_ptrcall(mb.bone_name, c->skeleton, args, &name);
    string_to_utf8(&name, text, sizeof text);
    api->godot_string_destroy(&name);
    names[b] = malloc(strlen(text) + 1);
    if (names[b] != NULL) strcpy(names[b], text);
    api->godot_method_bind_ptrcall(mb.bone_parent, c->skeleton, args, &parent);
    parents[b] = (int32_t)parent;
    c->is_root[b] = parent < 0;
    api->godot_method_bind_ptrcall(mb.bone_rest, c->skeleton, args, &rest);
    c->rest[b] = from_godot(&rest);
    {
      const rigid bind = parent < 0 ? compose(&c->skeleton_in_character, &c->rest[b]) : c->rest[b];
      c->pose[b] = to_flinch(&bind);
    }
  }
  def = flinch_default_character_def();
  def.library = w->library;
  def.classifier = w->classifier;
  def.joint_count = c->bone_count;
  def.joint_names = (const char* const*)names;
  def.joint_parents = parents;
  def.bind_pose = c->pose;
  {
    godot_transform p = global_transform(root);
    const rigid placed = from_godot(&p);
    const rigid placement = placement_of(&placed);
    def.position[0] = placement.t[0], def.position[1] = 0.0f, def.position[2] = placement.t[2];
    def.yaw = 2.0f * atan2f(placement.q[1], placement.q[3]);
  }
  r = flinch_character_create(w->world, &def, &c->handle);
  for (uint32_t b = 0; b < c->bone_count; ++b) free(names[b]);
  free(names), free(parents);
  if (r != FLINCH_OK) {
    print_flinch_error("FlinchCharacter", w->ctx, "creating the character from the Skeleton", r);
    return 0;
  }
  /* The world's hit reactions, if it has any. A library that does not fit the character is
   * said, naming the file, and the character goes on without reactions. */
  if (w->reactions.generation != 0 &&
      (r = flinch_character_set_reactions(w->world, c->handle, w->reactions)) != FLINCH_OK) {
    char path[kPathBytes], what[kPathBytes + 100];
    string_to_utf8(&w->reactions_path, path, sizeof path);
    snprintf(what, sizeof what, "setting the hit reactions '%s' (property 'reactions')", path);
    print_flinch_error("FlinchCharacter", w->ctx, what, r);
  }
  c->failed = 0;
  return 1;
}

static void set_base_pose(character* c);

static void character_before_step(character* c) {
  world* w = c->host;
  godot_object* root = character_root(c);
  if (root == NULL) return;
  {
    godot_transform p = global_transform(root);
    const rigid placed = from_godot(&p);
    const rigid placement = placement_of(&placed);
    const flinch_transform f = to_flinch(&placement);
    TIMED(flinch_character_set_placement(w->world, c->handle, &f));
  }
  if (c->follow_animation != c->following) {
    /* The base pose is set first: following the host needs one. */
    if (c->follow_animation) set_base_pose(c);
    c->following = c->follow_animation;
    TIMED(flinch_character_set_animation_source(
        w->world, c->handle,
        c->following ? FLINCH_ANIMATION_HOST_POSE : FLINCH_ANIMATION_FLINCH_IDLE));
    return;
  }
  if (c->follow_animation) set_base_pose(c);
}

/* The skeleton's animated pose as the host's base pose. */
static void set_base_pose(character* c) {
  world* w = c->host;
  for (uint32_t b = 0; b < c->bone_count; ++b) {
    const rigid local = bone_pose_in_parent(c, b);
    /* A root is in the skeleton's frame; Flinch's is the placement's. */
    const rigid in_character = c->is_root[b] ? compose(&c->skeleton_in_character, &local) : local;
    c->pose[b] = to_flinch(&in_character);
  }
  if (TIMED(flinch_character_set_base_pose(w->world, c->handle, c->pose, c->bone_count)) !=
      FLINCH_OK) {
    print_error("FlinchCharacter", flinch_context_last_error(w->ctx));
  }
}

/* While Flinch acts its motion owns the placement (a step aside, a stagger): the node the game
 * moves goes there, as root motion moves it, keeping its height and tilt above its placement.
 * Back in the idle, the game moves it on from there. */
static void follow_flinch_placement(character* c, const flinch_transform* placement_f) {
  godot_object* root = character_root(c);
  if (root == NULL) return;
  {
    godot_transform g = global_transform(root);
    const rigid node = from_godot(&g);
    const rigid placement_now = placement_of(&node);
    const rigid flinch_placement = from_flinch(placement_f);
    const rigid from_placement = inverse(&placement_now);
    const rigid above = compose(&from_placement, &node);
    const rigid moved = compose(&flinch_placement, &above);
    godot_transform t = to_godot(&moved);
    const void* args[1] = {&t};
    api->godot_method_bind_ptrcall(mb.set_global_transform, root, args, NULL);
  }
}

/* Shows Flinch's pose through the skeleton's global pose overrides, unless the character is
 * idle on the animation's own pose (the pass-through: the animation shows itself). */
static void character_after_step(character* c) {
  world* w = c->host;
  flinch_character_state state = FLINCH_CHARACTER_IDLE;
  flinch_transform placement_f;
  TIMED(flinch_character_get_state(w->world, c->handle, &state));
  if (state == FLINCH_CHARACTER_IDLE && c->follow_animation) {
    if (c->showing) {
      api->godot_method_bind_ptrcall(mb.clear_overrides, c->skeleton, NULL, NULL);
      c->showing = 0;
    }
    return;
  }
  if (TIMED(flinch_character_get_pose(w->world, c->handle, FLINCH_POSE_MODEL, c->pose,
                                      c->bone_count, NULL)) != FLINCH_OK ||
      TIMED(flinch_character_get_placement(w->world, c->handle, &placement_f)) != FLINCH_OK) {
    return;
  }
  follow_flinch_placement(c, &placement_f);
  {
    /* Skeleton space = the skeleton in the world, undone; the pose is in Flinch's placement. */
    godot_transform s = global_transform(c->skeleton);
    const rigid skeleton = from_godot(&s);
    const rigid placement = from_flinch(&placement_f);
    const rigid from_world = inverse(&skeleton);
    const rigid to_skeleton = compose(&from_world, &placement);
    double amount = 1.0;
    godot_bool persistent = 1;
    for (uint32_t b = 0; b < c->bone_count; ++b) {
      const rigid model = from_flinch(&c->pose[b]);
      const rigid in_skeleton = compose(&to_skeleton, &model);
      godot_transform t = to_godot(&in_skeleton);
      int64_t index = b;
      const void* args[4] = {&index, &t, &amount, &persistent};
      api->godot_method_bind_ptrcall(mb.set_override, c->skeleton, args, NULL);
    }
    c->showing = 1;
  }
}

static void emit(character* c, const char* signal, int argc, godot_variant* args) {
  godot_variant name;
  godot_string s;
  const godot_variant* all[4];
  godot_variant_call_error error;
  godot_variant result;
  api->godot_string_new(&s);
  api->godot_string_parse_utf8(&s, signal);
  api->godot_variant_new_string(&name, &s);
  all[0] = &name;
  for (int i = 0; i < argc && i < 3; ++i) all[i + 1] = &args[i];
  result = api->godot_method_bind_call(mb.emit_signal, c->owner, all, argc + 1, &error);
  api->godot_variant_destroy(&result);
  api->godot_variant_destroy(&name);
  api->godot_string_destroy(&s);
}

static void character_event(character* c, const flinch_event* e) {
  godot_variant args[3];
  int argc = 0;
  const char* signal = NULL;
  switch (e->type) {
    case FLINCH_EVENT_THREAT_RECOGNISED:
    case FLINCH_EVENT_THREAT_KIND_UNKNOWN:
      signal = "threat_recognised";
      args[argc++] = string_variant(e->clip_name);
      args[argc++] = string_variant(e->segment_name);
      break;
    case FLINCH_EVENT_ANTICIPATION_STARTED:
      signal = "anticipation_started";
      args[argc++] = string_variant(e->clip_name);
      args[argc++] = string_variant(e->segment_name);
      break;
    case FLINCH_EVENT_CONTACT: /* once per response, when it ends: the damage it took */
      signal = "contact";
      args[argc++] = string_variant(e->segment_name);
      api->godot_variant_new_real(&args[argc++], e->damage);
      break;
    case FLINCH_EVENT_HOST_HIT: /* the game's physics reported a hit (track_body's contacts) */
      signal = "host_hit";
      args[argc++] = string_variant(e->segment_name);
      break;
    case FLINCH_EVENT_RECOVERED:
      signal = "recovered";
      break;
    case FLINCH_EVENT_KNOCKED_DOWN: /* it lies passive until get_up() */
      signal = "knocked_down";
      args[argc++] = string_variant(e->segment_name);
      break;
    case FLINCH_EVENT_REACTION: /* the world's reactions: the clip it plays after a hit */
      signal = "reacted";
      args[argc++] = string_variant(e->clip_name);
      args[argc++] = string_variant(e->segment_name);
      break;
    default:
      return;
  }
  emit(c, signal, argc, args);
  for (int i = 0; i < argc; ++i) api->godot_variant_destroy(&args[i]);
}

static godot_variant character_state(godot_object* instance, void* method_data, void* user_data,
                                     int argc, godot_variant** argv) {
  character* c = user_data;
  godot_variant out;
  flinch_character_state state = FLINCH_CHARACTER_IDLE;
  (void)instance, (void)method_data, (void)argc, (void)argv;
  if (c->host != NULL && c->handle.generation != 0) {
    flinch_character_get_state(c->host->world, c->handle, &state);
  }
  api->godot_variant_new_int(&out, c->handle.generation != 0 ? (int64_t)state : -1);
  return out;
}

/* get_up(): a knocked-down character stands again where it lies (no get-up motion: the pose
 * blends back to the animation). True when it was down. */
static godot_variant character_get_up(godot_object* instance, void* method_data, void* user_data,
                                      int argc, godot_variant** argv) {
  character* c = user_data;
  godot_variant out;
  bool stood = false;
  (void)instance, (void)method_data, (void)argc, (void)argv;
  if (c->host != NULL && c->handle.generation != 0) {
    stood = flinch_character_get_up(c->host->world, c->handle) == FLINCH_OK;
  }
  api->godot_variant_new_bool(&out, stood);
  return out;
}

static void character_set_root(godot_object* o, void* m, void* user_data, godot_variant* value) {
  character* c = user_data;
  (void)o, (void)m;
  api->godot_node_path_destroy(&c->root_path);
  c->root_path = api->godot_variant_as_node_path(value);
}
static godot_variant character_get_root(godot_object* o, void* m, void* user_data) {
  godot_variant v;
  (void)o, (void)m;
  api->godot_variant_new_node_path(&v, &((character*)user_data)->root_path);
  return v;
}
static void character_set_follow(godot_object* o, void* m, void* user_data, godot_variant* value) {
  (void)o, (void)m;
  ((character*)user_data)->follow_animation = api->godot_variant_as_bool(value);
}
static godot_variant character_get_follow(godot_object* o, void* m, void* user_data) {
  godot_variant v;
  (void)o, (void)m;
  api->godot_variant_new_bool(&v, ((character*)user_data)->follow_animation);
  return v;
}

/* ---- registration ------------------------------------------------------------------------- */

FLINCH_GODOT_ENTRY void godot_gdnative_init(godot_gdnative_init_options* options) {
  api = options->api_struct;
  for (const godot_gdnative_api_struct* next = api->next; next != NULL; next = next->next) {
    if (next->version.major == 1 && next->version.minor == 2) {
      core12 = (const godot_gdnative_core_1_2_api_struct*)next;
    }
  }
  for (unsigned i = 0; i < api->num_extensions; ++i) {
    if (api->extensions[i]->type == GDNATIVE_EXT_NATIVESCRIPT) {
      nsapi = (const godot_gdnative_ext_nativescript_api_struct*)api->extensions[i];
      for (const godot_gdnative_api_struct* next = nsapi->next; next != NULL; next = next->next) {
        if (next->version.major == 1 && next->version.minor == 1) {
          ns11 = (const godot_gdnative_ext_nativescript_1_1_api_struct*)next;
        }
      }
    }
  }
}

FLINCH_GODOT_ENTRY void godot_gdnative_terminate(godot_gdnative_terminate_options* options) {
  (void)options;
  api = NULL;
  nsapi = NULL;
  ns11 = NULL;
}

static void add_method(void* handle, const char* class_name, const char* name,
                       godot_variant (*fn)(godot_object*, void*, void*, int, godot_variant**)) {
  godot_instance_method method = {NULL, NULL, NULL};
  godot_method_attributes attributes = {GODOT_METHOD_RPC_MODE_DISABLED};
  method.method = fn;
  nsapi->godot_nativescript_register_method(handle, class_name, name, attributes, method);
}

static void add_property(void* handle, const char* class_name, const char* name,
                         godot_variant_type type, godot_variant default_value,
                         void (*set)(godot_object*, void*, void*, godot_variant*),
                         godot_variant (*get)(godot_object*, void*, void*)) {
  godot_property_attributes attributes;
  godot_property_set_func setter = {NULL, NULL, NULL};
  godot_property_get_func getter = {NULL, NULL, NULL};
  memset(&attributes, 0, sizeof attributes);
  attributes.rset_type = GODOT_METHOD_RPC_MODE_DISABLED;
  attributes.type = type;
  attributes.hint =
      type == GODOT_VARIANT_TYPE_STRING ? GODOT_PROPERTY_HINT_FILE : GODOT_PROPERTY_HINT_NONE;
  api->godot_string_new(&attributes.hint_string);
  attributes.usage = GODOT_PROPERTY_USAGE_DEFAULT;
  attributes.default_value = default_value;
  setter.set_func = set;
  getter.get_func = get;
  nsapi->godot_nativescript_register_property(handle, class_name, name, &attributes, setter,
                                              getter);
  api->godot_string_destroy(&attributes.hint_string);
}

static void add_signal(void* handle, const char* name, int argc, const char* const* arg_names,
                       const godot_variant_type* types) {
  godot_signal signal;
  godot_signal_argument args[3];
  memset(&signal, 0, sizeof signal);
  memset(args, 0, sizeof args);
  api->godot_string_new(&signal.name);
  api->godot_string_parse_utf8(&signal.name, name);
  for (int i = 0; i < argc; ++i) {
    api->godot_string_new(&args[i].name);
    api->godot_string_parse_utf8(&args[i].name, arg_names[i]);
    args[i].type = types[i];
    api->godot_string_new(&args[i].hint_string);
    api->godot_variant_new_nil(&args[i].default_value);
  }
  signal.num_args = argc;
  signal.args = args;
  nsapi->godot_nativescript_register_signal(handle, "FlinchCharacter", &signal);
  for (int i = 0; i < argc; ++i) {
    api->godot_string_destroy(&args[i].name);
    api->godot_string_destroy(&args[i].hint_string);
  }
  api->godot_string_destroy(&signal.name);
}

FLINCH_GODOT_ENTRY void godot_nativescript_init(void* handle) {
  godot_instance_create_func create = {NULL, NULL, NULL};
  godot_instance_destroy_func destroy = {NULL, NULL, NULL};
  godot_variant empty_string = string_variant("");
  godot_variant yes;
  godot_string empty;
  godot_node_path empty_path;
  godot_variant no_path;
  bind_methods();

  create.create_func = world_new;
  destroy.destroy_func = world_free;
  nsapi->godot_nativescript_register_class(handle, "FlinchWorld", "Node", create, destroy);
  ns11->godot_nativescript_set_type_tag(handle, "FlinchWorld", &world_type_tag);
  add_method(handle, "FlinchWorld", "_physics_process", world_physics_process);
  add_method(handle, "FlinchWorld", "throw_ball", world_throw_ball);
  add_method(handle, "FlinchWorld", "ball_position", world_ball_position);
  add_method(handle, "FlinchWorld", "is_ready", world_is_ready);
  add_method(handle, "FlinchWorld", "track_body", world_track_body);
  add_method(handle, "FlinchWorld", "untrack_body", world_untrack_body);
  add_method(handle, "FlinchWorld", "timing", world_timing);
  add_property(handle, "FlinchWorld", "library", GODOT_VARIANT_TYPE_STRING, empty_string,
               world_set_library, world_get_library);
  add_property(handle, "FlinchWorld", "classifier", GODOT_VARIANT_TYPE_STRING, empty_string,
               world_set_classifier, world_get_classifier);
  add_property(handle, "FlinchWorld", "reactions", GODOT_VARIANT_TYPE_STRING, empty_string,
               world_set_reactions, world_get_reactions);
  {
    godot_variant budget;
    api->godot_variant_new_real(&budget, flinch_default_world_def().verify_budget_us);
    add_property(handle, "FlinchWorld", "verify_budget_us", GODOT_VARIANT_TYPE_REAL, budget,
                 world_set_verify_budget, world_get_verify_budget);
  }

  create.create_func = character_new;
  destroy.destroy_func = character_free;
  nsapi->godot_nativescript_register_class(handle, "FlinchCharacter", "Node", create, destroy);
  add_method(handle, "FlinchCharacter", "_ready", character_ready);
  add_method(handle, "FlinchCharacter", "state", character_state);
  add_method(handle, "FlinchCharacter", "get_up", character_get_up);
  api->godot_string_new(&empty);
  api->godot_node_path_new(&empty_path, &empty);
  api->godot_variant_new_node_path(&no_path, &empty_path);
  add_property(handle, "FlinchCharacter", "character_root", GODOT_VARIANT_TYPE_NODE_PATH, no_path,
               character_set_root, character_get_root);
  api->godot_variant_new_bool(&yes, 1);
  add_property(handle, "FlinchCharacter", "follow_animation", GODOT_VARIANT_TYPE_BOOL, yes,
               character_set_follow, character_get_follow);
  {
    static const char* const two_names[] = {"clip", "segment"};
    static const char* const contact_names[] = {"segment", "damage"};
    static const char* const segment_name[] = {"segment"};
    const godot_variant_type strings[] = {GODOT_VARIANT_TYPE_STRING, GODOT_VARIANT_TYPE_STRING};
    const godot_variant_type contact_types[] = {GODOT_VARIANT_TYPE_STRING, GODOT_VARIANT_TYPE_REAL};
    add_signal(handle, "threat_recognised", 2, two_names, strings);
    add_signal(handle, "anticipation_started", 2, two_names, strings);
    add_signal(handle, "contact", 2, contact_names, contact_types);
    add_signal(handle, "host_hit", 1, segment_name, strings);
    add_signal(handle, "recovered", 0, NULL, NULL);
    add_signal(handle, "knocked_down", 1, segment_name, strings);
    add_signal(handle, "reacted", 2, two_names, strings);
  }
  api->godot_variant_destroy(&no_path);
  api->godot_node_path_destroy(&empty_path);
  api->godot_string_destroy(&empty);
  api->godot_variant_destroy(&empty_string);
  api->godot_variant_destroy(&yes);
}
