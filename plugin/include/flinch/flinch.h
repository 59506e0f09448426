/* SPDX-License-Identifier: MIT */
/**
 * @file flinch.h
 * The Flinch C ABI: the only header a host engine includes. It is C99, self-contained, and
 * compiles as C and as C++.
 *
 * Shape of the API (after Box2D v3 and Steam Audio):
 * - Objects are reached through handles: small structs holding an index and a generation, never
 *   pointers. A destroyed, stale or never-created handle is refused with
 *   FLINCH_ERROR_INVALID_HANDLE; it can never reach freed memory. A zero-initialised handle is the
 *   null handle and is always invalid (generation 0 is never handed out).
 * - Objects are created from definition structs. Always start from the flinch_default_xxx_def()
 *   function and change the fields you need: each def has a hidden field that the default
 *   function sets and the create function checks, so an uninitialised def is refused with
 *   FLINCH_ERROR_UNINITIALIZED_DEF.
 * - Every fallible function returns a flinch_result. On failure the context records a message
 *   naming what was wrong (flinch_context_last_error) and sends it to the context's log callback.
 *   No C++ exception ever crosses this boundary.
 * - The host's allocator and log callbacks belong to a context, not to a global, so two plugins
 *   in one process never fight over them.
 *
 * Thread safety:
 * - A context and every object it owns (libraries, classifiers, worlds, and the characters and
 *   threats of its worlds) may be used from one thread at a time; the host serialises calls on
 *   one context (destroying it included). A call on a world, character or threat is a call on
 *   the world's context: two worlds of one context must not be stepped on two threads at once.
 * - Different contexts may be used from different threads concurrently; give each thread its own
 *   context (and its own library and classifier) to step worlds in parallel.
 * - The process-wide table that maps context handles to contexts is protected by a mutex, and
 *   handle generations come from one atomic counter, so creating and destroying contexts (and
 *   objects in different contexts) on several threads at once is safe.
 * - Callbacks (log, alloc, free) run on the thread that made the call into Flinch.
 * - Flinch starts no thread of its own. The tests that run contexts and worlds on several threads
 *   at once run under ThreadSanitizer in CI (./flinch.sh tsan).
 * - Bullet: from the first world on, Flinch routes Bullet's allocations through Bullet's
 *   process-wide hook (btAlignedAllocSetCustomAligned) into an arena per physics world, and each
 *   arena takes its memory from the allocator of the context whose call built it: two contexts
 *   with two allocators each get their own Bullet memory, side by side. A host that links the
 *   same shared Bullet library must not install its own Bullet allocator; Bullet objects the
 *   host makes itself still work, on the C heap.
 *
 * Axes and units: a world declares the host's convention (flinch_world_def.axes). Every position,
 * velocity, impulse, length and rotation passed to or returned by a world, character or threat
 * function is in that convention; Flinch converts at the boundary. Inside, Flinch works in metres,
 * seconds, kilograms and radians, right-handed, +Y up, the ground at y = 0.
 *
 * Ownership: a context owns its libraries, classifiers and worlds; a world owns its characters
 * and threats. Destroying an owner destroys what it owns. A library or classifier that characters
 * use cannot be destroyed (FLINCH_ERROR_INVALID_ARGUMENT): destroy the characters first.
 *
 * Strings returned by Flinch are UTF-8 and NUL-terminated; Flinch owns them. Each function says
 * how long its string stays valid.
 */
#ifndef FLINCH_FLINCH_H_
#define FLINCH_FLINCH_H_

#include <stddef.h>
#include <stdint.h>

/**
 * FLINCH_API marks the exported functions. CMake defines FLINCH_BUILDING_LIBRARY while building
 * libflinch itself; hosts leave it undefined. Predefine FLINCH_API to override both choices
 * (for instance to an empty value when linking Flinch statically on Windows).
 */
#ifndef FLINCH_API
#if defined(_WIN32)
#if defined(FLINCH_BUILDING_LIBRARY)
#define FLINCH_API __declspec(dllexport)
#else
#define FLINCH_API __declspec(dllimport)
#endif
#elif defined(FLINCH_BUILDING_LIBRARY) && defined(__GNUC__)
#define FLINCH_API __attribute__((visibility("default")))
#else
#define FLINCH_API
#endif
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------------
 * Versions
 * ------------------------------------------------------------------------------------------- */

/** Major API version: a change here breaks source or binary compatibility. */
#define FLINCH_API_VERSION_MAJOR 0
/** Minor API version: grows when functions or def fields are added at the end. */
#define FLINCH_API_VERSION_MINOR 7
/**
 * The API version this header describes, (major << 16) | minor. Pass it in
 * flinch_context_def.api_version (flinch_default_context_def does). A library accepts a caller
 * with the same major version and a minor version lower than or equal to its own.
 */
#define FLINCH_API_VERSION ((FLINCH_API_VERSION_MAJOR << 16) | FLINCH_API_VERSION_MINOR)

/**
 * The API version that the loaded library implements, in the FLINCH_API_VERSION encoding. It can
 * differ from the FLINCH_API_VERSION the host was compiled with.
 */
FLINCH_API uint32_t flinch_get_version(void);

/**
 * The library's release version as "major.minor.patch", for instance "0.5.0".
 * @return A static string; never NULL.
 */
FLINCH_API const char* flinch_get_version_string(void);

/* ---------------------------------------------------------------------------------------------
 * Results
 * ------------------------------------------------------------------------------------------- */

/** What a call returns. Details of a failure go to the context's last error and log callback. */
typedef enum flinch_result {
  /** Success. */
  FLINCH_OK = 0,
  /** An argument is out of range, NaN, inconsistent with another one, or otherwise invalid. */
  FLINCH_ERROR_INVALID_ARGUMENT,
  /** A required pointer argument (an input or an out-parameter) is NULL. */
  FLINCH_ERROR_NULL_POINTER,
  /** A handle is null, stale (its object was destroyed) or was never created. */
  FLINCH_ERROR_INVALID_HANDLE,
  /** An API version or a data format version that this library does not accept. */
  FLINCH_ERROR_WRONG_VERSION,
  /** Data (an archive) failed a structural, range or checksum check. */
  FLINCH_ERROR_CORRUPT_DATA,
  /** A caller-supplied buffer is too small; the needed size is reported through an out-param. */
  FLINCH_ERROR_BUFFER_TOO_SMALL,
  /** An allocation failed (the host allocator returned NULL) or a fixed table is full. */
  FLINCH_ERROR_OUT_OF_MEMORY,
  /** A named or indexed item does not exist. */
  FLINCH_ERROR_NOT_FOUND,
  /** A def struct was not initialised by its flinch_default_xxx_def() function. */
  FLINCH_ERROR_UNINITIALIZED_DEF,
  /** A bug inside Flinch (an unexpected exception was caught at the boundary). */
  FLINCH_ERROR_INTERNAL
} flinch_result;

/**
 * The enumerator's name, for instance "FLINCH_ERROR_INVALID_HANDLE".
 * @return A static string; never NULL ("FLINCH_ERROR_UNKNOWN" for a value outside the enum).
 */
FLINCH_API const char* flinch_result_string(flinch_result result);

/* ---------------------------------------------------------------------------------------------
 * Handles
 * ------------------------------------------------------------------------------------------- */

/**
 * A Flinch context: owns the host's hooks and every object created in it. Treat it as opaque;
 * copy it freely. A zero-initialised value is the null handle.
 */
typedef struct flinch_context {
  uint32_t index;      /**< Internal. Do not interpret. */
  uint32_t generation; /**< Internal. 0 marks the null handle. */
} flinch_context;

/**
 * A clip library loaded into a context. It belongs to the context that loaded it: pass both to
 * every library function. Destroying the context destroys the library. A zero-initialised value
 * is the null handle.
 */
typedef struct flinch_library {
  uint32_t index;      /**< Internal. Do not interpret. */
  uint32_t generation; /**< Internal. 0 marks the null handle. */
} flinch_library;

/**
 * A classifier (the trained action selector of a .fcls archive) loaded into a context. Like a
 * library, it belongs to the context that loaded it. A zero-initialised value is the null handle.
 */
typedef struct flinch_classifier {
  uint32_t index;      /**< Internal. Do not interpret. */
  uint32_t generation; /**< Internal. 0 marks the null handle. */
} flinch_classifier;

