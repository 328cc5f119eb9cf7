/* hm_lmfile: the committed landmark table, model/head/landmarks_triangulated.json.
 *
 * tools/landmark-triangulate.sh fits each FaceMesh landmark to the point on the ICT surface
 * that best explains FaceMesh's own detections on renders of the template (docs/model.md); the
 * file holds, per landmark, three welded template rows and barycentric weights, the rows'
 * neutral positions (so a file made for another template or welding is refused, not silently
 * applied to the wrong vertices), provenance and notices. `model build` reads it by default;
 * every defect is bad input naming the file and the row: a model with a wrong landmark table
 * would label every sample wrongly, so there is no fallback. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hm_internal.h"
#include "sp_file.h"

#define LMF_FORMAT "sphear-gen landmark triangulation 1"

static int num3(const cJSON *a, double out[3])
{
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) != 3) return -1;
    for (int i = 0; i < 3; i++) {
        const cJSON *x = cJSON_GetArrayItem(a, i);
        if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble)) return -1;
        out[i] = x->valuedouble;
    }
    return 0;
}

static int read_row(const char *path, const cJSON *r, int k, const float *tmpl_m, int nv0,
                    int32_t vid[3], float w[3], sp_err *err)
{
    double v[3], ww[3];
    const cJSON *kk = cJSON_GetObjectItemCaseSensitive(r, "k");
    if (!cJSON_IsObject(r) || !cJSON_IsNumber(kk) || kk->valuedouble != k)
        return sp_err_input(err, "%s: landmarks[%d]: expected an object with \"k\": %d", path, k, k);
    if (num3(cJSON_GetObjectItemCaseSensitive(r, "vertices"), v) ||
        num3(cJSON_GetObjectItemCaseSensitive(r, "weights"), ww))
        return sp_err_input(err, "%s: landmarks[%d]: \"vertices\" and \"weights\" must be lists of 3 numbers", path, k);
    int centre = (k == 468 || k == 473);
    if (centre && v[0] == -1 && v[1] == -1 && v[2] == -1) {
        for (int i = 0; i < 3; i++) { vid[i] = -1; w[i] = 0.0f; }
        return 0;
    }
    double sum = 0;
    for (int i = 0; i < 3; i++) {
        if (v[i] != floor(v[i]) || v[i] < 0 || v[i] >= nv0)
            return sp_err_input(err, "%s: landmarks[%d]: vertex %g is not a template row (0..%d)", path, k, v[i], nv0 - 1);
        if (ww[i] < -1e-6 || ww[i] > 1 + 1e-6)
            return sp_err_input(err, "%s: landmarks[%d]: weight %g is outside [0, 1]", path, k, ww[i]);
        sum += ww[i];
    }
    if (fabs(sum - 1) > 1e-3) return sp_err_input(err, "%s: landmarks[%d]: weights sum to %g, not 1", path, k, sum);
    const cJSON *tm = cJSON_GetObjectItemCaseSensitive(r, "template_m");
    if (!cJSON_IsArray(tm) || cJSON_GetArraySize(tm) != 3)
        return sp_err_input(err, "%s: landmarks[%d]: \"template_m\" must list the 3 rows' neutral positions", path, k);
    for (int i = 0; i < 3; i++) {
        double p[3];
        int row = (int)v[i];
        if (num3(cJSON_GetArrayItem(tm, i), p))
            return sp_err_input(err, "%s: landmarks[%d]: \"template_m\"[%d] is not 3 numbers", path, k, i);
        for (int c = 0; c < 3; c++)
            if (fabs(p[c] - tmpl_m[3 * row + c]) > 2e-5)
                return sp_err_input(err, "%s: landmarks[%d]: row %d is at (%g, %g, %g) in the file but (%g, %g, %g) on this "
                                    "template: the file was made for another template; remake it with tools/landmark-triangulate.sh",
                                    path, k, row, p[0], p[1], p[2], tmpl_m[3 * row], tmpl_m[3 * row + 1], tmpl_m[3 * row + 2]);
        vid[i] = row;
        w[i] = (float)ww[i];
    }
    return 0;
}

int hm_lmfile_read(const char *path, const float *tmpl_m, int nv0, int32_t *lm_vid, float *lm_w, sp_err *err)
{
    char *text = NULL;
    size_t len = 0;
    sp_err e;
    if (sp_file_read_all(path, &text, &len, &e))
        return sp_err_input(err, "%s: cannot read the landmark table (%s); it is part of the checkout "
                            "(model/head/landmarks_triangulated.json), or set SPHEAR_LANDMARKS", path, e.msg);
    cJSON *j = cJSON_ParseWithLength(text, len);
    free(text);
    int rc = -1;
    const cJSON *fmt = j ? cJSON_GetObjectItemCaseSensitive(j, "format") : NULL;
    const cJSON *rows = j ? cJSON_GetObjectItemCaseSensitive(j, "landmarks") : NULL;
    if (!j) sp_err_input(err, "%s: not valid JSON", path);
    else if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, LMF_FORMAT) != 0)
        sp_err_input(err, "%s: \"format\" is not \"%s\"", path, LMF_FORMAT);
    else if (!cJSON_IsArray(rows) || cJSON_GetArraySize(rows) != HM_N_LANDMARKS)
        sp_err_input(err, "%s: \"landmarks\" is not a list of %d rows", path, HM_N_LANDMARKS);
    else {
        rc = 0;
        for (int k = 0; k < HM_N_LANDMARKS && !rc; k++)
            rc = read_row(path, cJSON_GetArrayItem(rows, k), k, tmpl_m, nv0, lm_vid + 3 * k, lm_w + 3 * k, err);
    }
    cJSON_Delete(j);
    return rc;
}
