/* hm_model: loading the model file, heads and evaluation (skeleton; filled in next). */
#include "hm_internal.h"

#include <stdlib.h>
#include <string.h>

static const char *const part_names[HM_PART_COUNT] = {
    "face", "head_neck", "mouth_socket", "eye_socket_left", "eye_socket_right", "gums_tongue",
    "tooth00", "tooth01", "tooth02", "tooth03", "tooth04", "tooth05", "tooth06", "tooth07",
    "tooth08", "tooth09", "tooth10", "tooth11", "tooth12", "tooth13", "tooth14", "tooth15",
    "tooth16", "tooth17", "tooth18", "tooth19", "tooth20", "tooth21", "tooth22", "tooth23",
    "tooth24", "tooth25", "tooth26", "tooth27", "tooth28", "tooth29", "tooth30", "tooth31",
    "cornea_left", "eyeball_left", "cornea_right", "eyeball_right", "lacrimal_left",
    "lacrimal_right", "eyelashes_left", "eyelashes_right"};

const char *hm_part_name(int part) { return (part >= 0 && part < HM_PART_COUNT) ? part_names[part] : NULL; }

void hm_params_neutral(hm_params *p) { memset(p, 0, sizeof *p); }

int hm_model_load(const char *path, hm_model **out, sp_err *err)
{
    *out = NULL;
    return sp_err_set(err, "%s: hm_model_load not implemented yet", path);
}

void hm_model_free(hm_model *m) { free(m); }

hm_head *hm_head_new(const hm_model *m)
{
    (void)m;
    return NULL;
}

void hm_head_free(hm_head *h) { free(h); }

int hm_eval(const hm_model *m, const hm_params *p, hm_head *head, sp_err *err)
{
    (void)m; (void)p; (void)head;
    return sp_err_set(err, "hm_eval not implemented yet");
}

int hm_model_build(const char *ict_dir, const char *facemesh_data_path, const char *out_path,
                   hm_build_report *rep, sp_err *err)
{
    (void)ict_dir; (void)facemesh_data_path; (void)rep;
    return sp_err_set(err, "%s: hm_model_build not implemented yet", out_path);
}

int hm_register_landmarks(const hm_reg_input *in, int32_t *lm_vid, float *lm_w,
                          float *lm_canon_reg, hm_build_report *rep, sp_err *err)
{
    (void)in; (void)lm_vid; (void)lm_w; (void)lm_canon_reg; (void)rep;
    return sp_err_set(err, "not implemented");
}
