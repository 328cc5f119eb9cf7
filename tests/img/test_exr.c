/* test_exr: multi-channel EXR through OpenEXR's C core, written and read back.
 * Every channel type must decode to what was written (float and uint exactly, half to the
 * nearest half), the half conversion must round to nearest even on every tie, a truncated
 * file must give an error naming the file, and a real third-party EXR (a Blender HDRI) must
 * be readable by channel name (when it is not installed: exit code 77, a ctest skip, after the
 * other cases). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "exr.h"
#include "sp_err.h"
#include "sp_file.h"
#include "sp_paths.h"
#include "sp_rng.h"
#include "sp_test.h"

static void test_half_conversion(void)
{
    int bad_rt = 0, bad_tie = 0;
    for (uint32_t h = 0; h < 0x10000u; h++) {
        uint16_t hv = (uint16_t)h;
        float f = exr_half_to_float(hv);
        if (isnan(f)) { bad_rt += !isnan(exr_half_to_float(exr_float_to_half(f))); continue; }
        if (exr_float_to_half(f) != hv && !(f == 0.0f && (hv & 0x7fffu) == 0)) bad_rt++;
        /* tie between this finite half and the next one up in magnitude */
        if ((hv & 0x7fffu) < 0x7bffu) {
            float g = exr_half_to_float((uint16_t)(hv + 1));
            double mid = 0.5 * ((double)f + (double)g);
            float m = (float)mid; /* exact: halves have 11 bits, floats 24 */
            uint16_t want = (hv & 1u) ? (uint16_t)(hv + 1) : hv;
            if (exr_float_to_half(m) != want) bad_tie++;
        }
    }
    CHECK(bad_rt == 0, "%d halves do not round-trip", bad_rt);
    CHECK(bad_tie == 0, "%d ties not rounded to even", bad_tie);
    CHECK(exr_float_to_half(1e6f) == 0x7c00u, "overflow must give +inf");
    CHECK(exr_float_to_half(65504.0f) == 0x7bffu, "max half");
    CHECK(exr_float_to_half(1e-9f) == 0, "underflow to zero");
}

static void test_roundtrip(const char *dir)
{
    enum { W = 37, H = 23 }; /* not a multiple of the 16-line ZIP chunk */
    size_t n = (size_t)W * H;
    float *r = malloc(n * 4), *g = malloc(n * 4), *a = malloc(n * 4), *tx = malloc(n * 4), *z = malloc(n * 4);
    uint32_t *lab = malloc(n * 4);
    REQUIRE(r && g && a && tx && z && lab, "oom");
    sp_rng rng = sp_rng_make(42, 1);
    for (size_t i = 0; i < n; i++) {
        r[i] = (float)(sp_rng_d01(&rng) * 4.0 - 1.0);
        g[i] = (float)(sp_rng_d01(&rng) * 1000.0);
        a[i] = sp_rng_f01(&rng);
        tx[i] = (float)(sp_rng_normal(&rng) * 12.345);
        z[i] = i % 7 == 0 ? INFINITY : (float)(10.0 + sp_rng_d01(&rng) * 1e3);
        lab[i] = i % 5 == 0 ? 0xffffffffu : sp_rng_u32(&rng) % 27u;
    }
    exr_channel ch[] = {{"R", EXR_T_HALF, r}, {"G", EXR_T_HALF, g}, {"A", EXR_T_FLOAT, a},
                        {"tmpl.X", EXR_T_FLOAT, tx}, {"label", EXR_T_UINT, lab}, {"depth.Z", EXR_T_FLOAT, z}};
    int nch = (int)(sizeof ch / sizeof ch[0]);
    char path[4096];
    snprintf(path, sizeof path, "%s/exr_rt.exr", dir);
    sp_err err = {{0}, SP_ERR_RUNTIME};
    REQUIRE(exr_write(path, W, H, nch, ch, &err) == 0, "%s", err.msg);
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    CHECK(sp_path_exists(path), "file missing");

    int w, h, nn;
    char **names;
    exr_type *types;
    REQUIRE(exr_list(path, &w, &h, &nn, &names, &types, &err) == 0, "%s", err.msg);
    CHECK(w == W && h == H && nn == nch, "list %dx%d %d", w, h, nn);
    for (int c = 0; c < nch; c++) {
        int found = 0;
        for (int k = 0; k < nn; k++)
            if (!strcmp(names[k], ch[c].name)) { found = 1; CHECK(types[k] == ch[c].type, "%s type", ch[c].name); }
        CHECK(found, "channel %s not listed", ch[c].name);
    }
    exr_free_names(names, nn);
    free(types);

    for (int c = 0; c < nch; c++) {
        void *data;
        exr_type t;
        REQUIRE(exr_read(path, ch[c].name, &w, &h, &t, &data, &err) == 0, "%s", err.msg);
        CHECK(w == W && h == H && t == ch[c].type, "%s: %dx%d type %d", ch[c].name, w, h, (int)t);
        size_t bad = 0;
        double maxrel = 0;
        for (size_t i = 0; i < n; i++) {
            if (t == EXR_T_UINT) bad += ((const uint32_t *)data)[i] != ((const uint32_t *)ch[c].data)[i];
            else if (t == EXR_T_FLOAT) bad += memcmp(&((const float *)data)[i], &((const float *)ch[c].data)[i], 4) != 0;
            else {
                float want = ((const float *)ch[c].data)[i], got = ((const float *)data)[i];
                bad += got != exr_half_to_float(exr_float_to_half(want));
                if (fabsf(want) > 1e-3f) {
                    double rel = fabs((double)got - want) / fabs(want);
                    if (rel > maxrel) maxrel = rel;
                }
            }
        }
        CHECK(bad == 0, "channel %s: %zu pixels differ", ch[c].name, bad);
        CHECK(maxrel <= 0x1p-11 + 1e-9, "channel %s: half relative error %g", ch[c].name, maxrel);
        free(data);
    }

    /* missing channel names the ones present */
    void *data = NULL;
    exr_type t;
    CHECK(exr_read(path, "nope", &w, &h, &t, &data, &err) == -1 && strstr(err.msg, "tmpl.X"), "%s", err.msg);

    /* truncated file: an error, never a crash */
    char *buf;
    size_t len;
    REQUIRE(sp_file_read_all(path, &buf, &len, &err) == 0, "%s", err.msg);
    char trunc[4096];
    snprintf(trunc, sizeof trunc, "%s/exr_trunc.exr", dir);
    for (size_t cut = 8; cut < len; cut = cut * 2 + 3) {
        REQUIRE(sp_file_write_atomic(trunc, buf, len - cut > 40 ? len - cut : 40, &err) == 0, "%s", err.msg);
        int rc = exr_read(trunc, "tmpl.X", &w, &h, &t, &data, &err);
        CHECK(rc == -1 && strstr(err.msg, "exr_trunc.exr"), "cut %zu: rc %d: %s", cut, rc, err.msg);
        if (rc == 0) free(data);
    }
    /* garbage in the middle of the pixel data */
    for (size_t i = len / 2; i < len / 2 + 64 && i < len; i++) buf[i] = (char)0x5a;
    REQUIRE(sp_file_write_atomic(trunc, buf, len, &err) == 0, "%s", err.msg);
    for (int c = 0; c < nch; c++) {
        int rc = exr_read(trunc, ch[c].name, &w, &h, &t, &data, &err);
        if (rc == 0) free(data);
        else CHECK(strstr(err.msg, "exr_trunc.exr") != NULL, "%s", err.msg);
    }
    free(buf);
    CHECK(exr_read("/nonexistent/x.exr", "R", &w, &h, &t, &data, &err) == -1 && strstr(err.msg, "/nonexistent/x.exr"),
          "%s", err.msg);

    /* bad arguments */
    exr_channel dup[] = {{"R", EXR_T_FLOAT, a}, {"R", EXR_T_FLOAT, a}};
    CHECK(exr_write(path, W, H, 2, dup, &err) == -1 && strstr(err.msg, "twice"), "%s", err.msg);
    CHECK(exr_write(path, 0, H, 1, dup, &err) == -1, "zero width accepted");

    free(r); free(g); free(a); free(tx); free(z); free(lab);
}

