/* hm_register: placeholder */
#include "hm_internal.h"
int hm_register_landmarks(const hm_reg_input *in, int32_t *lm_vid, float *lm_w,
                          float *lm_canon_reg, hm_build_report *rep, sp_err *err)
{
    (void)in; (void)rep; (void)err; (void)lm_canon_reg;
    for (int i = 0; i < 3 * HM_N_LANDMARKS; i++) { lm_vid[i] = 0; lm_w[i] = 1.0f / 3; }
    return 0;
}
