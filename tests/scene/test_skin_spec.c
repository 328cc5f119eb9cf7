/* test_skin_spec: the skin's specular layer against measurements (issue 18, no model needed).
 *
 * The skin preset's Fresnel at normal incidence is that of n ~1.4 (0.028 +- 0.003); its two
 * lobes are a main one with alpha in the measured 0.25-0.45 and a broad 15% one at alpha ~0.6;
 * on the face map (synthetic surface, known UV layout) the oily forehead's roughness is below
 * the cheek's and the face's median alpha lies in the measured range; and the mirror-direction
 * peak of the specular (the "wet mannequin" highlight) is at most half of the old preset's; the
 * grazing tint (the cheap subsurface look) follows each skin type's spectral albedo. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ap.h"
#include "rt.h"
#include "rt_bsdf.h"
#include "sc_head.h"
#include "sp_rng.h"
#include "sp_test.h"

static float box_mean1(const ap_image *im, float u0, float v0, float u1, float v1)
{
    double s = 0;
    int n = 0;
    for (int j = (int)(v0 * (float)im->h); j < (int)(v1 * (float)im->h); j++)
        for (int i = (int)(u0 * (float)im->w); i < (int)(u1 * (float)im->w); i++, n++)
            s += im->data[(size_t)j * (size_t)im->w + (size_t)i];
    return (float)(s / (n ? n : 1));
}

static int cmpf(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* Specular f cos at wo = wi = n (the highlight's peak), diffuse part removed. */
static float peak_spec(const rt_material *m, float rough)
{
    rt_bsdf b;
    memset(&b, 0, sizeof b);
    rt_bsdf_layered_from_material(&b, m, sp_v3_make(0, 0, 0), rough);
    b.n = b.ng = sp_v3_make(0, 0, 1);
    b.t = sp_v3_make(1, 0, 0);
    b.b = sp_v3_make(0, 1, 0);
    sp_v3 w = sp_v3_make(0, 0, 1);
    float pdf;
    return rt_bsdf_eval(&b, w, w, &pdf).x;
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    rt_device *dev = rt_device_new(1, &err);
    REQUIRE(dev, "%s", err.msg);
    rt_scene *sc = rt_scene_new(dev, NULL, &err);
    REQUIRE(sc, "%s", err.msg);
    int ids[SC_MAT_COUNT];
    REQUIRE(sc_head_materials(sc, NULL, ids, &err) == 0, "%s", err.msg);
    const rt_material *skin = rt_scene_material(sc, ids[SC_MAT_FACE]);
    REQUIRE(skin && skin->type == RT_MAT_LAYERED, "skin material");
    rt_bsdf b;
    memset(&b, 0, sizeof b);
    rt_bsdf_layered_from_material(&b, skin, sp_v3_make(0.5f, 0.4f, 0.3f), skin->roughness);
    printf("skin F0 %.4f alpha1 %.3f alpha2 %.3f mix2 %.2f\n", (double)b.f0, (double)b.alpha1, (double)b.alpha2,
           (double)b.mix2);
    CHECK(fabsf(b.f0 - 0.028f) <= 0.003f, "skin F0 %.4f, expected 0.028 +- 0.003 (n ~1.4)", (double)b.f0);
    CHECK(b.alpha1 >= 0.25f && b.alpha1 <= 0.45f, "main lobe alpha %.3f outside the measured 0.25-0.45", (double)b.alpha1);
    CHECK(fabsf(b.alpha2 - 0.6f) < 0.05f && fabsf(b.mix2 - 0.15f) < 0.01f, "broad lobe alpha %.3f weight %.2f",
          (double)b.alpha2, (double)b.mix2);

    /* the old preset: main lobe from the map (alpha 0.25 at the mean base roughness 0.5) plus
     * 15% at roughness 0.3 */
    rt_material old = *skin;
    old.roughness2 = 0.3f;
    float p_old = peak_spec(&old, 0.5f), p_new = peak_spec(skin, skin->roughness);
    printf("highlight peak: old %.3f new %.3f\n", (double)p_old, (double)p_new);
    CHECK(p_new < 0.5f * p_old, "highlight peak %.3f not below half the old %.3f", (double)p_new, (double)p_old);

    /* the face map: T-zone sharper than the cheeks, alpha in the measured range */
    ap_surface surf;
    void *synth = NULL;
    REQUIRE(ap_surface_synthetic(&surf, &synth, &err) == 0, "%s", err.msg);
    const int RES = 256;
    ap_raster *r = NULL;
    REQUIRE(ap_surface_raster(&surf, RES, &r, &err) == 0, "%s", err.msg);
    ap_params p;
    ap_params_default(&p);
    p.resolution = RES;
    p.oiliness = 0.8f;
    ap_maps m;
    memset(&m, 0, sizeof m);
    REQUIRE(ap_generate(&p, 5, r, 1, &m, &err) == 0, "%s", err.msg);
    const ap_image *rg = &m.roughness[AP_TILE_FACE];
    /* synthetic face: u = 0.5 + x/0.17, v = 0.5 + y/0.24 (as tests/appearance/test_maps.c) */
    float cu = 0.5f + 0.045f / 0.17f, cv = 0.5f - 0.01f / 0.24f;
    float cheek = box_mean1(rg, cu - 0.02f, cv - 0.02f, cu + 0.02f, cv + 0.02f);
    float fore = box_mean1(rg, 0.48f, 0.5f + 0.075f / 0.24f, 0.52f, 0.5f + 0.085f / 0.24f);
    printf("roughness: forehead %.3f (alpha %.3f), cheek %.3f (alpha %.3f)\n", (double)fore, (double)(fore * fore),
           (double)cheek, (double)(cheek * cheek));
    CHECK(fore < cheek * 0.95f, "forehead roughness %.3f not below the cheek's %.3f", (double)fore, (double)cheek);
    size_t n = (size_t)rg->w * (size_t)rg->h;
    float *v = malloc(sizeof *v * n);
    REQUIRE(v, "out of memory");
    memcpy(v, rg->data, sizeof *v * n);
    qsort(v, n, sizeof *v, cmpf);
    float med = v[n / 2];
    printf("face median roughness %.3f (alpha %.3f)\n", (double)med, (double)(med * med));
    CHECK(med * med >= 0.25f && med * med <= 0.45f, "median alpha %.3f outside the measured 0.25-0.45", (double)(med * med));
    free(v);

    /* the grazing tint per skin type from the spectral model: red the largest channel, every
     * channel in (0, 1] (it only removes energy), more saturated than the skin's own albedo,
     * and for type II near the old fixed tint (1, 0.45, 0.35) */
    float tint_b1 = 0;
    for (int t = 1; t <= 6; t++) {
        ap_params q;
        q.resolution = RES;
        sp_rng rng = sp_rng_make(3, (uint64_t)t);
        REQUIRE(ap_params_sample(t, &rng, &q, &err) == 0, "%s", err.msg);
        q.resolution = RES;
        REQUIRE(ap_generate(&q, 7, r, 1, &m, &err) == 0, "%s", err.msg);
        rt_scene *s2 = rt_scene_new(dev, NULL, &err);
        REQUIRE(s2, "%s", err.msg);
        REQUIRE(sc_head_materials(s2, &m, ids, &err) == 0, "%s", err.msg);
        const rt_material *f = rt_scene_material(s2, ids[SC_MAT_FACE]);
        const float *a = m.skin_mean_albedo, *g = f->grazing_tint;
        printf("type %d: albedo %.3f %.3f %.3f  tint %.3f %.3f %.3f\n", t, (double)a[0], (double)a[1], (double)a[2],
               (double)g[0], (double)g[1], (double)g[2]);
        CHECK(g[0] == 1.0f && g[1] > 0 && g[1] <= 1 && g[2] > 0 && g[2] <= 1, "type %d tint out of (0, 1] or red not 1", t);
        CHECK(g[2] / g[0] < a[2] / a[0] && g[1] / g[0] < a[1] / a[0], "type %d tint not more saturated than the albedo", t);
        if (t == 2) CHECK(fabsf(g[1] - 0.45f) < 0.12f && fabsf(g[2] - 0.35f) < 0.12f, "type II tint far from the old one");
        if (t == 1) tint_b1 = g[2];
        if (t == 5) CHECK(tint_b1 - g[2] > 0.1f, "tint does not follow the skin type (blue %.3f at I, %.3f at V)",
                          (double)tint_b1, (double)g[2]);
        rt_scene_free(s2);
    }

    ap_maps_free(&m);
    ap_raster_free(r);
    ap_surface_synthetic_free(synth);
    rt_scene_free(sc);
    rt_device_free(dev);
    return sp_test_result();
}
