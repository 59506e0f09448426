/* SPDX-License-Identifier: MIT */
/*
 * hello_flinch: the smallest host of Flinch, written to be copied into an engine.
 *
 *   1. create a context, load a clip library and its classifier from memory;
 *   2. create a world and a character (here on the library's own skeleton; an engine passes its
 *      rig's joint names, parents and bind pose instead);
 *   3. throw a ball at the character's head and step the world at 60 Hz;
 *   4. read the events and the pose.
 *
 * usage: hello_flinch [--headless] [--frames N] [library.flib classifier.fcls]
 * Exits 0 when the character anticipated the ball, 1 on any error (with Flinch's message).
 */
#include <flinch/flinch.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The host reads files its own way; Flinch only ever sees bytes. */
static void* read_file(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  void* bytes = NULL;
  long length = 0;
  if (f == NULL) return NULL;
  if (fseek(f, 0, SEEK_END) == 0 && (length = ftell(f)) > 0 && fseek(f, 0, SEEK_SET) == 0) {
    bytes = malloc((size_t)length);
    if (bytes != NULL && fread(bytes, 1, (size_t)length, f) != (size_t)length) {
      free(bytes);
      bytes = NULL;
    }
  }
  fclose(f);
  *size = (size_t)length;
  return bytes;
}

/* Every Flinch call returns a flinch_result; the context says what went wrong. */
static int failed(flinch_context ctx, flinch_result r, const char* what) {
  if (r == FLINCH_OK) return 0;
  fprintf(stderr, "hello_flinch: %s: %s: %s\n", what, flinch_result_string(r),
          flinch_context_last_error(ctx));
  return 1;
}

int main(int argc, char** argv) {
  const char* library_path = "assets/default.flib";
  const char* classifier_path = "assets/default.fcls";
  int frames = 180, positional = 0, i, anticipated = 0, status = 1;
  for (i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--headless") == 0) continue; /* there is no window anyway */
    if (strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = atoi(argv[++i]);
    } else if (positional == 0) {
      library_path = argv[i];
      ++positional;
    } else {
      classifier_path = argv[i];
    }
  }

  flinch_context_def context_def = flinch_default_context_def();
  flinch_context ctx;
  if (flinch_context_create(&context_def, &ctx) != FLINCH_OK) {
    fprintf(stderr, "hello_flinch: %s\n", flinch_last_create_error());
    return 1;
  }

  size_t library_size = 0, classifier_size = 0;
  void* library_bytes = read_file(library_path, &library_size);
  void* classifier_bytes = read_file(classifier_path, &classifier_size);
  flinch_library library = {0};
  flinch_classifier classifier = {0};
  flinch_world world = {0};
  flinch_character character = {0};
  if (library_bytes == NULL || classifier_bytes == NULL) {
    fprintf(stderr, "hello_flinch: cannot read %s or %s\n", library_path, classifier_path);
    goto done;
  }
  if (failed(ctx, flinch_library_load(ctx, library_bytes, library_size, &library), library_path) ||
      failed(ctx, flinch_classifier_load(ctx, classifier_bytes, classifier_size, &classifier),
             classifier_path)) {
    goto done;
  }

  flinch_world_def world_def = flinch_default_world_def();
  world_def.axes = FLINCH_AXES_FLINCH; /* FLINCH_AXES_UNITY or FLINCH_AXES_UNREAL in an engine */
  if (failed(ctx, flinch_world_create(ctx, &world_def, &world), "world")) goto done;

  /* The library's own skeleton stands in for the host's rig. */
  enum { kMaxJoints = 64 };
  int32_t parents[kMaxJoints];
  flinch_transform bind_pose[kMaxJoints];
  char names[kMaxJoints][32];
  const char* name_pointers[kMaxJoints];
  uint32_t joint_count = 0, j;
  if (failed(ctx,
             flinch_library_skeleton(ctx, library, world_def.axes, parents, bind_pose, kMaxJoints,
                                     &joint_count),
             "skeleton")) {
    goto done;
  }
  for (j = 0; j < joint_count; ++j) {
    if (failed(ctx, flinch_library_joint_name(ctx, library, j, names[j], sizeof names[j], NULL),
               "joint name")) {
      goto done;
    }
    name_pointers[j] = names[j];
  }
  flinch_character_def character_def = flinch_default_character_def();
  character_def.library = library;
  character_def.classifier = classifier;
  character_def.joint_count = joint_count;
  character_def.joint_names = name_pointers;
  character_def.joint_parents = parents;
  character_def.bind_pose = bind_pose;
  if (failed(ctx, flinch_character_create(world, &character_def, &character), "character")) {
    goto done;
  }

  /* A ball from 4 m in front, at head height, arriving in 0.5 s (aimed with gravity). */
  flinch_threat_def ball = flinch_default_threat_def();
  const float flight = 0.5f;
  ball.position[0] = 0.0f;
  ball.position[1] = 1.5f;
  ball.position[2] = 4.0f;
  ball.velocity[0] = 0.0f;
  ball.velocity[1] = (1.62f - 1.5f) / flight + 0.5f * 9.81f * flight;
  ball.velocity[2] = -4.0f / flight;
  flinch_threat threat;
  if (failed(ctx, flinch_threat_spawn(world, &ball, &threat), "threat")) goto done;

  for (i = 0; i < frames; ++i) {
    flinch_event event;
    int32_t has_event = 0;
    if (failed(ctx, flinch_world_step(world, 1.0f / 60.0f), "step")) goto done;
    while (flinch_world_poll_event(world, &event, &has_event) == FLINCH_OK && has_event) {
      if (event.type == FLINCH_EVENT_ANTICIPATION_STARTED) {
        printf("%5.2f s  anticipates with %s\n", event.time, event.clip_name);
        anticipated = 1;
      } else if (event.type == FLINCH_EVENT_CONTACT) {
        printf("%5.2f s  hit on the %s, damage %.2f\n", event.time, event.segment_name,
               event.damage);
      } else if (event.type == FLINCH_EVENT_RECOVERED) {
        printf("%5.2f s  back to idle\n", event.time);
      }
    }
  }
  /* The pose a renderer would use: every host joint in its parent's frame. */
  flinch_transform pose[kMaxJoints];
  if (failed(ctx,
             flinch_character_get_pose(world, character, FLINCH_POSE_LOCAL, pose, kMaxJoints, NULL),
             "pose")) {
    goto done;
  }
  printf("pelvis at (%.2f, %.2f, %.2f)\n", pose[0].translation[0], pose[0].translation[1],
         pose[0].translation[2]);
  status = anticipated ? 0 : 1;
  if (!anticipated) fprintf(stderr, "hello_flinch: the character did not anticipate\n");

done:
  /* Destroying the context destroys everything it owns; the explicit calls show the order. */
  if (world.generation != 0) flinch_world_destroy(world);
  if (classifier.generation != 0) flinch_classifier_destroy(ctx, classifier);
  if (library.generation != 0) flinch_library_destroy(ctx, library);
  flinch_context_destroy(ctx);
  free(library_bytes);
  free(classifier_bytes);
  return status;
}