/**
 * A world: characters and the threats thrown at them, stepped together. It belongs to the context
 * that created it, and knows it: world functions take the world alone. A zero-initialised value
 * is the null handle.
 */
typedef struct flinch_world {
  uint32_t index;              /**< Internal. Do not interpret. */
  uint32_t generation;         /**< Internal. 0 marks the null handle. */
  uint32_t context_generation; /**< Internal. Do not interpret. */
} flinch_world;

/**
 * A character in a world. Pass it with its world to every character function. Destroying the world
 * destroys it. A zero-initialised value is the null handle.
 */
typedef struct flinch_character {
  uint32_t index;      /**< Internal. Do not interpret. */
  uint32_t generation; /**< Internal. 0 marks the null handle. */
} flinch_character;

/**
 * A threat (a ball) that Flinch flies in a world. Pass it with its world. A destroyed threat's
 * handle is refused (FLINCH_ERROR_INVALID_HANDLE), never reaches another ball (until the same
 * slot of the world has held 65,535 more). Until the host destroys it, a handle stays valid and
 * its slot taken, also once the ball has come to rest (flinch_threat_state.in_flight is 0), so
 * destroy the threats you are done with. A zero-initialised value is the null handle.
 */
typedef struct flinch_threat {
  uint32_t index;      /**< Internal. Do not interpret. */
  uint32_t generation; /**< Internal. 0 marks the null handle. */
} flinch_threat;

/* ---------------------------------------------------------------------------------------------
 * Axes, transforms and roles
 * ------------------------------------------------------------------------------------------- */

/**
 * A host's axes and units. A world converts every position, velocity, impulse, length and
 * rotation that crosses the ABI between this convention and Flinch's own. Rotations of the
 * left-handed conventions are converted as R' = M R M^T (M: the reflection between the frames), so
 * a host passes and receives ordinary rotations of its own engine.
 */
typedef enum flinch_axes {
  /** Flinch's own: metres, +Y up, right-handed; a character faces +Z and its left is +X. */
  FLINCH_AXES_FLINCH = 0,
  /** Unity's: metres, +Y up, left-handed; +Z forward, +X right. */
  FLINCH_AXES_UNITY = 1,
  /** Unreal Engine's: centimetres, +Z up, left-handed; +X forward, +Y right. */
  FLINCH_AXES_UNREAL = 2
} flinch_axes;

/** A rigid transform: rotate, then translate. Copied field by field, never reinterpreted. */
typedef struct flinch_transform {
  /** [Units: the host's length unit (flinch_axes)] */
  float translation[3];
  /** A unit quaternion as x, y, z, w. [Limit: unit length within 1e-3 where Flinch reads one] */
  float rotation[4];
} flinch_transform;

/**
 * The canonical humanoid's roles, in the order of a role map (flinch_character_def.role_map) and
 * of the joints of a library's skeleton.
 */
typedef enum flinch_role {
  FLINCH_ROLE_PELVIS = 0, /**< The root. */
  FLINCH_ROLE_SPINE,
  FLINCH_ROLE_CHEST,
  FLINCH_ROLE_NECK,
  FLINCH_ROLE_HEAD,
  FLINCH_ROLE_CLAVICLE_L,
  FLINCH_ROLE_UPPER_ARM_L,
  FLINCH_ROLE_FOREARM_L,
  FLINCH_ROLE_HAND_L,
  FLINCH_ROLE_CLAVICLE_R,
  FLINCH_ROLE_UPPER_ARM_R,
  FLINCH_ROLE_FOREARM_R,
  FLINCH_ROLE_HAND_R,
  FLINCH_ROLE_THIGH_L,
  FLINCH_ROLE_SHIN_L,
  FLINCH_ROLE_FOOT_L,
  FLINCH_ROLE_TOE_L,
  FLINCH_ROLE_THIGH_R,
  FLINCH_ROLE_SHIN_R,
  FLINCH_ROLE_FOOT_R,
  FLINCH_ROLE_TOE_R
} flinch_role;

/** The number of roles: the length of a role map. */
#define FLINCH_ROLE_COUNT 21

/* ---------------------------------------------------------------------------------------------
 * Hooks
 * ------------------------------------------------------------------------------------------- */

/** Severity of a log message. A context delivers messages at or above its log_level. */
typedef enum flinch_log_level {
  FLINCH_LOG_DEBUG = 0, /**< Detail for debugging Flinch itself. */
  FLINCH_LOG_INFO,      /**< Notable events (a library loaded). */
  FLINCH_LOG_WARNING,   /**< Something suspicious that Flinch handled. */
  FLINCH_LOG_ERROR      /**< A call failed; the message is also the context's last error. */
} flinch_log_level;

/**
 * Receives log messages.
 * @param user_data The context def's user_data.
 * @param level     The message's severity.
 * @param message   NUL-terminated UTF-8, valid only during the call.
 * Must not call back into Flinch on the same context, and must not throw or longjmp.
 */
typedef void (*flinch_log_fn)(void* user_data, flinch_log_level level, const char* message);

/**
 * Allocates `size` bytes aligned to `alignment` (a power of two). `size` is never 0.
 * @return The memory, or NULL when out of memory (the call then fails with
 *         FLINCH_ERROR_OUT_OF_MEMORY). Memory that is not aligned as asked is refused.
 * Must not throw or longjmp.
 */
typedef void* (*flinch_alloc_fn)(void* user_data, size_t size, size_t alignment);

/**
 * Frees memory from the matching flinch_alloc_fn. `size` and `alignment` are the values passed
 * to the allocation. Never called with NULL.
 */
typedef void (*flinch_free_fn)(void* user_data, void* ptr, size_t size, size_t alignment);

/* ---------------------------------------------------------------------------------------------
 * Context
 * ------------------------------------------------------------------------------------------- */

/**
 * How to create a context. Initialise it with flinch_default_context_def(), then change fields.
 * Fields are only ever added at the end, behind a minor API version bump.
 */
typedef struct flinch_context_def {
  /** The API version the caller was compiled against. [Default: FLINCH_API_VERSION]
   *  [Limit: same major as flinch_get_version(), minor <= the library's minor] */
  uint32_t api_version;
  /** Receives log messages, errors included. [Default: NULL = no logging] */
  flinch_log_fn log;
  /** Lowest severity delivered to `log`. [Limit: FLINCH_LOG_DEBUG..FLINCH_LOG_ERROR]
   *  [Default: FLINCH_LOG_WARNING] */
  flinch_log_level log_level;
  /** Allocates the memory the context and its objects own: the context, its libraries, the
   *  handle tables, the worlds and their characters' rigs, events and buffers, and all of
   *  Bullet's memory (every physics world a response or a verification builds). Not yet routed
   *  through it: the working arrays of the anticipation controllers, the retargeting tables and
   *  a classifier's evaluator, made when a character is created (about 2,000 blocks and 1.9 MB
   *  for three characters on the default library), and while a world steps, only at the start
   *  of an event (a verification, a what-if run, a physical response, a character's first
   *  look-ahead), the arrays that event works in: the frames between events allocate nothing
   *  (docs/decisions.md, "Memory through the host's hooks"). They use the C++ runtime's heap
   *  and are freed with their object. Set together with `free`, or leave both NULL.
   *  [Default: NULL = the C++ runtime's aligned operator new] */
  flinch_alloc_fn alloc;
  /** Frees what `alloc` returned. Set together with `alloc`, or leave both NULL.
   *  [Default: NULL = the C++ runtime's aligned operator delete] */
  flinch_free_fn free;
  /** Passed unchanged to `log`, `alloc` and `free`. [Default: NULL] */
  void* user_data;
  /** Set by flinch_default_context_def() and checked by flinch_context_create. DO NOT SET. */
  int32_t internal_value;
} flinch_context_def;

/** A context def holding every default, ready for flinch_context_create. */
FLINCH_API flinch_context_def flinch_default_context_def(void);

