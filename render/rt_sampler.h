/* rt_sampler: the random numbers of one camera sample, as a padded, Owen-scrambled Sobol
 * sequence (Burley, "Practical Hash-based Owen Scrambling", JCGT 2020).
 *
 * Every pair of dimensions (pixel jitter, environment sample, BSDF sample, ...) takes the first
 * two Sobol dimensions at a shuffled sample index, each with its own hash-based Owen scramble:
 * the samples of a pixel are stratified in every pair (0,2)-sequence style, which at 16-64 spp
 * lowers the noise of direct lighting clearly below independent random numbers at the same cost.
 * The index shuffle and the scrambles are hashed from (seed, pixel, pair), so a value depends
 * only on (seed, pixel, sample index, dimension): the project's determinism rule holds and no
 * state is shared between pixels or threads. Past the first dimensions of long paths
 * (depth > RT_SOBOL_DEPTH) the stratification no longer pays and plain hashed PCG numbers
 * are used. */
#ifndef RT_SAMPLER_H
#define RT_SAMPLER_H

#include <stdint.h>

#include "sp_rng.h"

typedef struct rt_sampler {
    uint64_t pixel_seed; /* hash of (seed, pixel) */
    uint32_t index;      /* sample index in the pixel */
    uint32_t pair;       /* next dimension pair */
    sp_rng rng;          /* for the dimensions past the stratified ones */
} rt_sampler;

#define RT_SOBOL_PAIRS 24

static inline uint32_t rt_reverse_bits(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

static inline uint32_t rt_laine_karras(uint32_t x, uint32_t seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

/* Owen scramble of a 32-bit fixed-point value (bits MSB-first). */
static inline uint32_t rt_owen(uint32_t x, uint32_t seed)
{
    return rt_reverse_bits(rt_laine_karras(rt_reverse_bits(x), seed));
}

/* Second Sobol dimension (the first is the bit-reversed index), by bytes from a table of
 * XOR-combined direction numbers (rt_sampler.c, built once by rt_sampler_init). */
extern uint32_t rt_sobol1_table[4][256];
void rt_sampler_init(void);
static inline uint32_t rt_sobol1(uint32_t i)
{
    return rt_sobol1_table[0][i & 255] ^ rt_sobol1_table[1][(i >> 8) & 255] ^ rt_sobol1_table[2][(i >> 16) & 255] ^
           rt_sobol1_table[3][i >> 24];
}

static inline rt_sampler rt_sampler_make(uint64_t seed, uint64_t pixel, uint32_t index)
{
    rt_sampler s;
    s.pixel_seed = sp_hash2(seed, pixel);
    s.index = index;
    s.pair = 0;
    s.rng = sp_rng_make(sp_hash2(s.pixel_seed, index), 0x72656e646572ULL);
    return s;
}

static inline float rt_u32_to_f01(uint32_t x) { return (float)(x >> 8) * 0x1p-24f; }

/* Next pair of stratified numbers in [0,1). */
static inline void rt_sampler_2d(rt_sampler *s, float *a, float *b)
{
    if (s->pair >= RT_SOBOL_PAIRS) {
        *a = sp_rng_f01(&s->rng);
        *b = sp_rng_f01(&s->rng);
        return;
    }
    uint64_t h = sp_hash2(s->pixel_seed, s->pair++);
    uint32_t idx = rt_owen(s->index, (uint32_t)h); /* shuffles the index (padding) */
    uint32_t x = rt_reverse_bits(idx), y = rt_sobol1(idx);
    *a = rt_u32_to_f01(rt_owen(x, (uint32_t)(h >> 32)));
    *b = rt_u32_to_f01(rt_owen(y, (uint32_t)sp_mix64(h)));
}

static inline float rt_sampler_1d(rt_sampler *s)
{
    float a, b;
    rt_sampler_2d(s, &a, &b);
    return a;
}

#endif
