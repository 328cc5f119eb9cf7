/* sp_rng: reproducible random numbers from a hash of (seed, stream, ...).
 *
 * Determinism rule of the project: a random value depends only on where it is used
 * (sample seed, pixel, sample index, purpose), never on thread count or call order
 * across threads. So there is no global generator: every consumer derives its own
 * stream with sp_hash and draws from a small PCG32 state it owns. */
#ifndef SP_RNG_H
#define SP_RNG_H

#include <stdint.h>

/* 64-bit mix (splitmix64 finaliser). */
static inline uint64_t sp_mix64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

/* Hash of two / three 64-bit words, order-sensitive. */
static inline uint64_t sp_hash2(uint64_t a, uint64_t b) { return sp_mix64(sp_mix64(a) ^ (b + 0x632be59bd9b4e019ULL)); }
static inline uint64_t sp_hash3(uint64_t a, uint64_t b, uint64_t c) { return sp_hash2(sp_hash2(a, b), c); }

/* FNV-1a of a string, for naming streams ("identity", "camera", ...). */
static inline uint64_t sp_hash_str(const char *s)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    while (*s) { h ^= (unsigned char)*s++; h *= 0x100000001b3ULL; }
    return h;
}

typedef struct sp_rng {
    uint64_t state, inc;
} sp_rng;

static inline uint32_t sp_rng_u32(sp_rng *r)
{
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ULL + r->inc;
    uint32_t xs = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xs >> rot) | (xs << ((-rot) & 31));
}

static inline sp_rng sp_rng_make(uint64_t seed, uint64_t stream)
{
    sp_rng r;
    r.state = 0;
    r.inc = (sp_mix64(stream) << 1u) | 1u;
    sp_rng_u32(&r);
    r.state += sp_mix64(seed);
    sp_rng_u32(&r);
    return r;
}

/* Uniform in [0, 1): 24 random bits, so never rounds up to 1.0f. */
static inline float sp_rng_f01(sp_rng *r) { return (float)(sp_rng_u32(r) >> 8) * 0x1p-24f; }
/* Uniform in [0, 1) as double with 53 bits. */
static inline double sp_rng_d01(sp_rng *r)
{
    uint64_t hi = sp_rng_u32(r), lo = sp_rng_u32(r);
    return (double)(((hi << 32) | lo) >> 11) * 0x1p-53;
}
/* Uniform integer in [0, n), n > 0 (Lemire's rejection, unbiased). */
static inline uint32_t sp_rng_below(sp_rng *r, uint32_t n)
{
    uint64_t m = (uint64_t)sp_rng_u32(r) * n;
    uint32_t l = (uint32_t)m;
    if (l < n) {
        uint32_t t = (0u - n) % n;
        while (l < t) { m = (uint64_t)sp_rng_u32(r) * n; l = (uint32_t)m; }
    }
    return (uint32_t)(m >> 32);
}
/* Standard normal (Box-Muller, one value per call). */
double sp_rng_normal(sp_rng *r);

#endif
