/* Counter-based random numbers: a pure function of (seed, stream, id,
 * step, k), so results never depend on thread count or call order. The
 * mixer is SplitMix64's finaliser applied to a combined key. C99, header
 * only, safe to use from plugins. */
#ifndef FOUNTAIN_RANDOM_H
#define FOUNTAIN_RANDOM_H

#include <math.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

static inline uint64_t ftn_mix64(uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* 64 random bits for the key. `stream` separates uses (one per purpose). */
static inline uint64_t ftn_random_u64(uint64_t seed, uint64_t stream, uint64_t id,
                                      uint64_t step, uint64_t k) {
    uint64_t h = ftn_mix64(seed ^ 0x5851F42D4C957F2Dull);
    h = ftn_mix64(h ^ stream);
    h = ftn_mix64(h ^ id);
    h = ftn_mix64(h ^ step);
    return ftn_mix64(h ^ k);
}

/* Uniform in [0, 1). */
static inline double ftn_random_uniform(uint64_t seed, uint64_t stream, uint64_t id,
                                        uint64_t step, uint64_t k) {
    return (double)(ftn_random_u64(seed, stream, id, step, k) >> 11) * (1.0 / 9007199254740992.0);
}

/* Standard normal (Box-Muller on two uniforms of keys k and k + 1). */
static inline double ftn_random_normal(uint64_t seed, uint64_t stream, uint64_t id,
                                       uint64_t step, uint64_t k) {
    double u1 = ftn_random_uniform(seed, stream, id, step, k);
    double u2 = ftn_random_uniform(seed, stream, id, step, k + 1);
    if (u1 < 1e-300) u1 = 1e-300;
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

#ifdef __cplusplus
}
#endif

#endif /* FOUNTAIN_RANDOM_H */