/**
 * Creates a context.
 * @param def         Must come from flinch_default_context_def(). Copied; the caller may free it.
 * @param out_context [out] The new context; the null handle on failure.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_NULL_POINTER when def or out_context is NULL;
 *         FLINCH_ERROR_UNINITIALIZED_DEF when def was not initialised by
 *         flinch_default_context_def() (its callbacks are then not trusted and not called);
 *         FLINCH_ERROR_WRONG_VERSION when def->api_version has another major version or a newer
 *         minor version than flinch_get_version();
 *         FLINCH_ERROR_INVALID_ARGUMENT when only one of alloc and free is set, or log_level is
 *         out of range;
 *         FLINCH_ERROR_OUT_OF_MEMORY when the allocation fails or all context slots are in use.
 * There is no context to hold the message of a failed creation: it goes to def->log (when the def
 * is initialised and log is set) and to flinch_last_create_error().
 */
FLINCH_API flinch_result flinch_context_create(const flinch_context_def* def,
                                               flinch_context* out_context);

/**
 * The message of the most recent failed flinch_context_create on the calling thread.
 * @return "" if none failed yet. Valid until the next flinch_context_create on this thread.
 */
FLINCH_API const char* flinch_last_create_error(void);

/**
 * Destroys a context and every object it owns (its worlds with their characters and threats
 * first, then its classifiers and libraries), freeing all of their memory through the context's
 * free hook. The handle and every handle of its objects become invalid.
 * @return FLINCH_OK, or FLINCH_ERROR_INVALID_HANDLE when ctx is null, stale (destroyed already)
 *         or was never created.
 */
FLINCH_API flinch_result flinch_context_destroy(flinch_context ctx);

/**
 * The message of the most recent failed call on this context, naming what was wrong.
 * Successful calls leave it unchanged.
 * @return "" if no call failed yet; valid until the next call on this context. For an invalid
 *         handle, a static string that says so (calls with an invalid context handle record
 *         nothing, since there is no context to record in).
 */
FLINCH_API const char* flinch_context_last_error(flinch_context ctx);

/* ---------------------------------------------------------------------------------------------
 * Clip library
 * ------------------------------------------------------------------------------------------- */

/**
 * Loads a clip library archive (.flib) from memory. Flinch never reads files: the host reads the
 * bytes its own way. Every byte is checked; malformed data is refused, never trusted.
 * @param ctx         The context that will own the library.
 * @param bytes       The archive. Flinch copies what it needs: the caller may free it on return.
 * @param size        Size of the archive. [Units: bytes] [Limit: > 0]
 * @param out_library [out] The new library; the null handle on failure.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid ctx;
 *         FLINCH_ERROR_NULL_POINTER when bytes or out_library is NULL;
 *         FLINCH_ERROR_INVALID_ARGUMENT when size is 0;
 *         FLINCH_ERROR_CORRUPT_DATA when the archive fails a check (the loader's message, with
 *         the byte offset, is the context's last error);
 *         FLINCH_ERROR_WRONG_VERSION when the archive's format version is not one this library
 *         reads;
 *         FLINCH_ERROR_OUT_OF_MEMORY when an allocation fails.
 */
FLINCH_API flinch_result flinch_library_load(flinch_context ctx, const void* bytes, size_t size,
                                             flinch_library* out_library);

/**
 * Destroys a library and frees its memory. Its handle becomes invalid.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE when ctx or lib is invalid (lib destroyed already, or
 *         loaded by another context);
 *         FLINCH_ERROR_INVALID_ARGUMENT when characters still use it (nothing is destroyed; the
 *         message says how many): destroy them, or their worlds, first.
 */
FLINCH_API flinch_result flinch_library_destroy(flinch_context ctx, flinch_library lib);

/**
 * The number of clips in a library (idle clip included).
 * @param out_count [out] The count. Written only on success.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE or FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_library_clip_count(flinch_context ctx, flinch_library lib,
                                                   uint32_t* out_count);

/**
 * Copies a clip's name into a caller buffer, NUL-terminated.
 * Query the length first by passing buffer = NULL and buffer_size = 0, then call again with a
 * buffer of at least length + 1 bytes.
 * @param clip_index  [Limit: < clip count]
 * @param buffer      [out] Receives the name and a NUL; may be NULL when buffer_size is 0.
 * @param buffer_size Size of buffer. [Units: bytes] [Limit: 0 when buffer is NULL]
 * @param out_length  [out] The name's length without the NUL; may be NULL. When non-NULL it is
 *                    written whenever the library, index and buffer arguments are valid, also when
 *                    the buffer is too small.
 * @return FLINCH_OK (also for a length query with buffer = NULL);
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_INVALID_ARGUMENT when clip_index is out of range;
 *         FLINCH_ERROR_NULL_POINTER when buffer is NULL with a non-zero buffer_size, or buffer
 *         and out_length are both NULL (nothing to return);
 *         FLINCH_ERROR_BUFFER_TOO_SMALL when buffer_size < length + 1. No partial name is ever
 *         written: the buffer then holds an empty string (buffer[0] = NUL) if buffer_size > 0.
 */
FLINCH_API flinch_result flinch_library_clip_name(flinch_context ctx, flinch_library lib,
                                                  uint32_t clip_index, char* buffer,
                                                  size_t buffer_size, size_t* out_length);

/**
 * A clip's duration, from its first frame to its last.
 * @param clip_index  [Limit: < clip count]
 * @param out_seconds [out] The duration. [Units: s] Written only on success.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE, FLINCH_ERROR_NULL_POINTER or
 *         FLINCH_ERROR_INVALID_ARGUMENT (clip_index out of range).
 */
FLINCH_API flinch_result flinch_library_clip_duration(flinch_context ctx, flinch_library lib,
                                                      uint32_t clip_index, float* out_seconds);

/**
 * The number of joints of a library's skeleton: the canonical humanoid, FLINCH_ROLE_COUNT joints
 * in flinch_role order, named by role ("pelvis", "upper_arm_l", ...).
 * @param out_count [out] The count. Written only on success.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE or FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_library_joint_count(flinch_context ctx, flinch_library lib,
                                                    uint32_t* out_count);

/**
 * Copies the name of a joint of the library's skeleton into a caller buffer, NUL-terminated. The
 * contract is flinch_library_clip_name's: query the length with buffer = NULL and
 * buffer_size = 0; a buffer too small gets an empty string and FLINCH_ERROR_BUFFER_TOO_SMALL.
 * @param joint_index [Limit: < joint count]
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE, FLINCH_ERROR_INVALID_ARGUMENT (joint_index out
 *         of range), FLINCH_ERROR_NULL_POINTER or FLINCH_ERROR_BUFFER_TOO_SMALL.
 */
FLINCH_API flinch_result flinch_library_joint_name(flinch_context ctx, flinch_library lib,
                                                   uint32_t joint_index, char* buffer,
                                                   size_t buffer_size, size_t* out_length);

/**
 * The parents and bind pose of the library's skeleton, expressed in a host convention: exactly
 * what a host without a rig of its own passes as the skeleton of flinch_character_def (with
 * the names from flinch_library_joint_name), so that the samples need no model file.
 * Query the count first with out_parents = out_bind_pose = NULL and joint_capacity = 0.
 * @param axes            The convention of the bind pose (the world's). [Limit: a flinch_axes]
 * @param out_parents     [out] Each joint's parent index, -1 for the root. joint_capacity
 *                        entries; may be NULL only when joint_capacity is 0.
 * @param out_bind_pose   [out] Each joint's bind (rest) transform in its parent's frame, in the
 *                        units and axes of `axes`. joint_capacity entries; may be NULL only
 *                        when joint_capacity is 0.
 * @param joint_capacity  Entries in each array. [Limit: 0, or >= the joint count]
 * @param out_joint_count [out] The joint count; may be NULL. Written whenever ctx, lib and axes
 *                        are valid, also when the arrays are too small.
 * @return FLINCH_OK (also for a count query);
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_INVALID_ARGUMENT when axes is not a flinch_axes value;
 *         FLINCH_ERROR_NULL_POINTER when an array is NULL with a non-zero joint_capacity, or
 *         both arrays and out_joint_count are NULL;
 *         FLINCH_ERROR_BUFFER_TOO_SMALL when 0 < joint_capacity < joint count (nothing written).
 */
FLINCH_API flinch_result flinch_library_skeleton(flinch_context ctx, flinch_library lib,
                                                 flinch_axes axes, int32_t* out_parents,
                                                 flinch_transform* out_bind_pose,
                                                 uint32_t joint_capacity,
                                                 uint32_t* out_joint_count);

