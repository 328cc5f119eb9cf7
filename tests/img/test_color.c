/* test_color: the display transforms of our in-code OCIO config.
 * sRGB view: exact quantised sRGB OETF (0 -> 0, 0.5 -> 188, 1 -> 255, and every level against
 * the analytic formula); ACES view: monotone, tone-mapped, 0.18 to a mid grey; alpha handling;
 * dither keeps the mean and is deterministic; results equal across threads. */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "sp_err.h"
#include "sp_test.h"

static double srgb_oetf(double v)
{
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

static uint8_t grey8(const col_display *d, float v)
{
    float rgb[3] = {v, v, v};
    uint8_t o[3];
    col_display_apply(d, rgb, NULL, 1, o);
    return o[1];
}

static void test_srgb(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    col_display *d = col_display_new("srgb", &err);
    REQUIRE(d, "%s", err.msg);
    CHECK(grey8(d, 0.0f) == 0, "0 -> %d", grey8(d, 0.0f));
    CHECK(grey8(d, 1.0f) == 255, "1 -> %d", grey8(d, 1.0f));
    CHECK(grey8(d, 0.5f) == 188, "0.5 -> %d (sRGB 0.7354 * 255 = 187.5)", grey8(d, 0.5f));
    CHECK(grey8(d, 0.18f) == 118, "0.18 -> %d", grey8(d, 0.18f));
    CHECK(grey8(d, 7.0f) == 255 && grey8(d, -1.0f) == 0 && grey8(d, NAN) == 0, "clipping");
    /* every level: a linear ramp, compared with the analytic OETF away from rounding ties */
    enum { N = 20000 };
    static float rgb[N * 3];
    static uint8_t out[N * 3];
    for (int i = 0; i < N; i++) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = (float)i / (N - 1);
    col_display_apply(d, rgb, NULL, N, out);
    int bad = 0, chroma = 0;
    for (int i = 0; i < N; i++) {
        double e = srgb_oetf((double)i / (N - 1)) * 255.0;
        double frac = e - floor(e);
        if (fabs(frac - 0.5) > 1e-3 && out[3 * i] != (uint8_t)floor(e + 0.5)) bad++;
        chroma += out[3 * i] != out[3 * i + 1] || out[3 * i + 1] != out[3 * i + 2];
    }
    CHECK(bad == 0, "%d ramp values differ from the sRGB formula", bad);
    CHECK(chroma == 0, "%d greys got a tint (Rec.709->XYZ->sRGB must be identity on primaries)", chroma);
    /* primaries stay primaries: Rec.709 and sRGB share them */
    float red[3] = {1, 0, 0};
    uint8_t o[3];
    col_display_apply(d, red, NULL, 1, o);
    CHECK(o[0] == 255 && o[1] == 0 && o[2] == 0, "red -> %d %d %d", o[0], o[1], o[2]);
    col_display_free(d);
}

static void test_aces(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    col_display *d = col_display_new("aces", &err);
    REQUIRE(d, "%s", err.msg);
    float prev = -1.0f;
    int nonmono = 0;
    for (int i = 0; i <= 400; i++) {
        float v = powf(10.0f, -4.0f + 7.0f * (float)i / 400.0f), rgb[3] = {v, v, v}, o[3];
        col_display_apply1(d, rgb, o);
        if (o[1] < prev - 1e-6f) nonmono++;
        prev = o[1];
    }
    CHECK(nonmono == 0, "ACES view not monotone at %d steps", nonmono);
    float g[3] = {0.18f, 0.18f, 0.18f}, o[3];
    col_display_apply1(d, g, o);
    printf("aces: 0.18 -> %.4f (%d/255)\n", o[1], grey8(d, 0.18f));
    CHECK(o[1] > 0.33f && o[1] < 0.45f, "mid grey 0.18 -> %g", o[1]);
    CHECK(fabsf(o[0] - o[1]) < 0.01f && fabsf(o[2] - o[1]) < 0.01f, "grey stays neutral: %g %g %g", o[0], o[1], o[2]);
    float one[3] = {1, 1, 1};
    col_display_apply1(d, one, o);
    printf("aces: 1.0 -> %.4f\n", o[1]);
    CHECK(o[1] < 0.95f && o[1] > 0.7f, "ACES tone-maps 1.0 below white: %g", o[1]);
    float big[3] = {200, 200, 200};
    col_display_apply1(d, big, o);
    CHECK(o[1] > 0.97f, "200 -> %g (near white)", o[1]);
    CHECK(grey8(d, 0.0f) <= 1, "black stays black: %d", grey8(d, 0.0f));
    col_display_free(d);
    CHECK(col_display_new("filmic", &err) == NULL && strstr(err.msg, "filmic") && strstr(err.msg, "aces"), "%s",
          err.msg);
}

static void test_alpha_dither(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    col_display *d = col_display_new("srgb", &err);
    REQUIRE(d, "%s", err.msg);
    /* premultiplied half-covered 0.5 grey -> straight 188 with alpha 128 */
    float rgb[6] = {0.25f, 0.25f, 0.25f, 0, 0, 0}, a[2] = {0.5f, 0.0f};
    uint8_t o[8];
    col_display_apply(d, rgb, a, 2, o);
    CHECK(o[0] == 188 && o[3] == 128, "premultiplied edge -> %d a %d", o[0], o[3]);
    CHECK(o[4] == 0 && o[7] == 0, "empty pixel -> %d a %d", o[4], o[7]);

    /* dither: mean kept, deterministic, 0 and 1 exact */
    enum { N = 65536 };
    static float flat[N * 3];
    static uint8_t q1[N * 3], q2[N * 3], q0[N * 3], qp[N * 3];
    float lin = 0.1f; /* sRGB 0.3492 -> 89.05 levels */
    for (int i = 0; i < N * 3; i++) flat[i] = lin;
    col_display_apply_dither(d, flat, NULL, N, 1234, 0, q1);
    col_display_apply_dither(d, flat, NULL, N, 1234, 0, q2);
    col_display_apply_dither(d, flat, NULL, N, 0, 0, q0);
    col_display_apply(d, flat, NULL, N, qp);
    CHECK(!memcmp(q1, q2, sizeof q1), "dither not deterministic");
    CHECK(!memcmp(q0, qp, sizeof q0), "seed 0 must equal no dither");
    double mean = 0;
    int distinct = 0, seen[256] = {0};
    for (int i = 0; i < N * 3; i++) { mean += q1[i]; if (!seen[q1[i]]++) distinct++; }
    mean /= N * 3.0;
    double want = srgb_oetf(lin) * 255.0;
    printf("dither: mean %.3f, exact %.3f, %d levels used\n", mean, want, distinct);
    CHECK(fabs(mean - want) < 0.02, "dithered mean %.3f vs %.3f", mean, want);
    CHECK(distinct >= 2 && distinct <= 3, "dither spread %d levels", distinct);
    /* chunked conversion with first_index gives the same bytes */
    col_display_apply_dither(d, flat, NULL, 1000, 1234, 0, q2);
    col_display_apply_dither(d, flat + 3000, NULL, N - 1000, 1234, 1000, q2 + 3000);
    CHECK(!memcmp(q1, q2, sizeof q1), "chunked dither differs");
    float zero[3] = {0, 0, 0}, one[3] = {1, 1, 1};
    uint8_t z[3], w[3];
    col_display_apply_dither(d, zero, NULL, 1, 99, 5, z);
    col_display_apply_dither(d, one, NULL, 1, 99, 5, w);
    CHECK(z[0] == 0 && w[0] == 255, "dither moved black/white: %d %d", z[0], w[0]);
    col_display_free(d);
}

typedef struct job {
    const col_display *d;
    const float *rgb;
    int n;
    uint8_t *out;
} job;

static void *run_job(void *p)
{
    job *j = p;
    for (int rep = 0; rep < 4; rep++) col_display_apply(j->d, j->rgb, NULL, j->n, j->out);
    return NULL;
}

static void test_threads(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    col_display *d = col_display_new("aces", &err);
    REQUIRE(d, "%s", err.msg);
    enum { N = 50000 };
    float *rgb = malloc(sizeof(float) * N * 3);
    uint8_t *ref = malloc(N * 3), *o1 = malloc(N * 3), *o2 = malloc(N * 3);
    for (int i = 0; i < N * 3; i++) rgb[i] = (float)(((unsigned)i * 2654435761u) % 10007u) / 2000.0f;
    col_display_apply(d, rgb, NULL, N, ref);
    job j1 = {d, rgb, N, o1}, j2 = {d, rgb, N, o2};
    pthread_t t1, t2;
    pthread_create(&t1, NULL, run_job, &j1);
    pthread_create(&t2, NULL, run_job, &j2);
    pthread_join(t1, NULL);
    pthread_join(t2, NULL);
    CHECK(!memcmp(ref, o1, N * 3) && !memcmp(ref, o2, N * 3), "results differ across threads");
    free(rgb); free(ref); free(o1); free(o2);
    col_display_free(d);
}

int main(void)
{
    test_srgb();
    test_aces();
    test_alpha_dither();
    test_threads();
    return sp_test_result();
}
