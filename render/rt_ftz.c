/* rt_ftz: FTZ/DAZ via the SSE control register; see rt_ftz.h. */
#include "rt_ftz.h"

#if defined(__x86_64__) || defined(__i386__)
#include <pmmintrin.h>
#include <xmmintrin.h>
void rt_set_ftz_daz(void)
{
    /* _MM_SET_FLUSH_ZERO_MODE / _MM_SET_DENORMALS_ZERO_MODE, with unsigned masks (the macros
     * complement a signed int) */
    unsigned csr = _mm_getcsr();
    csr = (csr & ~(unsigned)_MM_FLUSH_ZERO_MASK) | (unsigned)_MM_FLUSH_ZERO_ON;
    csr = (csr & ~(unsigned)_MM_DENORMALS_ZERO_MASK) | (unsigned)_MM_DENORMALS_ZERO_ON;
    _mm_setcsr(csr);
}
#else
void rt_set_ftz_daz(void) {}
#endif