/* ---------------------------------------------------------------------------------------------
 * Classifier
 * ------------------------------------------------------------------------------------------- */

/**
 * Loads a classifier archive (.fcls) from memory: the action selector that the bake trained for
 * one clip library. Every byte is checked by Flinch's own reader; malformed data is refused.
 * @param ctx            The context that will own the classifier.
 * @param bytes          The archive. Flinch copies what it needs: the caller may free it on return.
 * @param size           Size of the archive. [Units: bytes] [Limit: > 0]
 * @param out_classifier [out] The new classifier; the null handle on failure.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid ctx;
 *         FLINCH_ERROR_NULL_POINTER when bytes or out_classifier is NULL;
 *         FLINCH_ERROR_INVALID_ARGUMENT when size is 0;
 *         FLINCH_ERROR_CORRUPT_DATA when the archive fails a check (the reader's message, with the
 *         field and byte offset, is the context's last error);
 *         FLINCH_ERROR_WRONG_VERSION when its format version is not one this library reads;
 *         FLINCH_ERROR_OUT_OF_MEMORY when an allocation fails.
 * Whether it fits a library is checked by flinch_classifier_check_library and by
 * flinch_character_create.
 */
FLINCH_API flinch_result flinch_classifier_load(flinch_context ctx, const void* bytes, size_t size,
                                                flinch_classifier* out_classifier);

/**
 * Destroys a classifier and frees its memory. Its handle becomes invalid.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE when ctx or cls is invalid (destroyed already, or loaded by
 *         another context);
 *         FLINCH_ERROR_INVALID_ARGUMENT when characters still use it (nothing is destroyed; the
 *         message says how many): destroy them, or their worlds, first.
 */
FLINCH_API flinch_result flinch_classifier_destroy(flinch_context ctx, flinch_classifier cls);

/**
 * Checks that a classifier was baked from a library: the checksum of the library archive that the
 * classifier records equals the checksum of the archive `lib` was loaded from, and each of its
 * classes names the library clip its label points at (or "keep_idling" for label -1).
 * flinch_character_create makes the same check.
 * @return FLINCH_OK when they fit;
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_INVALID_ARGUMENT when they do not (the message names both checksums, or the
 *         label, clip and class name that disagree).
 */
FLINCH_API flinch_result flinch_classifier_check_library(flinch_context ctx, flinch_classifier cls,
                                                         flinch_library lib);

/* ---------------------------------------------------------------------------------------------
 * World
 * ------------------------------------------------------------------------------------------- */

/**
 * How to create a world. Initialise it with flinch_default_world_def(), then change fields.
 * Fields are only ever added at the end, behind a minor API version bump.
 */
typedef struct flinch_world_def {
  /** The host's axes and units, for every value that crosses the ABI on this world.
   *  [Limit: a flinch_axes value] [Default: FLINCH_AXES_FLINCH] */
  flinch_axes axes;
  /** Fixed step of Flinch's physics: flinch_world_step runs as many as fit in its dt and carries
   *  the rest over. [Units: s] [Limit: 1/1000..1/30] [Default: 1/240] */
  float physics_step;
  /** CPU each flinch_world_step may spend checking choices: a character that chooses from its
   *  idle simulates the classifier's best-ranked responses against the throw it faces and
   *  switches to a better one while there is time. Shared among the characters checking, the
   *  most urgent first; 0 turns it off (the classifier's choice is played as it is). Counted in
   *  a fixed model of a 2-core x86-64 machine's CPU, so that the same inputs give the same
   *  choices on any machine. [Units: us per flinch_world_step] [Limit: 0..100000]
   *  [Default: 1000] */
  float verify_budget_us;
  /** Set by flinch_default_world_def() and checked by flinch_world_create. DO NOT SET. */
  int32_t internal_value;
} flinch_world_def;

/** A world def holding every default, ready for flinch_world_create. */
FLINCH_API flinch_world_def flinch_default_world_def(void);

/**
 * Creates an empty world in a context.
 * @param def       Must come from flinch_default_world_def(). Copied.
 * @param out_world [out] The new world; the null handle on failure.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid ctx;
 *         FLINCH_ERROR_NULL_POINTER when def or out_world is NULL;
 *         FLINCH_ERROR_UNINITIALIZED_DEF when def was not initialised by its default function;
 *         FLINCH_ERROR_INVALID_ARGUMENT when a field is out of its limits or not finite (named);
 *         FLINCH_ERROR_OUT_OF_MEMORY when an allocation fails or the context already has 256
 *         worlds.
 */
FLINCH_API flinch_result flinch_world_create(flinch_context ctx, const flinch_world_def* def,
                                             flinch_world* out_world);

/**
 * Destroys a world with its characters, threats and unpolled events. Its handle and theirs
 * become invalid. The libraries and classifiers its characters used are free to be destroyed
 * afterwards.
 * @return FLINCH_OK, or FLINCH_ERROR_INVALID_HANDLE when world is null, stale (destroyed already,
 *         or its context was) or was never created.
 * A world call with an invalid world records its message in the world's context when that
 * context still exists (flinch_context_last_error), and nowhere otherwise.
 */
FLINCH_API flinch_result flinch_world_destroy(flinch_world world);

/**
 * Advances the world: threats fly, characters recognise them, anticipate, respond to contacts and
 * recover. Events that happen are queued for flinch_world_poll_event.
 * @param dt Host time since the last step. The physics runs in fixed steps (physics_step); what
 *           does not fill one is carried to the next call. [Units: s] [Limit: 0 < dt <= 0.25]
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE, or FLINCH_ERROR_INVALID_ARGUMENT for a dt out
 *         of its limits, NaN or infinite (nothing is stepped).
 */
FLINCH_API flinch_result flinch_world_step(flinch_world world, float dt);

/**
 * The world's time: the physics steps run so far times physics_step.
 * @param out_seconds [out] [Units: s] Written only on success.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE or FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_world_get_time(flinch_world world, float* out_seconds);

/** What happened (flinch_event.type). */
typedef enum flinch_event_type {
  /** No event: the queue was empty (out_has_event is 0). */
  FLINCH_EVENT_NONE = 0,
  /** A character started the anticipation clip_index / clip_name against `threat`;
   *  segment_name is the body segment the threat is predicted to hit and point the ball's
   *  predicted centre at that contact. Follows a FLINCH_EVENT_THREAT_RECOGNISED. */
  FLINCH_EVENT_ANTICIPATION_STARTED,
  /** A physical response to `threat` ended: segment_name is the body segment touched first,
   *  point the first contact point, impulse the total impulse of the threat on the body, damage
   *  the damage metric (impact and the anticipation's effort). */
  FLINCH_EVENT_CONTACT,
  /** A character is back in its idle. */
  FLINCH_EVENT_RECOVERED,
  /** A hit that the host reported (flinch_character_report_hit) started a response:
   *  segment_name is the body segment hit, point where. */
  FLINCH_EVENT_HOST_HIT,
  /** A character recognised `threat` and chose (after its reaction delay): clip_index is the clip
   *  it will play, or -1 when it keeps idling (the classifier's choice, or a failure to
   *  anticipate); segment_name and point are the predicted target and the ball's predicted
   *  centre there. A FLINCH_EVENT_ANTICIPATION_STARTED follows when a clip was chosen. */
  FLINCH_EVENT_THREAT_RECOGNISED,
  /** (API 0.5) As FLINCH_EVENT_THREAT_RECOGNISED, for a threat of a kind (flinch_threat_set_kind)
   *  the character has no classifier for: it does not anticipate it (clip_index -1) and responds
   *  physically if it is hit. segment_name and point are the predicted target and the ball's
   *  predicted centre there. Only threats given a kind make it. */
  FLINCH_EVENT_THREAT_KIND_UNKNOWN,
  /** (API 0.6) A character fell: a push that no step could catch, on a body whose classifier was
   *  baked with the pushable body. segment_name is the body segment touched first, point where,
   *  impulse the threats' and reported hits' impulse so far, `threat` what hit (if a ball). It
   *  lies passive (FLINCH_CHARACTER_KNOCKED_DOWN), dodges nothing, and stays down until
   *  flinch_character_get_up. */
  FLINCH_EVENT_KNOCKED_DOWN,
  /** (API 0.7) A character reacts to a hit (flinch_character_set_reactions): the contact is over
   *  and the body plays clip_index / clip_name of its reactions library (not its anticipation
   *  library). segment_name is the body segment touched first, point where, impulse the hit's
   *  so far, `threat` what hit (if a ball). The FLINCH_EVENT_CONTACT of the response follows. */
  FLINCH_EVENT_REACTION
} flinch_event_type;

