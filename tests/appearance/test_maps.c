/* test_maps: the generated maps of a sample.
 * Maps must be deterministic per seed (and the same on 1 and 2 threads), differ between
 * seeds, hold valid values (albedo in [0,1], unit normals, roughness in (0,1]), darken with
 * the skin type, put the flush on the cheeks and not on the forehead, and reject bad inputs.
 * Runs on the real head model when $SPHEAR_MODEL loads; otherwise on the synthetic surface
 * (and says so), whose UV -> template mapping is known, for the placement checks. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ap.h"
#include "hm.h"
#include "sc_surface.h"
#include "sp_file.h"
#include "sp_test.h"

static int maps_equal(const ap_maps *a, const ap_maps *b)
{
    for (int t = 0; t < AP_N_TILES; t++) {
        const ap_image *x[3] = {&a->albedo[t], &a->normal[t], &a->roughness[t]}, *y[3] = {&b->albedo[t], &b->normal[t], &b->roughness[t]};
        for (int k = 0; k < 3; k++) {
            if (x[k]->w != y[k]->w || x[k]->h != y[k]->h || x[k]->channels != y[k]->channels) return 0;
            if (memcmp(x[k]->data, y[k]->data, sizeof(float) * (size_t)x[k]->w * (size_t)x[k]->h * (size_t)x[k]->channels)) return 0;
        }
    }
    for (int k = 0; k < AP_N_TEETH; k++)
        if (a->teeth[k].missing != b->teeth[k].missing || a->teeth[k].cavity != b->teeth[k].cavity) return 0;
    return 1;
}

/* mean albedo of the face tile over a UV box */
static void box_mean(const ap_image *im, float u0, float v0, float u1, float v1, float out[3])
{
    double s[3] = {0, 0, 0};
    int n = 0;
    for (int j = (int)(v0 * (float)im->h); j < (int)(v1 * (float)im->h); j++)
        for (int i = (int)(u0 * (float)im->w); i < (int)(u1 * (float)im->w); i++, n++)
            for (int c = 0; c < 3; c++) s[c] += im->data[3 * ((size_t)j * (size_t)im->w + (size_t)i) + (size_t)c];
    for (int c = 0; c < 3; c++) out[c] = (float)(s[c] / (n ? n : 1));
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    ap_surface surf;
    void *synth = NULL;
    hm_model *model = NULL;
    hm_head *head = NULL;
    const char *mp = getenv("SPHEAR_MODEL");
    if (!mp) mp = "";
    if (*mp && sp_path_exists(mp) && hm_model_load(mp, &model, &err) == 0 && (head = hm_head_new(model))) {
        hm_params hp;
        hm_params_neutral(&hp);
        if (hm_eval(model, &hp, head, &err) == 0) sc_ap_surface(head, &surf);
        else { hm_head_free(head); head = NULL; }
    }
    if (!head) {
        printf("using the synthetic surface (no usable model at '%s': %s)\n", mp, err.msg);
        REQUIRE(ap_surface_synthetic(&surf, &synth, &err) == 0, "%s", err.msg);
    } else {
        printf("using the model %s\n", mp);
    }
    const int RES = 256;
    ap_raster *r = NULL;
    REQUIRE(ap_surface_raster(&surf, RES, &r, &err) == 0, "%s", err.msg);
    CHECK(ap_raster_resolution(r) == RES, "resolution");

    ap_params p;
    ap_params_default(&p);
    p.resolution = RES;
    p.freckles = 0.7f;
    p.moles = 0.5f;
    p.age = 70.0f;
    p.stubble = 0.6f;
    p.teeth_cavities = 0.5f;
    p.teeth_missing = 0.2f;
    ap_maps a, b, c;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    memset(&c, 0, sizeof c);
    REQUIRE(ap_generate(&p, 42, r, 1, &a, &err) == 0, "%s", err.msg);
    REQUIRE(ap_generate(&p, 42, r, 2, &b, &err) == 0, "%s", err.msg);
    CHECK(maps_equal(&a, &b), "same seed, 1 vs 2 threads: maps differ");
    REQUIRE(ap_generate(&p, 42, r, 2, &b, &err) == 0, "%s", err.msg); /* reusing buffers */
    CHECK(maps_equal(&a, &b), "same seed into reused buffers: maps differ");
    REQUIRE(ap_generate(&p, 43, r, 2, &c, &err) == 0, "%s", err.msg);
    CHECK(!maps_equal(&a, &c), "different seeds give identical maps");
    printf("generated in %.1f ms (resolution %d)\n", a.seconds * 1e3, RES);

    /* valid values */
    for (int t = 0; t < AP_N_TILES; t++) {
        CHECK(a.albedo[t].data && a.albedo[t].channels == 3 && a.normal[t].channels == 3 && a.roughness[t].channels == 1,
              "tile %d layout", t);
        size_t bad_a = 0, bad_n = 0, bad_r = 0, n = (size_t)a.albedo[t].w * (size_t)a.albedo[t].h;
        for (size_t k = 0; k < n; k++) {
            for (int ch = 0; ch < 3; ch++) bad_a += !(a.albedo[t].data[3 * k + (size_t)ch] >= 0 && a.albedo[t].data[3 * k + (size_t)ch] <= 1);
            float nx = 2 * a.normal[t].data[3 * k] - 1, ny = 2 * a.normal[t].data[3 * k + 1] - 1, nz = 2 * a.normal[t].data[3 * k + 2] - 1;
            bad_n += fabsf(nx * nx + ny * ny + nz * nz - 1) > 1e-3f || nz <= 0;
            bad_r += !(a.roughness[t].data[k] > 0 && a.roughness[t].data[k] <= 1);
        }
        CHECK(bad_a == 0 && bad_n == 0 && bad_r == 0, "tile %d: %zu bad albedo, %zu bad normals, %zu bad roughness", t, bad_a, bad_n, bad_r);
    }
    CHECK(a.tile_u[AP_TILE_FACE] == 0 && a.tile_u[AP_TILE_HEAD] == 1 && a.tile_u[AP_TILE_MOUTH] == 2 &&
              a.tile_u[AP_TILE_TEETH] == 3 && a.tile_u[AP_TILE_EYE] == 0,
          "UDIM tiles %d %d %d %d %d", a.tile_u[0], a.tile_u[1], a.tile_u[2], a.tile_u[3], a.tile_u[4]);
    /* the normal map has detail (pores, wrinkles at age 70) */
    double tilt = 0;
    size_t nf = (size_t)a.normal[AP_TILE_FACE].w * (size_t)a.normal[AP_TILE_FACE].h;
    for (size_t k = 0; k < nf; k++) tilt += 1.0 - (2 * a.normal[AP_TILE_FACE].data[3 * k + 2] - 1);
    printf("mean normal tilt (1 - n.z) on the face: %.2e\n", tilt / (double)nf);
    CHECK(tilt / (double)nf > 1e-5, "normal map is flat");
    int nmiss = 0;
    for (int k = 0; k < AP_N_TEETH; k++) nmiss += a.teeth[k].missing;
    uint8_t miss[AP_N_TEETH];
    ap_teeth_missing(p.teeth_missing, 0, miss);
    printf("teeth missing in the sample: %d\n", nmiss);

    /* darker with the type; ITA of the mean albedo in the class */
    float prevL = 101;
    for (int t = 1; t <= 6; t++) {
        ap_params q;
        q.resolution = RES;
        sp_rng rng = sp_rng_make(3, (uint64_t)t);
        REQUIRE(ap_params_sample(t, &rng, &q, &err) == 0, "%s", err.msg);
        ap_maps m;
        memset(&m, 0, sizeof m);
        REQUIRE(ap_generate(&q, 7, r, 2, &m, &err) == 0, "%s", err.msg);
        const ap_skin_type *s = ap_skin_type_range(t);
        CHECK(m.skin_ita_deg >= s->ita_min && m.skin_ita_deg <= s->ita_max, "type %d: ITA %.1f", t, m.skin_ita_deg);
        float mean[3], lab[3];
        box_mean(&m.albedo[AP_TILE_FACE], 0.1f, 0.1f, 0.9f, 0.9f, mean);
        ap_rgb_to_lab(mean, lab);
        CHECK(lab[0] < prevL, "type %d face L* %.1f not darker than type %d's %.1f", t, lab[0], t - 1, prevL);
        prevL = lab[0];
        ap_maps_free(&m);
    }

    if (synth) {
        /* placement on the synthetic face: u = 0.5 + x/0.17, v = 0.5 + y/0.24 */
        ap_params q;
        ap_params_default(&q);
        q.resolution = RES;
        q.redness = 1.0f;
        q.blotches = 0.0f;
        q.freckles = 0.0f;
        q.moles = 0.0f;
        ap_maps m;
        memset(&m, 0, sizeof m);
        REQUIRE(ap_generate(&q, 9, r, 1, &m, &err) == 0, "%s", err.msg);
        float cheek[3], fore[3];
        float cu = 0.5f + 0.045f / 0.17f, cv = 0.5f - 0.01f / 0.24f;
        box_mean(&m.albedo[AP_TILE_FACE], cu - 0.02f, cv - 0.02f, cu + 0.02f, cv + 0.02f, cheek);
        box_mean(&m.albedo[AP_TILE_FACE], 0.48f, 0.5f + 0.075f / 0.24f, 0.52f, 0.5f + 0.085f / 0.24f, fore);
        printf("cheek %.3f %.3f %.3f  forehead %.3f %.3f %.3f\n", cheek[0], cheek[1], cheek[2], fore[0], fore[1], fore[2]);
        CHECK(cheek[0] / cheek[1] > fore[0] / fore[1] * 1.05f, "the flush is not on the cheeks");
        ap_maps_free(&m);
    }

    /* errors */
    p.melanin = 0.7f;
    CHECK(ap_generate(&p, 1, r, 1, &c, &err) == -1 && strstr(err.msg, "melanin"), "%s", err.msg);
    p.melanin = 0.1f;
    p.resolution = 512;
    CHECK(ap_generate(&p, 1, r, 1, &c, &err) == -1 && strstr(err.msg, "resolution"), "%s", err.msg);
    ap_raster *r2 = NULL;
    CHECK(ap_surface_raster(&surf, 10, &r2, &err) == -1, "resolution 10 accepted");

    /* iris image: blue is blue, brown is brown, the pupil is black */
    ap_params e;
    ap_params_default(&e);
    ap_image im;
    float col[2][3];
    for (int k = 0; k < 2; k++) {
        e.iris = k ? AP_IRIS_BLUE : AP_IRIS_BROWN;
        REQUIRE(ap_iris_image(&e, 5, 128, &im, &err) == 0, "%s", err.msg);
        /* ring between 60 % and 75 % of the iris radius (limbus at 0.8 of the half size) */
        double s[3] = {0, 0, 0};
        int n = 0;
        for (int j = 0; j < 128; j++)
            for (int i = 0; i < 128; i++) {
                float x = ((float)i + 0.5f) / 64 - 1, y = ((float)j + 0.5f) / 64 - 1, rr = sqrtf(x * x + y * y) * 1.25f;
                if (rr > 0.6f && rr < 0.75f) { for (int c2 = 0; c2 < 3; c2++) s[c2] += im.data[3 * (j * 128 + i) + c2]; n++; }
            }
        for (int c2 = 0; c2 < 3; c2++) col[k][c2] = (float)(s[c2] / n);
        CHECK(im.data[3 * (64 * 128 + 64)] < 0.02f, "pupil not black");
        free(im.data);
    }
    CHECK(col[0][0] > col[0][2] * 2, "brown iris %.3f %.3f %.3f", col[0][0], col[0][1], col[0][2]);
    CHECK(col[1][2] > col[1][0] * 1.3f, "blue iris %.3f %.3f %.3f", col[1][0], col[1][1], col[1][2]);

    ap_maps_free(&a);
    ap_maps_free(&b);
    ap_maps_free(&c);
    ap_raster_free(r);
    if (head) hm_head_free(head);
    if (model) hm_model_free(model);
    ap_surface_synthetic_free(synth);
    return sp_test_result();
}
