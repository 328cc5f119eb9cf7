/* sample: per-sample parameter draws; see sample.h. */
#include "sample.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int smp_init(smp_sample *s, const rcp_recipe *r, sp_err *err)
{
    memset(s, 0, sizeof *s);
    s->recipe = r;
    s->value = calloc((size_t)rcp_schema_len, sizeof *s->value);
    s->drawn = calloc((size_t)rcp_schema_len, 1);
    if (!s->value || !s->drawn) {
        smp_free(s);
        return sp_err_set(err, "out of memory");
    }
    return 0;
}

void smp_free(smp_sample *s)
{
    free(s->value);
    free(s->drawn);
    s->value = NULL;
    s->drawn = NULL;
}

sp_rng smp_stream(const smp_sample *s, const char *purpose)
{
    return sp_rng_make(s->seed, sp_hash_str(purpose));
}

static int row_of(const char *key)
{
    const rcp_key *k = rcp_schema_find(key);
    assert(k && "key not in the recipe schema");
    return (int)(k - rcp_schema);
}

double smp_f(const smp_sample *s, const char *key)
{
    int i = row_of(key);
    assert(s->drawn[i]);
    return s->value[i];
}

int smp_flag(const smp_sample *s, const char *key) { return smp_f(s, key) != 0.0; }

const char *smp_choice(const smp_sample *s, const char *key)
{
    int i = row_of(key);
    assert(s->drawn[i] && rcp_schema[i].kind == RCP_CHOICE);
    return rcp_dist_choice_name(rcp_dist_get(s->recipe, key), (int)s->value[i]);
}

int smp_draw(smp_sample *s, uint64_t recipe_seed, uint64_t index, sp_err *err)
{
    s->index = index;
    s->seed = sp_hash2(recipe_seed, index);
    for (int i = 0; i < rcp_schema_len; i++) {
        const rcp_key *k = &rcp_schema[i];
        s->drawn[i] = 0;
        if (k->kind != RCP_DIST && k->kind != RCP_CHOICE && k->kind != RCP_FLAG) continue;
        const rcp_dist *d = rcp_dist_get(s->recipe, k->path);
        sp_rng rng = smp_stream(s, k->path);
        if (k->kind == RCP_CHOICE) s->value[i] = rcp_dist_sample_choice(d, &rng);
        else if (k->kind == RCP_FLAG) s->value[i] = rcp_dist_sample_flag(d, &rng);
        else s->value[i] = rcp_dist_sample(d, &rng);
        s->drawn[i] = 1;
    }

    hm_params *p = &s->head;
    hm_params_neutral(p);
    int modes = (int)rcp_int(s->recipe, "head.identity_modes");
    double scale = smp_f(s, "head.identity_scale");
    sp_rng id = smp_stream(s, "head.identity");
    int64_t pool = rcp_int(s->recipe, "head.identity_pool");
    if (pool > 0) { /* the identity's own draws, shared by every sample showing it */
        uint64_t is = smp_identity_seed(recipe_seed, index % (uint64_t)pool);
        sp_rng sr = sp_rng_make(is, sp_hash_str("head.identity_scale"));
        int row = row_of("head.identity_scale");
        s->value[row] = scale = rcp_dist_sample(rcp_dist_get(s->recipe, "head.identity_scale"), &sr);
        id = sp_rng_make(is, sp_hash_str("head.identity"));
    }
    for (int k = 0; k < HM_N_IDENTITY; k++) {
        double z = sp_rng_normal(&id); /* always drawn, so modes does not shift the stream */
        p->identity[k] = k < modes ? (float)(z * scale) : 0.0f;
    }

    const char *expr = smp_choice(s, "head.expression");
    snprintf(s->expression, sizeof s->expression, "%s", expr);
    float intensity = (float)smp_f(s, "head.expression_intensity");
    if (!strcmp(expr, "random")) {
        sp_rng mix = smp_stream(s, "head.expression.mix");
        double sparsity = smp_f(s, "head.random_expression_sparsity");
        int max_active = 1 + (int)lrint((1.0 - sparsity) * 12.0);
        hm_expression_random(&mix, max_active, intensity, p->expression);
    } else if (hm_expression_preset(expr, intensity, p->expression, err)) {
        return sp_err_prefix(err, "head.expression");
    }
    p->head_yaw_deg = (float)smp_f(s, "head.yaw_deg");
    p->head_pitch_deg = (float)smp_f(s, "head.pitch_deg");
    p->head_roll_deg = (float)smp_f(s, "head.roll_deg");
    p->gaze_yaw_deg = (float)smp_f(s, "head.gaze_yaw_deg");
    p->gaze_pitch_deg = (float)smp_f(s, "head.gaze_pitch_deg");
    p->blink = (float)smp_f(s, "head.blink");
    p->pupil = (float)smp_f(s, "head.pupil");
    return 0;
}

void smp_write_json(const smp_sample *s, jw *w)
{
    jw_obj_begin(w);
    for (int i = 0; i < rcp_schema_len; i++) {
        if (!s->drawn[i]) continue;
        const rcp_key *k = &rcp_schema[i];
        jw_key(w, k->path);
        if (k->kind == RCP_CHOICE) jw_str(w, smp_choice(s, k->path));
        else if (k->kind == RCP_FLAG) jw_bool(w, s->value[i] != 0.0);
        else jw_num(w, s->value[i], 6);
    }
    jw_key(w, "head.identity");
    jw_num_array(w, s->head.identity, HM_N_IDENTITY, 6);
    jw_key(w, "head.expression_weights");
    jw_obj_begin(w);
    for (int k = 0; k < HM_N_EXPRESSION; k++) {
        if (s->head.expression[k] == 0.0f) continue;
        jw_key(w, hm_expression_name(k));
        jw_num(w, s->head.expression[k], 6);
    }
    jw_obj_end(w);
    jw_obj_end(w);
}

uint64_t smp_identity_seed(uint64_t recipe_seed, uint64_t id)
{
    return sp_hash2(recipe_seed ^ 0x6964656e74697479ull, id); /* "identity" */
}