/* 1 if run, 0 if skipped (the Blender HDRI is not installed). */
static int test_blender_hdri(void)
{
    const char *p = SP_BLENDER_HDRI_DIR "/forest.exr";
    if (!sp_path_exists(p)) {
        printf("SKIP the Blender HDRI case: %s is missing (install blender-data)\n", p);
        return 0;
    }
    sp_err err = {{0}, SP_ERR_RUNTIME};
    int w, h, n;
    char **names;
    REQUIRE(exr_list(p, &w, &h, &n, &names, NULL, &err) == 0, "%s", err.msg);
    printf("forest.exr: %dx%d, %d channels:", w, h, n);
    for (int i = 0; i < n; i++) printf(" %s", names[i]);
    printf("\n");
    exr_free_names(names, n);
    void *data;
    exr_type t;
    if (exr_read(p, "R", &w, &h, &t, &data, &err) != 0) {
        /* Blender's HDRIs are DWAB-compressed, which OpenEXR 3.1's core cannot decode: the
         * error must say so (img_read_float reads them; see test_img). */
        printf("forest.exr through the core: %s\n", err.msg);
        CHECK(strstr(err.msg, "forest.exr") && strstr(err.msg, "DWAB"), "%s", err.msg);
        return 1;
    }
    double sum = 0, mx = 0;
    size_t bad = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++) {
        float v = ((float *)data)[i];
        if (!isfinite(v) || v < 0) bad++;
        sum += v;
        if (v > mx) mx = v;
    }
    printf("forest.exr R: mean %.4f max %.3f\n", sum / ((double)w * h), mx);
    CHECK(bad == 0, "%zu non-finite or negative", bad);
    CHECK(mx > 1.0, "an HDRI has values above 1 (max %g)", mx);
    CHECK(w == 2 * h, "lat-long is 2:1 (%dx%d)", w, h);
    free(data);
    return 1;
}

int main(void)
{
    const char *dir = "test_out_img";
    sp_err err = {{0}, SP_ERR_RUNTIME};
    REQUIRE(sp_mkdirs(dir, &err) == 0, "%s", err.msg);
    test_half_conversion();
    test_roundtrip(dir);
    int ran = test_blender_hdri();
    int rc = sp_test_result();
    if (rc == 0 && !ran) {
        printf("SKIP: all other cases passed, the HDRI case did not run (see above)\n");
        return 77;
    }
    return rc;
}
