/* SPDX-License-Identifier: MIT */
/* Built with -std=c99 -pedantic -Wall -Wextra -Werror. flinch.h comes first, before any other
 * header, which proves that it is self-contained and strict C99. Then the program uses the ABI from
 * C: the version queries, a context created and destroyed, the refusal of API versions that the
 * library must not accept (another major version, a newer minor version), and a world with a
 * thrown ball, stepped and polled, with the errors of a NaN threat and an empty event queue. */
#include <flinch/flinch.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static int passed = 0;
static int failed = 0;

static void check(int ok, const char* what) {
  if (ok) {
    ++passed;
  } else {
    ++failed;
    fprintf(stderr, "FAILED: %s\n", what);
  }
}

static int is_null_handle(flinch_context ctx) { return ctx.index == 0 && ctx.generation == 0; }

/* Creating a context with this api_version must fail with FLINCH_ERROR_WRONG_VERSION, leave the
 * null handle, and say why in flinch_last_create_error(). */
static void check_refused_version(uint32_t api_version, const char* what) {
  flinch_context_def def = flinch_default_context_def();
  flinch_context ctx;
  flinch_result r;
  const char* message;

  def.api_version = api_version;
  ctx.index = 7;
  ctx.generation = 7;
  r = flinch_context_create(&def, &ctx);
  check(r == FLINCH_ERROR_WRONG_VERSION, what);
  check(is_null_handle(ctx), "a refused create leaves the null handle");
  message = flinch_last_create_error();
  check(message != NULL && message[0] != '\0', "a refused create records a message");
  printf("%s: %s: %s\n", what, flinch_result_string(r), message != NULL ? message : "(null)");
  if (r == FLINCH_OK) {
    flinch_context_destroy(ctx);
  }
}

/* A world in Unreal's convention: a ball flies, a NaN one is refused, the empty queue is no error.
 */
static void check_world(void) {
  flinch_context_def def = flinch_default_context_def();
  flinch_world_def world_def = flinch_default_world_def();
  flinch_threat_def threat_def = flinch_default_threat_def();
  flinch_threat_state state;
  flinch_event event;
  flinch_context ctx;
  flinch_world world;
  flinch_threat threat;
  int32_t has_event = -1;
  int i;

  if (flinch_context_create(&def, &ctx) != FLINCH_OK) {
    check(0, "a context for the world");
    return;
  }
  world_def.axes = FLINCH_AXES_UNREAL;
  check(flinch_world_create(ctx, &world_def, &world) == FLINCH_OK, "flinch_world_create");
  threat_def.radius = 11.0f; /* centimetres */
  threat_def.position[0] = 400.0f;
  threat_def.position[2] = 150.0f;
  threat_def.velocity[0] = -800.0f;
  check(flinch_threat_spawn(world, &threat_def, &threat) == FLINCH_OK, "flinch_threat_spawn");
  for (i = 0; i < 6; ++i) {
    check(flinch_world_step(world, 1.0f / 60.0f) == FLINCH_OK, "flinch_world_step");
  }
  check(flinch_threat_get_state(world, threat, &state) == FLINCH_OK, "flinch_threat_get_state");
  check(state.in_flight == 1 && state.position[0] < 400.0f && state.velocity[2] < 0.0f,
        "the ball flies toward -X and falls along -Z");
  check(flinch_world_poll_event(world, &event, &has_event) == FLINCH_OK && has_event == 0 &&
            event.type == FLINCH_EVENT_NONE,
        "an empty event queue is FLINCH_OK with out_has_event 0");
  threat_def.velocity[1] = NAN;
  check(flinch_threat_spawn(world, &threat_def, &threat) == FLINCH_ERROR_INVALID_ARGUMENT,
        "a NaN velocity is refused");
  check(strstr(flinch_context_last_error(ctx), "def->velocity[1] is NaN") != NULL,
        "the error names the field");
  check(flinch_world_destroy(world) == FLINCH_OK, "flinch_world_destroy");
  check(flinch_world_destroy(world) == FLINCH_ERROR_INVALID_HANDLE, "a destroyed world is stale");
  flinch_context_destroy(ctx);
}

int main(void) {
  const uint32_t api = flinch_get_version();
  const char* version = flinch_get_version_string();
  flinch_context_def def = flinch_default_context_def();
  flinch_context ctx;
  flinch_result r;

  /* Versions. */
  check(api == FLINCH_API_VERSION, "flinch_get_version() == FLINCH_API_VERSION");
  check(version != NULL && strlen(version) >= 5,
        "flinch_get_version_string() is major.minor.patch");
  printf("flinch %s (API %u.%u)\n", version != NULL ? version : "(null)", (unsigned)(api >> 16),
         (unsigned)(api & 0xFFFFu));
  check(strcmp(flinch_result_string(FLINCH_ERROR_WRONG_VERSION), "FLINCH_ERROR_WRONG_VERSION") == 0,
        "flinch_result_string names the enumerator");

  /* A context from the default def. */
  check(def.api_version == FLINCH_API_VERSION, "the default def carries FLINCH_API_VERSION");
  r = flinch_context_create(&def, &ctx);
  check(r == FLINCH_OK, "flinch_context_create with the default def succeeds");
  check(!is_null_handle(ctx), "a created context is not the null handle");
  if (r == FLINCH_OK) {
    check(flinch_context_destroy(ctx) == FLINCH_OK, "flinch_context_destroy succeeds");
    check(flinch_context_destroy(ctx) == FLINCH_ERROR_INVALID_HANDLE,
          "destroying a context twice gives FLINCH_ERROR_INVALID_HANDLE");
  }

  /* API versions the library must refuse. */
  check_refused_version(FLINCH_API_VERSION + (1u << 16), "another major API version is refused");
  check_refused_version(FLINCH_API_VERSION + 1u, "a newer minor API version is refused");

  check_world();

  printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 ? 0 : 1;
}
