/* rt_ftz: FTZ/DAZ via the SSE control register; see rt_ftz.h. */
#include "rt_ftz.h"

#if defined(__x86_64__) || defined(__i386__)
#include <pmmintrin.h>
#include <xmmintrin.h>
void rt_set_ftz_daz(void)
{
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}
#else
void rt_set_ftz_daz(void) {}
#endif
