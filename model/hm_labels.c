/* hm_labels: placeholder */
#include <stdlib.h>

#include "hm_internal.h"
#include "sp_labels.h"
int hm_labels_assign(hm_model *m, const float *lm_cm, sp_err *err);
int hm_labels_assign(hm_model *m, const float *lm_cm, sp_err *err)
{
    (void)lm_cm; (void)err;
    for (int e = 0; e < 2; e++) for (int k = 0; k < 2; k++) { m->lid[e][k] = calloc(1, 4); m->lid_n[e][k] = 0; }
    for (int i = 0; i < m->nt; i++) m->tri_label[i] = SP_LABEL_SKIN;
    return 0;
}
