/*
 * An example towsteer plugin written in C: the sampler "halton", Halton points (radical
 * inverses in the first primes) with an optional Cranley-Patterson rotation drawn from the seed.
 *
 * Build:  cc -std=c99 -Wall -Wextra -Werror -fPIC -shared -I../../include \
 *             halton_plugin.c -o libtowsteer_plugin_halton.so
 * (or `make`), then  towsteer plugins --plugin-dir .
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "towsteer_plugin.h"

#define HALTON_MAX_DIMS 16
static const unsigned PRIMES[HALTON_MAX_DIMS] = {2,  3,  5,  7,  11, 13, 17, 19,
                                                 23, 29, 31, 37, 41, 43, 47, 53};

typedef struct Halton {
  uint64_t skip; /* index of the first point */
  int rotate;    /* 1: add a random shift per dimension, modulo 1 */
} Halton;

static void report(char *err, size_t err_len, const char *message) {
  if (err != NULL && err_len > 0) {
    snprintf(err, err_len, "%s", message);
  }
}

/* The radical inverse of i in base b: the digits of i mirrored about the point. */
static double radical_inverse(uint64_t i, unsigned b) {
  double inv_b = 1.0 / (double)b, factor = inv_b, x = 0.0;
  while (i > 0) {
    x += (double)(i % b) * factor;
    i /= b;
    factor *= inv_b;
  }
  return x;
}

/* splitmix64: the rotation's random stream. */
static uint64_t splitmix64(uint64_t *state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

static void *halton_create(const void *user_data, const TspKeyValue *params, size_t n_params,
                           char *err, size_t err_len) {
  (void)user_data;
  Halton h = {0, 1};
  for (size_t k = 0; k < n_params; ++k) {
    const char *key = params[k].key, *value = params[k].value;
    if (strcmp(key, "skip") == 0) {
      char *end = NULL;
      unsigned long long v = strtoull(value, &end, 10);
      if (end == value || *end != '\0' || value[0] == '-') {
        char message[256];
        snprintf(message, sizeof message,
                 "parameter skip=%s is not a whole number >= 0", value);
        report(err, err_len, message);
        return NULL;
      }
      h.skip = (uint64_t)v;
    } else if (strcmp(key, "rotate") == 0) {
      if (strcmp(value, "true") == 0) {
        h.rotate = 1;
      } else if (strcmp(value, "false") == 0) {
        h.rotate = 0;
      } else {
        char message[256];
        snprintf(message, sizeof message, "parameter rotate=%s is not true or false", value);
        report(err, err_len, message);
        return NULL;
      }
    }
  }
  Halton *out = malloc(sizeof *out);
  if (out == NULL) {
    report(err, err_len, "out of memory");
    return NULL;
  }
  *out = h;
  return out;
}

static void halton_destroy(void *instance) { free(instance); }

static int32_t halton_sample(const void *instance, size_t n, size_t dims, uint64_t seed,
                             double *out, char *err, size_t err_len) {
  const Halton *h = instance;
  if (dims > HALTON_MAX_DIMS) {
    char message[256];
    snprintf(message, sizeof message, "dims = %zu exceeds the %d primes of this sampler", dims,
             HALTON_MAX_DIMS);
    report(err, err_len, message);
    return TSP_ERROR;
  }
  double shift[HALTON_MAX_DIMS] = {0};
  if (h->rotate) {
    uint64_t state = seed;
    for (size_t j = 0; j < dims; ++j) {
      shift[j] = (double)(splitmix64(&state) >> 11) * 0x1.0p-53;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < dims; ++j) {
      double x = radical_inverse(h->skip + i, PRIMES[j]) + shift[j];
      if (x >= 1.0) {
        x -= 1.0;
      }
      out[i * dims + j] = x;
    }
  }
  return TSP_OK;
}

static const TspParameter HALTON_PARAMETERS[] = {
    {"skip", "0", "Index of the first point (0 starts at the origin)."},
    {"rotate", "true",
     "true: a Cranley-Patterson rotation per dimension from the seed (splitmix64); false: the "
     "plain sequence."},
};

static const TspStrategy STRATEGIES[] = {{
    sizeof(TspStrategy),
    TSP_KIND_SAMPLER,
    "halton",
    "Halton sequence in the first 16 primes, randomly rotated from the seed (a C plugin).",
    HALTON_PARAMETERS,
    sizeof HALTON_PARAMETERS / sizeof HALTON_PARAMETERS[0],
    NULL,
    halton_create,
    halton_destroy,
    halton_sample,
    NULL,
    NULL,
    NULL,
    NULL,
}};

static const TspLibrary LIBRARY = {
    TSP_ABI_VERSION, sizeof(TspLibrary), "halton-c-plugin", STRATEGIES,
    sizeof STRATEGIES / sizeof STRATEGIES[0],
};

const TspLibrary *towsteer_plugin_entry(void) { return &LIBRARY; }
