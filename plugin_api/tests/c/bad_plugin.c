/*
 * Purpose-built bad plugins for tests/loading.rs, one per macro:
 *   -DWRONG_VERSION      TspLibrary.abi_version = TSP_ABI_VERSION + 1
 *   -DWRONG_LIBRARY_SIZE TspLibrary.struct_size too small
 *   -DWRONG_STRATEGY_SIZE TspStrategy.struct_size too large
 *   -DNO_ENTRY           no towsteer_plugin_entry symbol
 *   -DHUGE_COUNT         TspLibrary.n_strategies over-claims (2^40 tables, 1 given)
 *   (none)               a well-formed library whose sampler "c-failing" fails with a message
 */
#include <stdint.h>
#include <stdio.h>

#include "towsteer_plugin.h"

static int instance_token;

static void *create(const void *user_data, const TspKeyValue *params, size_t n_params,
                    char *err, size_t err_len) {
  (void)user_data;
  (void)params;
  (void)n_params;
  (void)err;
  (void)err_len;
  return &instance_token;
}

static void destroy(void *instance) { (void)instance; }

static int32_t sample(const void *instance, size_t n, size_t dims, uint64_t seed, double *out,
                      char *err, size_t err_len) {
  (void)instance;
  (void)out;
#ifdef CHATTY
  /* Out of process, stdout is the protocol's pipe no more: this must reach stderr. */
  printf("c-failing: a line on stdout\n");
  fflush(stdout);
#endif
  snprintf(err, err_len, "c-failing refuses: n = %zu, dims = %zu, seed = %llu", n, dims,
           (unsigned long long)seed);
  return 7;
}

static const TspStrategy STRATEGIES[] = {{
#ifdef WRONG_STRATEGY_SIZE
    sizeof(TspStrategy) + 8,
#else
    sizeof(TspStrategy),
#endif
    TSP_KIND_SAMPLER, "c-failing", "A C sampler that always fails.", NULL, 0, NULL, create,
    destroy, sample, NULL, NULL, NULL, NULL}};

static const TspLibrary LIBRARY = {
#ifdef WRONG_VERSION
    TSP_ABI_VERSION + 1,
#else
    TSP_ABI_VERSION,
#endif
#ifdef WRONG_LIBRARY_SIZE
    sizeof(TspLibrary) - 8,
#else
    sizeof(TspLibrary),
#endif
#ifdef HUGE_COUNT
    "bad-plugin", STRATEGIES, (size_t)1 << 40};
#else
    "bad-plugin", STRATEGIES, 1};
#endif

#ifdef NO_ENTRY
const TspLibrary *some_other_symbol(void) { return &LIBRARY; }
#else
const TspLibrary *towsteer_plugin_entry(void) { return &LIBRARY; }
#endif
