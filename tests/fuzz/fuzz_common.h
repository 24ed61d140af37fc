/* What both fuzz harnesses share: a small portable generator (splitmix64, the same sequence on
 * every machine) and the random draws made from it. */
#ifndef TOWSTEER_FUZZ_COMMON_H
#define TOWSTEER_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>

static uint64_t rng_state;

static uint64_t next_u64(void) {
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform in 0 .. n - 1. */
static size_t below(size_t n) { return (size_t)(next_u64() % n); }

/* Uniform in [lo, hi). */
static double uniform(double lo, double hi) {
    return lo + (hi - lo) * (double)(next_u64() >> 11) / 9007199254740992.0;
}

#endif
