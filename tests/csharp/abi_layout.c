/* SPDX-License-Identifier: MIT */
/*
 * abi_layout: writes what the C compiler makes of flinch.h, for the C# binding test
 * (FlinchBindingTest.cs) to hold bindings/csharp/Flinch.cs to, one item a line:
 *
 *   const <NAME> <value>                        a #define constant
 *   struct <name> <sizeof>                      a struct
 *   field <struct> <field> <offsetof> <sizeof>  each of its fields, in order
 *   enum <name> <sizeof> <prefix>               an enum; <prefix> is what its C# members drop
 *   value <enum> <NAME> <value>                 each of its enumerators
 *   callback <name> <sizeof>                    a function pointer type
 *
 * usage: abi_layout <output file>
 * check_binding.cmake checks that this file names every struct, field, enum, enumerator and
 * constant of flinch.h.
 */
#include <flinch/flinch.h>
#include <stddef.h>
#include <stdio.h>

static FILE* out;

#define CONSTANT(name) fprintf(out, "const %s %ld\n", #name, (long)(name))
#define STRUCT(type) fprintf(out, "struct %s %zu\n", #type, sizeof(type))
#define FIELD(type, field)                                                    \
  fprintf(out, "field %s %s %zu %zu\n", #type, #field, offsetof(type, field), \
          sizeof(((type*)0)->field))
#define ENUM(type, prefix) fprintf(out, "enum %s %zu %s\n", #type, sizeof(type), prefix)
#define VALUE(type, name) fprintf(out, "value %s %s %ld\n", #type, #name, (long)(type)(name))
#define FUNCTION_POINTER(type) fprintf(out, "callback %s %zu\n", #type, sizeof(type))