/**
 * One event of a world. Positions and impulses are in the world's axes and units (an impulse is
 * mass times a velocity in those units: kg cm/s for FLINCH_AXES_UNREAL).
 */
typedef struct flinch_event {
  flinch_event_type type;
  /** The character it happened to. It may have been destroyed since (the handle is then stale). */
  flinch_character character;
  /** The threat involved; the null handle when the event concerns no threat (a
   *  FLINCH_EVENT_HOST_HIT from flinch_character_report_hit, which names none) or when the host
   *  had destroyed the threat when the event happened. */
  flinch_threat threat;
  /** World time of the event; for FLINCH_EVENT_CONTACT, of the first contact (the event itself
   *  is queued when the response ends, with the whole impulse). [Units: s] */
  float time;
  /** The library clip chosen (FLINCH_EVENT_THREAT_RECOGNISED, FLINCH_EVENT_ANTICIPATION_STARTED),
   *  -1 for none (keep idling, or an event about no clip). */
  int32_t clip_index;
  /** That clip's name, "" for none. Owned by the world: valid until the next
   *  flinch_world_poll_event on this world or the world's destruction; copy it to keep it. */
  const char* clip_name;
  /** The body segment touched first (FLINCH_EVENT_CONTACT, FLINCH_EVENT_HOST_HIT) or predicted
   *  to be (FLINCH_EVENT_THREAT_RECOGNISED, FLINCH_EVENT_ANTICIPATION_STARTED), -1 for none. */
  int32_t segment_index;
  /** That segment's name ("head", "forearm_l", ...), "" for none. Valid like clip_name. */
  const char* segment_name;
  /** The first contact point, or the ball's predicted centre at the predicted contact (see the
   *  event types), in the world. [Units: the host's length unit] */
  float point[3];
  /** Total impulse the body received. [Units: kg * the host's length unit / s] */
  float impulse[3];
  /** Damage by the paper's metric: vulnerability-weighted impulse plus the clip's effort. */
  float damage;
} flinch_event;

/**
 * Takes the oldest event of the world, in the order they happened. Call it until out_has_event is
 * 0 after each step; events wait in the queue until polled (or the world is destroyed).
 * An empty queue is not an error: the call returns FLINCH_OK, writes 0 to out_has_event and sets
 * out_event->type to FLINCH_EVENT_NONE (other fields zero, names ""), and records nothing.
 * @param out_event     [out] The event.
 * @param out_has_event [out] 1 when an event was written, 0 when the queue was empty.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE or FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_world_poll_event(flinch_world world, flinch_event* out_event,
                                                 int32_t* out_has_event);

/* ---------------------------------------------------------------------------------------------
 * Character
 * ------------------------------------------------------------------------------------------- */

/**
 * How to create a character: the host's own skeleton, which library and classifier drive it, and
 * where it stands. Initialise it with flinch_default_character_def(), then set the skeleton, the
 * library and the classifier. Fields are only ever added at the end.
 *
 * The skeleton is the host's rig as the host animates it: Flinch animates the library's canonical
 * skeleton and retargets each pose onto these joints (flinch_character_get_pose). Joints are
 * given parents first. Every array is read during flinch_character_create only (copied).
 */
typedef struct flinch_character_def {
  /** The clip library the character plays; of the world's context. [Default: null handle] */
  flinch_library library;
  /** The classifier baked from that library (checked, see flinch_classifier_check_library).
   *  [Default: null handle] */
  flinch_classifier classifier;
  /** Joints of the host skeleton. [Limit: 1..4096] [Default: 0] */
  uint32_t joint_count;
  /** joint_count NUL-terminated names, used to find the roles when role_map is NULL or has -1
   *  entries. [Limit: non-NULL, at most 4096 bytes each] [Default: NULL] */
  const char* const* joint_names;
  /** joint_count parent indices: -1 for a root, else an earlier joint. [Default: NULL] */
  const int32_t* joint_parents;
  /** joint_count bind (rest) transforms, each in its parent's frame (a root's in the character's
   *  frame), in the world's axes and units. Finite, rotations unit length within 1e-3. The
   *  character's body, its clips and its physics take their bone lengths from this pose, so it
   *  should be the skeleton the mesh is skinned to. A pose whose lowest foot or toe joint is
   *  within a tenth of the pelvis height of the ground stands on it (a skinned model's bind
   *  pose); one farther off (a mocap skeleton with its root at the origin) is taken to touch the
   *  ground with that joint. [Default: NULL] */
  const flinch_transform* bind_pose;
  /** NULL to find every role by joint name (Flinch's own role names, then the built-in naming
   *  conventions: Mixamo, Unreal, CMU, 3ds Max, Daz/Poser, ...); or FLINCH_ROLE_COUNT host joint
   *  indices in flinch_role order, where -1 leaves that role to the name matching.
   *  [Limit: each -1 or < joint_count] [Default: NULL] */
  const int32_t* role_map;
  /** Where the character stands: a point on the ground (its up component 0 within 1 mm), in the
   *  world. [Units: the host's length unit] [Default: 0, 0, 0] */
  float position[3];
  /** The character's heading: a rotation by this angle about the host's up axis, by the host's
   *  own rotation convention, of a character facing the host's forward axis (+Z for
   *  FLINCH_AXES_FLINCH and FLINCH_AXES_UNITY, +X for FLINCH_AXES_UNREAL). [Units: rad]
   *  [Limit: finite] [Default: 0] */
  float yaw;
  /** Where in the idle clip the character starts. [Units: s] [Limit: finite, >= 0]
   *  [Default: 0] */
  float idle_phase;
  /** A threat is recognised once its predicted time to impact is below this. [Units: s]
   *  [Limit: 0.05..5] [Default: 1.6] */
  float recognition_horizon;
  /** From recognition to the choice and the start of the anticipation. [Units: s]
   *  [Limit: 0..1] [Default: 0.08] */
  float reaction_delay;
  /** Probability that the choice is a random clip of the target region instead of the
   *  classifier's. [Limit: 0..1] [Default: 0] */
  float selection_noise;
  /** Probability of not anticipating a threat at all (the character still responds to the hit).
   *  [Limit: 0..1] [Default: 0] */
  float failure_rate;
  /** Seeds the noise and failure draws: equal seeds, equal runs. [Default: 1] */
  uint64_t seed;
  /** 0: the character never anticipates and only responds physically (a baseline); 1: it
   *  anticipates. [Limit: 0 or 1] [Default: 1] */
  int32_t anticipate;
  /** Set by flinch_default_character_def() and checked by flinch_character_create. DO NOT SET. */
  int32_t internal_value;
} flinch_character_def;

/** A character def holding every default; set at least the skeleton, library and classifier. */
FLINCH_API flinch_character_def flinch_default_character_def(void);

/**
 * Creates a character in a world. Its host skeleton is converted to Flinch's axes and units and
 * mapped onto the canonical roles, and the character gets a body of the skeleton's size and
 * proportions: bone lengths from the skeleton, capsule thickness and mass from its height (70 kg
 * at the library's size, times the cube of the ratio). The library's clips play on that body,
 * and the prediction, the choice (its features read in the character's size) and the physics use
 * it; contacts land on it. The body, with the clips and what-if data on it, is built by the first
 * character of a skeleton (about 20 ms and 2.8 MB for the default library; a skeleton of the
 * library's own size uses the library's) and shared by later ones of the same skeleton; it goes
 * with the last of them. A skeleton whose proportions make no body (a foot and its toe on one
 * joint) gets the library's proportions at its pelvis height, and a FLINCH_LOG_WARNING says why.
 * @param def           Must come from flinch_default_character_def(). Read during the call only.
 * @param out_character [out] The new character; the null handle on failure.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid world, or a library or classifier that is
 *         not one of the world's context;
 *         FLINCH_ERROR_NULL_POINTER when def, out_character or one of the skeleton arrays (or a
 *         joint name) is NULL;
 *         FLINCH_ERROR_UNINITIALIZED_DEF when def was not initialised by its default function;
 *         FLINCH_ERROR_INVALID_ARGUMENT for a field out of its limits, a NaN or infinite value
 *         (the field and joint are named), a skeleton whose rest pose has no up or no left-right
 *         axis, a role map entry out of range, or a classifier that does not fit the library
 *         (both checksums are named);
 *         FLINCH_ERROR_NOT_FOUND when the joint names leave roles unmapped (every missing role is
 *         named; pass a role map);
 *         FLINCH_ERROR_OUT_OF_MEMORY when an allocation fails.
 */
