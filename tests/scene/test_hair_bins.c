/* test_hair_bins: melanin bins and widening of gen/scene's strands (no model needed).
 *
 * 100 strands with 100 different eumelanin bins get 100 HAIR materials, each strand the bin of
 * its own colour (the old code silently put every strand past the 64th bin into the 64th);
 * strands of equal colour share a bin; non-finite or negative melanin is an input error;
 * widening scales scalp strands only, to the coverage of a full head, at most 4x; the hair
 * materials' R lobe width and shift lie in Marschner et al.'s measured ranges. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hr_gen.h"
#include "rt.h"
#include "sc_hair.h"
#include "sp_labels.h"
#include "sp_test.h"

/* n strands of 2 points; strand i has eumelanin eu[i], pheomelanin 0.1, label lab(i). */
static void make(hr_strands *s, int n, const float *eu, int hair_every)
{
    memset(s, 0, sizeof *s);
    s->nstrands = n;
    s->npoints = 2L * n;
    s->count = malloc(sizeof(int) * (size_t)n);
    s->first = malloc(sizeof(long) * (size_t)n);
    s->xyz = malloc(sizeof(float) * 6 * (size_t)n);
    s->radius = malloc(sizeof(float) * 2 * (size_t)n);
    s->label = malloc((size_t)n);
    s->melanin = malloc(sizeof(float) * 2 * (size_t)n);
    for (int i = 0; i < n; i++) {
        s->count[i] = 2;
        s->first[i] = 2L * i;
        float x = 0.001f * (float)i;
        float p[6] = {x, 0, 0, x, 0.05f, 0};
        memcpy(s->xyz + 6 * i, p, sizeof p);
        s->radius[2 * i] = s->radius[2 * i + 1] = 1e-4f;
        s->label[i] = (unsigned char)(i % hair_every == 0 ? SP_LABEL_HAIR : SP_LABEL_FACIAL_HAIR);
        s->melanin[2 * i] = eu[i];
        s->melanin[2 * i + 1] = 0.1f;
    }
}

static void release(hr_strands *s)
{
    free(s->count);
    free(s->first);
    free(s->xyz);
    free(s->radius);
    free(s->label);
    free(s->melanin);
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    enum { N = 100 };
    float eu[N];
    for (int i = 0; i < N; i++) eu[i] = expf((float)(i - 20) / 6.f) - 0.02f + 1e-4f; /* bin ke = i - 20 */
    hr_strands s;
    make(&s, N, eu, 1);
    int32_t bin[N];
    float *mel = NULL;
    int nb = 0;
    REQUIRE(sc_hair_bins(&s, bin, &mel, &nb, &err) == 0, "%s", err.msg);
    CHECK(nb == N, "%d bins for %d distinct colours", nb, N);
    int wrong = 0;
    for (int i = 0; i < N; i++) {
        REQUIRE(bin[i] >= 0 && bin[i] < nb, "strand %d: bin %d out of range", i, bin[i]);
        float be = mel[2 * bin[i]], bp = mel[2 * bin[i] + 1];
        /* the bin centre is within half a bin (1/12 in 6 ln(eu + 0.02)) of the strand */
        float de = fabsf(6.f * logf(be + 0.02f) - 6.f * logf(eu[i] + 0.02f));
        if (de > 0.5f || fabsf(bp - 0.1f) > 1.f / 12.f) wrong++;
    }
    CHECK(wrong == 0, "%d strands got the material of another colour bin", wrong);
    free(mel);

    /* a real scene: one material per bin */
    rt_device *dev = rt_device_new(1, &err);
    REQUIRE(dev, "%s", err.msg);
    rt_scene *sc = rt_scene_new(dev, NULL, &err);
    REQUIRE(sc, "%s", err.msg);
    int nm = sc_add_strands(sc, &s, 1, SC_HAIR_BASIS, &err);
    CHECK(nm == N, "sc_add_strands added %d hair materials for %d bins (%s)", nm, N, nm < 0 ? err.msg : "");
    /* the lobes against Marschner et al. 2003: R width 5-10 deg, R shift -5..-10 deg (Chiang: width
     * sqrt(v(beta_m)), shift -2 x cuticle tilt) */
    int nhair = 0;
    for (int i = 0; i < rt_scene_material_count(sc); i++) {
        const rt_material *m = rt_scene_material(sc, i);
        if (!m || m->type != RT_MAT_HAIR) continue;
        nhair++;
        double b = m->hair_roughness, w = (0.726 * b + 0.812 * b * b + 3.7 * pow(b, 20)) * 180.0 / 3.14159265358979;
        double shift = -2.0 * m->cuticle_tilt_deg;
        CHECK(w >= 5.0 && w <= 10.0, "hair material %d: R lobe width %.1f deg outside the measured 5-10", i, w);
        CHECK(shift <= -5.0 && shift >= -10.0, "hair material %d: R shift %.1f deg outside the measured -5..-10", i, shift);
    }
    CHECK(nhair == N, "%d hair materials", nhair);
    REQUIRE(rt_scene_commit(sc, &err) == 0, "%s", err.msg);
    rt_scene_free(sc);
    release(&s);

    /* equal colours share a bin */
    float same[N];
    for (int i = 0; i < N; i++) same[i] = i % 2 ? 1.3f : 6.0f;
    make(&s, N, same, 1);
    REQUIRE(sc_hair_bins(&s, bin, &mel, &nb, &err) == 0, "%s", err.msg);
    CHECK(nb == 2, "%d bins for 2 colours", nb);
    free(mel);
    /* invalid melanin */
    s.melanin[2 * 7] = NAN;
    err.kind = SP_ERR_RUNTIME;
    CHECK(sc_hair_bins(&s, bin, &mel, &nb, &err) == -1 && err.kind == SP_ERR_INPUT, "NaN melanin accepted");
    s.melanin[2 * 7] = -1.f;
    CHECK(sc_hair_bins(&s, bin, &mel, &nb, &err) == -1, "negative melanin accepted");
    release(&s);

    /* widening: 100 strands, every other one scalp hair -> 50 scalp strands -> capped at 4x */
    make(&s, N, same, 2);
    float f = sc_hair_widen(&s);
    CHECK(f == 4.f, "widen factor %g for 50 scalp strands, expected the cap 4", (double)f);
    CHECK(s.radius[0] == 4.f * 1e-4f && s.radius[2] == 1e-4f, "radii after widening: scalp %g, facial %g", (double)s.radius[0],
          (double)s.radius[2]);
    release(&s);
    CHECK(sc_hair_lod_budget(10.f) == 2000 && sc_hair_lod_budget(200.f) == 20000, "LOD budget");

    rt_device_free(dev);
    return sp_test_result();
}
