/* SPDX-License-Identifier: MIT */
/* The smallest program that uses an installed Flinch: print the version, create and destroy a
 * context. The package_consumer test checks that it exits 0 and prints the release version. */
#include <flinch/flinch.h>
#include <stdio.h>

int main(void) {
  flinch_context_def def = flinch_default_context_def();
  flinch_context ctx;
  flinch_result r;
  uint32_t api = flinch_get_version();

  printf("flinch %s (API %u.%u)\n", flinch_get_version_string(), (unsigned)(api >> 16),
         (unsigned)(api & 0xFFFFu));

  r = flinch_context_create(&def, &ctx);
  if (r != FLINCH_OK) {
    fprintf(stderr, "flinch_context_create failed: %s: %s\n", flinch_result_string(r),
            flinch_last_create_error());
    return 1;
  }
  r = flinch_context_destroy(ctx);
  if (r != FLINCH_OK) {
    fprintf(stderr, "flinch_context_destroy failed: %s\n", flinch_result_string(r));
    return 1;
  }
  printf("context created and destroyed\n");
  return 0;
}
