/* fuzz_model: libFuzzer target for the model-file loader (hm_model_load_mem) on arbitrary
 * bytes. Each input is loaded twice: as it is (container, header and checksum checks), and
 * resealed (hm_st_reseal recomputes every CRC, as a careless tool would) so mutated tensors get
 * past the checksums to the value and index checks. A model that loads must give a head whose
 * evaluation is either refused or finite everywhere; anything else aborts (a finding).
 * Seeds: tests/model/fuzz_seed (make_fuzz_seed.py); crashers kept in tests/model/fuzz_regress. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "hm.h"
#include "hm_internal.h"

static void exercise(const uint8_t *data, size_t size)
{
    hm_model *m = NULL;
    sp_err err;
    if (hm_model_load_mem("fuzz.safetensors", data, size, &m, &err)) {
        if (err.kind != SP_ERR_INPUT && !strstr(err.msg, "out of memory")) abort(); /* a bad file is bad input */
        return;
    }
    hm_head *h = hm_head_new(m);
    if (h) {
        hm_params p;
        hm_params_neutral(&p);
        p.identity[0] = 1.5f;
        p.expression[HM_EXPR_JAW_OPEN] = 0.7f;
        p.head_yaw_deg = 20;
        p.gaze_yaw_deg = 10;
        p.gaze_pitch_deg = -5;
        p.blink = 0.3f;
        p.pupil = 0.5f;
        if (hm_eval(m, &p, h, &err) == 0) {
            for (int i = 0; i < 3 * h->nverts; i++)
                if (!isfinite(h->pos[i]) || !isfinite(h->nrm[i])) abort();
            for (int i = 0; i < 3 * HM_N_LANDMARKS; i++)
                if (!isfinite(h->lm3d[i])) abort();
        }
        hm_head_free(h);
    }
    hm_model_free(m);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    exercise(data, size);
    char *c = malloc(size ? size : 1);
    if (!c) return 0;
    memcpy(c, data, size);
    sp_err err;
    if (hm_st_reseal(c, size, &err) == 0) exercise((const uint8_t *)c, size);
    free(c);
    return 0;
}