FLINCH_API flinch_result flinch_character_create(flinch_world world,
                                                 const flinch_character_def* def,
                                                 flinch_character* out_character);

/**
 * Removes a character from its world. Its handle becomes invalid; the events it left in the queue
 * stay there. A ball it was in contact with flies on.
 * @return FLINCH_OK, or FLINCH_ERROR_INVALID_HANDLE when world or character is invalid (the
 *         character destroyed already, or of another world).
 */
FLINCH_API flinch_result flinch_character_destroy(flinch_world world, flinch_character character);

/** What a character is doing (flinch_character_get_state). */
typedef enum flinch_character_state {
  FLINCH_CHARACTER_IDLE = 0,     /**< Playing its idle. */
  FLINCH_CHARACTER_ANTICIPATING, /**< Blending into or holding an anticipation clip. */
  FLINCH_CHARACTER_RESPONDING,   /**< Its physics ragdoll takes a contact. */
  FLINCH_CHARACTER_RECOVERING,   /**< Blending back from the ragdoll, or back to the idle. */
  /** (API 0.6) Fallen (FLINCH_EVENT_KNOCKED_DOWN): lying passive until flinch_character_get_up. */
  FLINCH_CHARACTER_KNOCKED_DOWN
} flinch_character_state;

/**
 * @param out_state [out] Written only on success.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE or FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_character_get_state(flinch_world world, flinch_character character,
                                                    flinch_character_state* out_state);

/** The frame of the joint transforms that flinch_character_get_pose writes. */
typedef enum flinch_pose_space {
  /** Each joint in its parent's frame (a root in the character's frame): what a host writes into
   *  its skeleton's local transforms. */
  FLINCH_POSE_LOCAL = 0,
  /** Each joint in the character's frame: compose with flinch_character_get_placement for the
   *  world. */
  FLINCH_POSE_MODEL = 1
} flinch_pose_space;

/**
 * The character's pose now, on the host's own joints (in the order of its def), in the world's
 * axes and units. Joints that no role maps keep their bind rotation (the host's own, when the
 * character follows the host's pose); translations are the bind ones except the root's, which
 * carries the motion. A character that follows the host's pose (FLINCH_ANIMATION_HOST_POSE) and is
 * idle gives back the base pose the host set, bit for bit in FLINCH_POSE_LOCAL.
 * Query the count first with out_joints = NULL and joint_capacity = 0.
 * @param space           [Limit: a flinch_pose_space value]
 * @param out_joints      [out] joint_capacity transforms; NULL only when joint_capacity is 0.
 * @param joint_capacity  [Limit: 0, or >= the host joint count]
 * @param out_joint_count [out] The host joint count; may be NULL. Written whenever world,
 *                        character and space are valid, also when the buffer is too small.
 * @return FLINCH_OK (also for a count query);
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_INVALID_ARGUMENT for a space outside the enum;
 *         FLINCH_ERROR_NULL_POINTER when out_joints is NULL with a non-zero joint_capacity, or
 *         out_joints and out_joint_count are both NULL;
 *         FLINCH_ERROR_BUFFER_TOO_SMALL when 0 < joint_capacity < joint count (nothing written).
 */
FLINCH_API flinch_result flinch_character_get_pose(flinch_world world, flinch_character character,
                                                   flinch_pose_space space,
                                                   flinch_transform* out_joints,
                                                   uint32_t joint_capacity,
                                                   uint32_t* out_joint_count);

/**
 * The character's placement: its frame (the frame of FLINCH_POSE_MODEL and of a root's
 * FLINCH_POSE_LOCAL transform) in the world, a rotation about the host's up axis and a point on
 * the ground, in the world's axes and units.
 * @param out_placement [out] Written only on success.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE or FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_character_get_placement(flinch_world world,
                                                        flinch_character character,
                                                        flinch_transform* out_placement);

/**
 * The host moves the character: its placement now, a rotation about the host's up axis and a
 * point on the ground, in the world's axes and units (what flinch_character_get_placement gives).
 * Call it every frame before flinch_world_step, as the game's locomotion moves the character.
 *
 * - While the character is FLINCH_CHARACTER_IDLE, its frame follows the placement, and how fast
 *   it moves is how fast it closes on a threat: a character walking into a ball is seen to meet
 *   it earlier.
 * - While it anticipates, responds or recovers, its motion owns the placement, as root motion
 *   does: the body stays where its feet stand (a side step moves it), the placement is not
 *   applied, and flinch_character_get_placement says where the character is. Move the game's
 *   character there, and pause its locomotion, until the state is IDLE again. A response that
 *   takes the ball just before it touches (the body is handed to the physics a few hundredths
 *   of a second early) walks the body on at the placements' last speed until the contact.
 * - Teleport: a placement more than 1 m (in the world's length unit, converted) from the last
 *   drops whatever played at once. A response reports its contact (FLINCH_EVENT_CONTACT) and its
 *   balls fly on; threats are forgotten and recognised afresh; the character stands at the new
 *   place with its base motion and no blend, and a FLINCH_EVENT_RECOVERED says so if it was not
 *   idle.
 * @param placement Read during the call only. [Limit: finite; rotation unit length within 1e-3
 *                  and about the up axis (tilt within 1e-3); position on the ground, its up
 *                  component 0 within 1 mm]
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_NULL_POINTER when placement is NULL;
 *         FLINCH_ERROR_INVALID_ARGUMENT for a NaN or infinite value (named), a non-unit or tilted
 *         rotation, or a position off the ground (its height is given). Nothing changes then.
 */
FLINCH_API flinch_result flinch_character_set_placement(flinch_world world,
                                                        flinch_character character,
                                                        const flinch_transform* placement);

/**
 * The host's own animation of the character now (its idle, its locomotion): every joint of the
 * def's skeleton in its parent's frame (a root's in the character's frame), in the world's axes
 * and units, exactly as flinch_character_get_pose(FLINCH_POSE_LOCAL) gives them out. Call it
 * every frame before flinch_world_step. It is used once the character follows the host
 * (flinch_character_set_animation_source); until then it is only kept. Twenty times a second
 * the pose is also kept in a history of the last 1.7 s: a motion that repeats itself (a walk, a
 * run) is played on along its cycle to foresee where a ball will meet the body.
 * @param joints      joint_count transforms. Read during the call only.
 * @param joint_count [Limit: the def's joint count]
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_NULL_POINTER when joints is NULL;
 *         FLINCH_ERROR_INVALID_ARGUMENT for another joint count (both are given), a NaN or
 *         infinite value, or a rotation that is not unit length within 1e-3 (the joint is named).
 *         Nothing changes then.
 */
FLINCH_API flinch_result flinch_character_set_base_pose(flinch_world world,
                                                        flinch_character character,
                                                        const flinch_transform* joints,
                                                        uint32_t joint_count);

/** What a character shows when nothing threatens it (flinch_character_set_animation_source). */
typedef enum flinch_animation_source {
  /** Flinch plays the library's idle clip (the default). */
  FLINCH_ANIMATION_FLINCH_IDLE = 0,
  /** The host's pose (flinch_character_set_base_pose) passes through unchanged: with nothing
   *  threatening, flinch_character_get_pose gives back exactly what the host set. An
   *  anticipation starts from the host's live pose, standing on the foot the pose has planted
   *  (with no foot on the floor, a run's flight or a jump, it waits up to 0.2 s for one, and
   *  else does not anticipate), and blends back into the host's pose. */
  FLINCH_ANIMATION_HOST_POSE = 1
} flinch_animation_source;

