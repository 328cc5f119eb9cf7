/* rt_sampler: the byte tables of the second Sobol dimension (see rt_sampler.h). Built once per
 * process (pthread_once) from the direction numbers v_0 = 2^31, v_{k+1} = v_k ^ (v_k >> 1). */
#include <pthread.h>

#include "rt_sampler.h"

uint32_t rt_sobol1_table[4][256];
static pthread_once_t once = PTHREAD_ONCE_INIT;

static void build(void)
{
    uint32_t v[32];
    v[0] = 1u << 31;
    for (int k = 1; k < 32; k++) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
    for (int b = 0; b < 4; b++)
        for (int x = 0; x < 256; x++) {
            uint32_t r = 0;
            for (int k = 0; k < 8; k++)
                if (x & (1 << k)) r ^= v[8 * b + k];
            rt_sobol1_table[b][x] = r;
        }
}

void rt_sampler_init(void) { pthread_once(&once, build); }
