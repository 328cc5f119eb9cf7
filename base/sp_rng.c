/* sp_rng: the non-inline part of sp_rng.h. */
#include "sp_rng.h"

#include <math.h>

double sp_rng_normal(sp_rng *r)
{
    double u1 = 1.0 - sp_rng_d01(r); /* (0, 1] so log is finite */
    double u2 = sp_rng_d01(r);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}