/**
 * Chooses what the character shows when nothing threatens it. A switch crossfades from the
 * current pose. Following the host needs a base pose first (flinch_character_set_base_pose).
 * @param source [Limit: a flinch_animation_source value]
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_INVALID_ARGUMENT for a value outside the enum, or
 *         FLINCH_ANIMATION_HOST_POSE before any base pose.
 */
FLINCH_API flinch_result flinch_character_set_animation_source(flinch_world world,
                                                               flinch_character character,
                                                               flinch_animation_source source);

/**
 * Reports that the host's own physics hit the character (a projectile Flinch does not fly): the
 * character responds physically on the body segment of that joint, and a FLINCH_EVENT_HOST_HIT is
 * queued.
 * @param host_joint_index A joint of the def's skeleton. A joint that plays no role stands for its
 *                         nearest ancestor that does. [Limit: < joint_count]
 * @param point            Where it hit, in the world. [Units: the host's length unit] Finite.
 * @param impulse          The impulse it gave, in the world. [Units: kg * length unit / s]
 *                         [Limit: finite, at most 1000 N s]
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_NULL_POINTER when point or impulse is NULL;
 *         FLINCH_ERROR_INVALID_ARGUMENT when host_joint_index is out of range, neither the joint
 *         nor any ancestor plays a role (the joint is named), or a value is NaN, infinite or too
 *         large (named).
 */
FLINCH_API flinch_result flinch_character_report_hit(flinch_world world, flinch_character character,
                                                     uint32_t host_joint_index,
                                                     const float point[3], const float impulse[3]);

/**
 * (API 0.6) A knocked-down character (FLINCH_EVENT_KNOCKED_DOWN) stands again where it lies: its
 * placement moves to where its pelvis lies on the floor, facing as before, and its pose blends
 * from the fallen body back to its idle (or the host's base pose) over the character's return
 * blend, then a FLINCH_EVENT_RECOVERED follows. Flinch has no get-up motion: a host that wants
 * one plays its own before calling this, or hides the blend. The response ends with its
 * FLINCH_EVENT_CONTACT.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE;
 *         FLINCH_ERROR_INVALID_ARGUMENT when the character is not knocked down (nothing changes).
 */
FLINCH_API flinch_result flinch_character_get_up(flinch_world world, flinch_character character);

/* ---------------------------------------------------------------------------------------------
 * Threats
 * ------------------------------------------------------------------------------------------- */

/**
 * A ball thrown into a world: Flinch flies it (gravity, floor bounces) and the characters see it
 * coming. Initialise it with flinch_default_threat_def(). Fields are only ever added at the end.
 */
typedef struct flinch_threat_def {
  /** Its centre now, in the world. [Units: the host's length unit] [Limit: finite]
   *  [Default: 0, 0, 0] */
  float position[3];
  /** [Units: the host's length unit / s] [Limit: finite] [Default: 0, 0, 0] */
  float velocity[3];
  /** [Units: kg] [Limit: 0.01..20] [Default: 0.45] */
  float mass;
  /** [Units: the host's length unit] [Limit: 0.01..0.5 m, i.e. 1..50 for FLINCH_AXES_UNREAL]
   *  [Default: 0.11, a 0.11 m ball in metres: set 11 for FLINCH_AXES_UNREAL] */
  float radius;
  /** Bounciness; the floor's (0.5) multiplies it. [Limit: 0..1] [Default: 0.6] */
  float restitution;
  /** Set by flinch_default_threat_def() and checked by flinch_threat_spawn. DO NOT SET. */
  int32_t internal_value;
} flinch_threat_def;

/** A threat def holding every default; set at least its position and velocity. */
FLINCH_API flinch_threat_def flinch_default_threat_def(void);

/**
 * Throws a ball into a world.
 * @param def        Must come from flinch_default_threat_def(). Copied.
 * @param out_threat [out] The new threat; the null handle on failure.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid world;
 *         FLINCH_ERROR_NULL_POINTER when def or out_threat is NULL;
 *         FLINCH_ERROR_UNINITIALIZED_DEF when def was not initialised by its default function;
 *         FLINCH_ERROR_INVALID_ARGUMENT when a field is NaN, infinite or out of its limits (the
 *         field is named, for instance "def->velocity[1] is NaN");
 *         FLINCH_ERROR_OUT_OF_MEMORY when an allocation fails or the world holds too many.
 */
FLINCH_API flinch_result flinch_threat_spawn(flinch_world world, const flinch_threat_def* def,
                                             flinch_threat* out_threat);

/**
 * Destroys a threat: the ball leaves the world (one in contact with a character leaves as soon as
 * it flies free of the body). Its handle becomes invalid.
 * @return FLINCH_OK, or FLINCH_ERROR_INVALID_HANDLE when world or threat is invalid (the threat
 *         destroyed already, or of another world).
 */
FLINCH_API flinch_result flinch_threat_destroy(flinch_world world, flinch_threat threat);

/** A ball's state (flinch_threat_get_state), in the world's axes and units. */
typedef struct flinch_threat_state {
  float position[3]; /**< Its centre. [Units: the host's length unit] */
  float velocity[3]; /**< [Units: the host's length unit / s] */
  /** 1 while Flinch flies the ball; 0 once it has left the flight: it lay still on the floor or
   *  10 s passed since it was thrown. position and velocity then hold its last state, and the
   *  handle stays valid until flinch_threat_destroy. */
  int32_t in_flight;
} flinch_threat_state;

/**
 * The ball's state after the latest flinch_world_step (the spawn state before the first one).
 * @param out_state [out] Written only on success.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE (also for a destroyed threat) or
 *         FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_threat_get_state(flinch_world world, flinch_threat threat,
                                                 flinch_threat_state* out_state);

/* ---------------------------------------------------------------------------------------------
 * Threats the host flies (API 0.3)
 *
 * A projectile of the host's own physics (a Unity Rigidbody, a Godot RigidBody, a PhysX, Jolt,
 * Havok or Bullet body): spawn it with flinch_threat_spawn_hosted and hand Flinch its state every
 * frame with flinch_threat_update, before flinch_world_step. Flinch predicts its path from the
 * latest state (with its gravity, 9.81 m/s² down unless flinch_threat_set_gravity says otherwise,
 * and Flinch's floor at height 0), recognises and
 * anticipates it as one of its own balls, and re-plans when an update puts it on a new path (a
 * deflection: more than 2 cm or 0.1 m/s from where Flinch flew it since the last update). It stays
 * in the world until the host destroys it.
 *
 *   flinch_threat_update(world, rock, body_position, body_velocity);   // every frame
 *   flinch_world_step(world, dt);
 * ------------------------------------------------------------------------------------------- */

/** Who decides that a host-flown threat touched a body. */
typedef enum flinch_threat_contact {
  /** Flinch's sweep finds the contact and its physics plays it: from the contact until the ball
   *  flies free of the body, Flinch flies the ball, updates are not applied, and
   *  flinch_threat_get_state gives the state to move the host's body to. */
  FLINCH_CONTACT_BY_FLINCH = 0,
  /** The host's physics finds the contact and reports it with
   *  flinch_character_report_threat_hit; Flinch's physics never takes the ball. */
  FLINCH_CONTACT_BY_HOST = 1
} flinch_threat_contact;

/**
 * Adds a threat that the host flies. The def is a flinch_threat_spawn def (its position and
 * velocity are the state now).
 * @param contact FLINCH_CONTACT_BY_FLINCH or FLINCH_CONTACT_BY_HOST.
 * @return As flinch_threat_spawn, and FLINCH_ERROR_INVALID_ARGUMENT for another contact value.
 */
FLINCH_API flinch_result flinch_threat_spawn_hosted(flinch_world world,
                                                    const flinch_threat_def* def,
                                                    flinch_threat_contact contact,
                                                    flinch_threat* out_threat);

/**
 * The host's state of a threat it flies, now, in the world's axes and units. Call it every frame
 * before flinch_world_step. While Flinch's physics holds the ball (FLINCH_CONTACT_BY_FLINCH, from
 * a contact until the ball flies free) the state is not applied and the call succeeds.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid world or threat (destroyed, or of another
 *         world);
 *         FLINCH_ERROR_NULL_POINTER when position or velocity is NULL;
 *         FLINCH_ERROR_INVALID_ARGUMENT for a NaN or infinite component (named), or a threat that
 *         Flinch flies (flinch_threat_spawn): nothing changes.
 */
