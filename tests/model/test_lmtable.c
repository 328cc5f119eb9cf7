/* test_lmtable: `model build` takes its landmark table from the committed
 * model/head/landmarks_triangulated.json, and refuses a missing or corrupt one.
 *
 * 1. Every face landmark k of the built model (SPHEAR_MODEL, neutral head) equals the barycentric
 *    combination of the file's rows at the file's own template positions (template_m).
 * 2. `sphear-gen model build` with SPHEAR_LANDMARKS pointing at a missing file, at a truncated
 *    copy, and at a copy whose row 1 names another vertex exits 3 (bad input) naming the file. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "hm.h"
#include "sp_file.h"
#include "sp_test.h"

static char *slurp(const char *path, size_t *len)
{
    char *t = NULL;
    sp_err e;
    return sp_file_read_all(path, &t, len, &e) ? NULL : t;
}

/* runs `sphear-gen model build` with SPHEAR_LANDMARKS=table; returns its exit code, stderr in log */
static int build_with(const char *bin, const char *table, const char *out, const char *log)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "SPHEAR_LANDMARKS='%s' '%s' model build -o '%s' >/dev/null 2>'%s'", table, bin, out, log);
    int rc = system(cmd);
    return (rc >= 0 && WIFEXITED(rc)) ? WEXITSTATUS(rc) : -1;
}

static void expect_refused(const char *bin, const char *table, const char *out, const char *log, const char *what)
{
    int rc = build_with(bin, table, out, log);
    size_t n = 0;
    char *msg = slurp(log, &n);
    printf("%s: exit %d: %s", what, rc, msg ? msg : "(no stderr)\n");
    CHECK(rc == 3, "%s: model build exited %d, expected 3 (bad input)", what, rc);
    CHECK(msg && strstr(msg, table), "%s: the error does not name %s", what, table);
    CHECK(!sp_path_exists(out), "%s: a model file was written", what);
    free(msg);
}

int main(void)
{
    const char *model = sp_test_need_env("SPHEAR_MODEL");
    const char *src = sp_test_need_env("SPHEAR_SOURCE_DIR");
    const char *bin = sp_test_need_env("SPHEAR_BIN");
    char table[4096];
    snprintf(table, sizeof table, "%s/model/head/landmarks_triangulated.json", src);
    size_t len = 0;
    char *text = slurp(table, &len);
    REQUIRE(text, "%s: missing (it is part of the checkout)", table);
    cJSON *j = cJSON_ParseWithLength(text, len);
    REQUIRE(j, "%s: not JSON", table);
    const cJSON *rows = cJSON_GetObjectItemCaseSensitive(j, "landmarks");
    REQUIRE(cJSON_GetArraySize(rows) == HM_N_LANDMARKS, "%s: %d rows", table, cJSON_GetArraySize(rows));

    hm_model *m;
    sp_err err;
    REQUIRE(hm_model_load(model, &m, &err) == 0, "%s", err.msg);
    hm_head *h = hm_head_new(m);
    REQUIRE(h, "head");
    double worst = 0;
    int n_tri = 0, n_checked = 0;
    for (int k = 0; k < 468; k++) {
        const cJSON *r = cJSON_GetArrayItem(rows, k);
        const cJSON *w = cJSON_GetObjectItemCaseSensitive(r, "weights");
        const cJSON *tm = cJSON_GetObjectItemCaseSensitive(r, "template_m");
        const cJSON *s = cJSON_GetObjectItemCaseSensitive(r, "source");
        REQUIRE(cJSON_GetArraySize(w) == 3 && cJSON_GetArraySize(tm) == 3, "row %d", k);
        if (cJSON_IsString(s) && strcmp(s->valuestring, "triangulated") == 0) n_tri++;
        double p[3] = {0, 0, 0};
        for (int i = 0; i < 3; i++)
            for (int c = 0; c < 3; c++)
                p[c] += cJSON_GetArrayItem(w, i)->valuedouble * cJSON_GetArrayItem(cJSON_GetArrayItem(tm, i), c)->valuedouble;
        double d = sqrt(pow(p[0] - h->lm3d[3 * k], 2) + pow(p[1] - h->lm3d[3 * k + 1], 2) + pow(p[2] - h->lm3d[3 * k + 2], 2));
        if (d > worst) worst = d;
        n_checked++;
    }
    printf("built model vs %s: %d face landmarks (%d triangulated), worst %.4f mm\n", table, n_checked, n_tri, 1e3 * worst);
    CHECK(worst < 2e-5, "a built landmark is %.3f mm from the file's barycentric point", 1e3 * worst);
    hm_head_free(h);
    hm_model_free(m);

    /* refusals */
    char out[4096], log[4096], bad[4096];
    snprintf(out, sizeof out, "test_lmtable.out.safetensors");
    snprintf(log, sizeof log, "test_lmtable.log");
    snprintf(bad, sizeof bad, "test_lmtable.bad.json");
    remove(out);
    expect_refused(bin, "test_lmtable.does-not-exist.json", out, log, "missing");
    FILE *f = fopen(bad, "wb");
    REQUIRE(f && fwrite(text, 1, len / 2, f) == len / 2 && fclose(f) == 0, "write %s", bad);
    expect_refused(bin, bad, out, log, "truncated");
    /* row 1 moved to another vertex (its template_m no longer matches the template) */
    cJSON *r1 = cJSON_GetArrayItem(rows, 1);
    cJSON *v1 = cJSON_GetObjectItemCaseSensitive(r1, "vertices");
    cJSON *first = cJSON_GetArrayItem(v1, 0);
    cJSON_SetNumberValue(first, first->valuedouble + 1);
    char *moved = cJSON_PrintUnformatted(j);
    REQUIRE(moved, "print");
    f = fopen(bad, "wb");
    REQUIRE(f && fputs(moved, f) >= 0 && fclose(f) == 0, "write %s", bad);
    expect_refused(bin, bad, out, log, "moved row");
    free(moved);
    remove(bad);
    remove(log);
    cJSON_Delete(j);
    free(text);
    return sp_test_result();
}