static void write_layout(void) {
  CONSTANT(FLINCH_API_VERSION_MAJOR);
  CONSTANT(FLINCH_API_VERSION_MINOR);
  CONSTANT(FLINCH_API_VERSION);
  CONSTANT(FLINCH_ROLE_COUNT);

  ENUM(flinch_result, "FLINCH_");
  VALUE(flinch_result, FLINCH_OK);
  VALUE(flinch_result, FLINCH_ERROR_INVALID_ARGUMENT);
  VALUE(flinch_result, FLINCH_ERROR_NULL_POINTER);
  VALUE(flinch_result, FLINCH_ERROR_INVALID_HANDLE);
  VALUE(flinch_result, FLINCH_ERROR_WRONG_VERSION);
  VALUE(flinch_result, FLINCH_ERROR_CORRUPT_DATA);
  VALUE(flinch_result, FLINCH_ERROR_BUFFER_TOO_SMALL);
  VALUE(flinch_result, FLINCH_ERROR_OUT_OF_MEMORY);
  VALUE(flinch_result, FLINCH_ERROR_NOT_FOUND);
  VALUE(flinch_result, FLINCH_ERROR_UNINITIALIZED_DEF);
  VALUE(flinch_result, FLINCH_ERROR_INTERNAL);

  STRUCT(flinch_context);
  FIELD(flinch_context, index);
  FIELD(flinch_context, generation);
  STRUCT(flinch_library);
  FIELD(flinch_library, index);
  FIELD(flinch_library, generation);
  STRUCT(flinch_classifier);
  FIELD(flinch_classifier, index);
  FIELD(flinch_classifier, generation);
  STRUCT(flinch_world);
  FIELD(flinch_world, index);
  FIELD(flinch_world, generation);
  FIELD(flinch_world, context_generation);
  STRUCT(flinch_character);
  FIELD(flinch_character, index);
  FIELD(flinch_character, generation);
  STRUCT(flinch_threat);
  FIELD(flinch_threat, index);
  FIELD(flinch_threat, generation);

  ENUM(flinch_axes, "FLINCH_AXES_");
  VALUE(flinch_axes, FLINCH_AXES_FLINCH);
  VALUE(flinch_axes, FLINCH_AXES_UNITY);
  VALUE(flinch_axes, FLINCH_AXES_UNREAL);

  STRUCT(flinch_transform);
  FIELD(flinch_transform, translation);
  FIELD(flinch_transform, rotation);

  ENUM(flinch_role, "FLINCH_ROLE_");
  VALUE(flinch_role, FLINCH_ROLE_PELVIS);
  VALUE(flinch_role, FLINCH_ROLE_SPINE);
  VALUE(flinch_role, FLINCH_ROLE_CHEST);
  VALUE(flinch_role, FLINCH_ROLE_NECK);
  VALUE(flinch_role, FLINCH_ROLE_HEAD);
  VALUE(flinch_role, FLINCH_ROLE_CLAVICLE_L);
  VALUE(flinch_role, FLINCH_ROLE_UPPER_ARM_L);
  VALUE(flinch_role, FLINCH_ROLE_FOREARM_L);
  VALUE(flinch_role, FLINCH_ROLE_HAND_L);
  VALUE(flinch_role, FLINCH_ROLE_CLAVICLE_R);
  VALUE(flinch_role, FLINCH_ROLE_UPPER_ARM_R);
  VALUE(flinch_role, FLINCH_ROLE_FOREARM_R);
  VALUE(flinch_role, FLINCH_ROLE_HAND_R);
  VALUE(flinch_role, FLINCH_ROLE_THIGH_L);
  VALUE(flinch_role, FLINCH_ROLE_SHIN_L);
  VALUE(flinch_role, FLINCH_ROLE_FOOT_L);
  VALUE(flinch_role, FLINCH_ROLE_TOE_L);
  VALUE(flinch_role, FLINCH_ROLE_THIGH_R);
  VALUE(flinch_role, FLINCH_ROLE_SHIN_R);
  VALUE(flinch_role, FLINCH_ROLE_FOOT_R);
  VALUE(flinch_role, FLINCH_ROLE_TOE_R);

  ENUM(flinch_log_level, "FLINCH_LOG_");
  VALUE(flinch_log_level, FLINCH_LOG_DEBUG);
  VALUE(flinch_log_level, FLINCH_LOG_INFO);
  VALUE(flinch_log_level, FLINCH_LOG_WARNING);
  VALUE(flinch_log_level, FLINCH_LOG_ERROR);

  FUNCTION_POINTER(flinch_log_fn);
  FUNCTION_POINTER(flinch_alloc_fn);
  FUNCTION_POINTER(flinch_free_fn);

  STRUCT(flinch_context_def);
  FIELD(flinch_context_def, api_version);
  FIELD(flinch_context_def, log);
  FIELD(flinch_context_def, log_level);
  FIELD(flinch_context_def, alloc);
  FIELD(flinch_context_def, free);
  FIELD(flinch_context_def, user_data);
  FIELD(flinch_context_def, internal_value);

  STRUCT(flinch_world_def);
  FIELD(flinch_world_def, axes);
  FIELD(flinch_world_def, physics_step);
  FIELD(flinch_world_def, verify_budget_us);
  FIELD(flinch_world_def, internal_value);

  ENUM(flinch_event_type, "FLINCH_EVENT_");
  VALUE(flinch_event_type, FLINCH_EVENT_NONE);
  VALUE(flinch_event_type, FLINCH_EVENT_ANTICIPATION_STARTED);
  VALUE(flinch_event_type, FLINCH_EVENT_CONTACT);
  VALUE(flinch_event_type, FLINCH_EVENT_RECOVERED);
  VALUE(flinch_event_type, FLINCH_EVENT_HOST_HIT);
  VALUE(flinch_event_type, FLINCH_EVENT_THREAT_RECOGNISED);
  VALUE(flinch_event_type, FLINCH_EVENT_THREAT_KIND_UNKNOWN);
  VALUE(flinch_event_type, FLINCH_EVENT_KNOCKED_DOWN);
  VALUE(flinch_event_type, FLINCH_EVENT_REACTION);

  STRUCT(flinch_event);
  FIELD(flinch_event, type);
  FIELD(flinch_event, character);
  FIELD(flinch_event, threat);
  FIELD(flinch_event, time);
  FIELD(flinch_event, clip_index);
  FIELD(flinch_event, clip_name);
  FIELD(flinch_event, segment_index);
  FIELD(flinch_event, segment_name);
  FIELD(flinch_event, point);
  FIELD(flinch_event, impulse);
  FIELD(flinch_event, damage);

  STRUCT(flinch_character_def);
  FIELD(flinch_character_def, library);
  FIELD(flinch_character_def, classifier);
  FIELD(flinch_character_def, joint_count);
  FIELD(flinch_character_def, joint_names);
  FIELD(flinch_character_def, joint_parents);
  FIELD(flinch_character_def, bind_pose);
  FIELD(flinch_character_def, role_map);
  FIELD(flinch_character_def, position);
  FIELD(flinch_character_def, yaw);
  FIELD(flinch_character_def, idle_phase);
  FIELD(flinch_character_def, recognition_horizon);
  FIELD(flinch_character_def, reaction_delay);
  FIELD(flinch_character_def, selection_noise);
  FIELD(flinch_character_def, failure_rate);
  FIELD(flinch_character_def, seed);
  FIELD(flinch_character_def, anticipate);
  FIELD(flinch_character_def, internal_value);

  ENUM(flinch_character_state, "FLINCH_CHARACTER_");
  VALUE(flinch_character_state, FLINCH_CHARACTER_IDLE);
  VALUE(flinch_character_state, FLINCH_CHARACTER_ANTICIPATING);
  VALUE(flinch_character_state, FLINCH_CHARACTER_RESPONDING);
  VALUE(flinch_character_state, FLINCH_CHARACTER_RECOVERING);
  VALUE(flinch_character_state, FLINCH_CHARACTER_KNOCKED_DOWN);

  ENUM(flinch_pose_space, "FLINCH_POSE_");
  VALUE(flinch_pose_space, FLINCH_POSE_LOCAL);
  VALUE(flinch_pose_space, FLINCH_POSE_MODEL);

  ENUM(flinch_animation_source, "FLINCH_ANIMATION_");
  VALUE(flinch_animation_source, FLINCH_ANIMATION_FLINCH_IDLE);
  VALUE(flinch_animation_source, FLINCH_ANIMATION_HOST_POSE);

  STRUCT(flinch_threat_def);
  FIELD(flinch_threat_def, position);
  FIELD(flinch_threat_def, velocity);
  FIELD(flinch_threat_def, mass);
  FIELD(flinch_threat_def, radius);
  FIELD(flinch_threat_def, restitution);
  FIELD(flinch_threat_def, internal_value);

  STRUCT(flinch_threat_state);
  FIELD(flinch_threat_state, position);
  FIELD(flinch_threat_state, velocity);
  FIELD(flinch_threat_state, in_flight);

  ENUM(flinch_threat_contact, "FLINCH_CONTACT_");
  VALUE(flinch_threat_contact, FLINCH_CONTACT_BY_FLINCH);
  VALUE(flinch_threat_contact, FLINCH_CONTACT_BY_HOST);
}

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: abi_layout <output file>\n");
    return 2;
  }
  out = fopen(argv[1], "w");
  if (out == NULL) {
    fprintf(stderr, "abi_layout: cannot write %s\n", argv[1]);
    return 1;
  }
  write_layout();
  const int write_failed = ferror(out);
  if (fclose(out) != 0 || write_failed) {
    fprintf(stderr, "abi_layout: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