FLINCH_API flinch_result flinch_threat_update(flinch_world world, flinch_threat threat,
                                              const float position[3], const float velocity[3]);

/**
 * As flinch_character_report_hit, naming the threat that hit: the events of the response
 * (FLINCH_EVENT_HOST_HIT, FLINCH_EVENT_CONTACT) name it, and the character no longer anticipates
 * it. Any threat of the world may be named; for one with FLINCH_CONTACT_BY_HOST this is the only
 * way its contacts reach the character.
 * @return As flinch_character_report_hit, and FLINCH_ERROR_INVALID_HANDLE for an invalid threat.
 */
FLINCH_API flinch_result flinch_character_report_threat_hit(
    flinch_world world, flinch_character character, flinch_threat threat, uint32_t host_joint_index,
    const float point[3], const float impulse[3]);

/* ---------------------------------------------------------------------------------------------
 * Kinds of threat (API 0.5)
 *
 * A soft ball, a rock and a bottle call for different choices: a block that costs nothing against
 * a ball breaks an arm against a rock. A classifier is baked for one kind of threat (its bake
 * config's vulnerability.threat_type, "ball" for the default classifier), and a character holds
 * one classifier per kind it anticipates: the def's, and any added with
 * flinch_character_add_classifier. A threat is of the default kind until the host names one:
 * every character meets a threat of the default kind with its def's classifier, as before kinds
 * existed. A threat of a named kind is met with the classifier of that kind; a character with
 * none for it does not anticipate it (a FLINCH_EVENT_THREAT_KIND_UNKNOWN says so) and still
 * responds physically when it is hit. A response scores its damage by the vulnerability table of
 * the kind of the threat that started it (the def's classifier's for the default kind, a kind
 * the character does not know, and a body of the host's own).
 *
 *   flinch_character_add_classifier(world, guard, rock_classifier);   // once
 *   flinch_threat_spawn_hosted(world, &def, FLINCH_CONTACT_BY_HOST, &stone);
 *   flinch_threat_set_kind(world, stone, "rock");                     // before the next step
 *
 * A kind is a name of 1 to 63 bytes of letters, digits, '_', '-' and '.'; names compare exactly
 * (case counts). A world knows at most 64 kinds.
 * ------------------------------------------------------------------------------------------- */

/**
 * The kind of threat a classifier was baked for: its bake config's vulnerability.threat_type.
 * @param out_kind [out] A NUL-terminated name, owned by the classifier: valid until it is
 *                 destroyed.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE or FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_classifier_get_kind(flinch_context ctx, flinch_classifier cls,
                                                    const char** out_kind);

/**
 * The character also anticipates threats of the classifier's kind, choosing with it. The
 * classifier must be baked from the character's library with the same physics as the def's
 * classifier (the ragdoll, the blend timing, the step and the contact margins: kinds differ only
 * in what a hit costs); the character's body, size and features are the def's. The classifier
 * cannot be destroyed while the character lives.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid world or character, or a classifier that is
 *         not of the world's context;
 *         FLINCH_ERROR_INVALID_ARGUMENT for a classifier baked from another library (both
 *         checksums are named), with other physics (the part is named), or of a kind the
 *         character has a classifier for already (the kind is named); nothing changes then.
 */
FLINCH_API flinch_result flinch_character_add_classifier(flinch_world world,
                                                         flinch_character character,
                                                         flinch_classifier cls);

/**
 * Names the threat's kind, which picks the classifier each character meets it with. Set it right
 * after the spawn, before the next flinch_world_step; a change later makes the characters that
 * recognised the threat as the old kind recognise it afresh.
 * @param kind [Limit: 1..63 bytes of letters, digits, '_', '-' and '.'] Copied.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid world or threat (destroyed, or of another
 *         world);
 *         FLINCH_ERROR_NULL_POINTER when kind is NULL;
 *         FLINCH_ERROR_INVALID_ARGUMENT for a name out of its limits (the byte is named);
 *         FLINCH_ERROR_OUT_OF_MEMORY when the world knows 64 kinds and this is another.
 */
FLINCH_API flinch_result flinch_threat_set_kind(flinch_world world, flinch_threat threat,
                                                const char* kind);

/**
 * The threat's kind.
 * @param out_kind [out] Its name, "" for the default kind. Owned by the world: valid until the
 *                 world is destroyed.
 * @return FLINCH_OK, FLINCH_ERROR_INVALID_HANDLE or FLINCH_ERROR_NULL_POINTER.
 */
FLINCH_API flinch_result flinch_threat_get_kind(flinch_world world, flinch_threat threat,
                                                const char** out_kind);

/* ---------------------------------------------------------------------------------------------
 * A threat's own gravity (API 0.5)
 * ------------------------------------------------------------------------------------------- */

/**
 * The threat's gravity: its downward acceleration along the host's up axis, for a projectile
 * that the host's physics flies with gravity of its own (Unity's Physics.gravity times the body's
 * gravity scale, Godot's gravity_scale, a bolt with gravity off at 0). Flinch flies, predicts and
 * sweeps the threat with it, so a host that flies a 2 g grenade or a straight bolt as its physics
 * does is not seen to deflect it every frame. The classifier reads where the threat is, how it
 * moves and where it will hit, which mean the same at any gravity, but it was baked on the
 * Earth's: a flight far from it is a throw it has seen less of. Set it right after the spawn;
 * a change later makes the characters that recognised the threat recognise it afresh.
 * @param gravity Downward. [Units: the host's length unit / s²] [Limit: 0..50 m/s², i.e.
 *                0..5000 for FLINCH_AXES_UNREAL] [Default: 9.81 m/s², i.e. 981 for
 *                FLINCH_AXES_UNREAL]
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid world or threat (destroyed, or of another
 *         world);
 *         FLINCH_ERROR_INVALID_ARGUMENT for a NaN, infinite or out-of-range value (given in host
 *         units and m/s²), or a threat touching a character under Flinch's contact physics (set
 *         it once the threat flies free); nothing changes then.
 */
FLINCH_API flinch_result flinch_threat_set_gravity(flinch_world world, flinch_threat threat,
                                                   float gravity);

/* ---------------------------------------------------------------------------------------------
 * Hit reactions (API 0.7)
 *
 * Once a contact is over, a character with reactions plays one: the head recoiling, a hand to the
 * hit spot, the trunk flinching, a limp step. Its ragdoll tracks the reaction (its gains still
 * ramping back up after the impact) instead of the motion it was hit in, and the reaction then
 * returns to the idle (or the host's pose) as an anticipation does. The reaction is chosen by the
 * region of the body segment touched first (head, trunk with the arms, pelvis, legs), the side the
 * hit came from (front, back, left, right) and its size (the exaggerated clip of a cell from
 * 6 N·s of impulse, the mild one below). A FLINCH_EVENT_REACTION names it. The reactions are a
 * clip library of their own: assets/reactions.flib holds the default ones, 32 clips, one per
 * region, side and size. A character without reactions takes the hit physically and goes back to
 * its motion.
 *
 *   flinch_library_load(ctx, reactions_bytes, reactions_size, &reactions);   // once
 *   flinch_character_set_reactions(world, guard, reactions);
 * ------------------------------------------------------------------------------------------- */

/**
 * The character's hit reactions from now on: the clips of `reactions`, a library loaded into the
 * world's context whose skeleton is the character's library's (the same joints and rest pose);
 * the null handle removes them (a reaction playing plays on). The library cannot be destroyed
 * while a character uses it.
 * @return FLINCH_OK;
 *         FLINCH_ERROR_INVALID_HANDLE for an invalid world or character, or a library that is not
 *         of the world's context;
 *         FLINCH_ERROR_INVALID_ARGUMENT for a library of another skeleton (the first joint that
 *         differs is named) or without reaction clips (clips tagged with a region); the
 *         character keeps the reactions it had.
 */
FLINCH_API flinch_result flinch_character_set_reactions(flinch_world world,
                                                        flinch_character character,
                                                        flinch_library reactions);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* FLINCH_FLINCH_H_ */
