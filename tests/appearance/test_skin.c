/* test_skin: the chromophore skin model and the appearance parameters.
 * Every Fitzpatrick band must give albedo whose ITA lies in its documented Chardon class, at
 * every corner of the band and for sampled parameters; the spectra must show what measured
 * skin shows (rising red reflectance, the oxy-haemoglobin "W" at 540-580 nm, melanin darkening
 * the blue most); parameters out of range must be errors. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ap.h"
#include "sp_test.h"

static void test_bands(void)
{
    for (int t = 1; t <= 6; t++) {
        const ap_skin_type *s = ap_skin_type_range(t);
        REQUIRE(s && s->type == t, "type %d", t);
        float lo = 1e9f, hi = -1e9f;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                for (int c = 0; c < 3; c++) {
                    float m = s->melanin_min + (s->melanin_max - s->melanin_min) * 0.5f * (float)a;
                    float e = s->eu_min + (s->eu_max - s->eu_min) * 0.5f * (float)b;
                    float bl = 0.01f + 0.02f * (float)c, rgb[3];
                    ap_skin_albedo(m, e, bl, 0.75f, rgb);
                    float ita = ap_ita_deg(rgb);
                    if (ita < lo) lo = ita;
                    if (ita > hi) hi = ita;
                    CHECK(ita >= s->ita_min && ita <= s->ita_max, "type %d melanin %.3f eu %.2f blood %.2f: ITA %.1f outside [%g, %g]",
                          t, m, e, bl, ita, s->ita_min, s->ita_max);
                }
        /* sampled parameters */
        sp_rng r = sp_rng_make(99, (uint64_t)t);
        int bad = 0;
        for (int k = 0; k < 200; k++) {
            ap_params p;
            p.resolution = 256;
            sp_err err = {{0}, SP_ERR_RUNTIME};
            REQUIRE(ap_params_sample(t, &r, &p, &err) == 0, "%s", err.msg);
            float rgb[3];
            ap_skin_albedo(p.melanin, p.eumelanin, p.blood, p.oxygenation, rgb);
            float ita = ap_ita_deg(rgb);
            bad += !(ita >= s->ita_min && ita <= s->ita_max);
        }
        CHECK(bad == 0, "type %d: %d of 200 sampled skins outside the ITA class", t, bad);
        float mid[3], lab[3];
        ap_skin_albedo(0.5f * (s->melanin_min + s->melanin_max), 0.5f * (s->eu_min + s->eu_max), 0.02f, 0.75f, mid);
        ap_rgb_to_lab(mid, lab);
        printf("type %d (%s): ITA %.1f..%.1f, mid linear %.3f %.3f %.3f, L* %.1f a* %.1f b* %.1f\n", t, s->ita_class, lo, hi,
               mid[0], mid[1], mid[2], lab[0], lab[1], lab[2]);
        /* lightness ranges of measured skin (Chardon 1991, Del Bino 2013): very light ~65-75, dark ~25-45 */
        if (t == 1) CHECK(lab[0] > 62 && lab[0] < 78, "type I L* %.1f", lab[0]);
        if (t == 6) CHECK(lab[0] > 25 && lab[0] < 45, "type VI L* %.1f", lab[0]);
        CHECK(mid[0] > mid[1] && mid[1] > mid[2], "skin is red > green > blue: %g %g %g", mid[0], mid[1], mid[2]);
    }
    CHECK(ap_skin_type_range(0) == NULL && ap_skin_type_range(7) == NULL, "types outside 1..6");
}

static void test_spectra(void)
{
    /* light skin with visible blood: reflectance rises to the red, with the HbO2 W */
    double r450 = ap_skin_reflectance(450, 0.02, 0.5, 0.05, 0.9), r650 = ap_skin_reflectance(650, 0.02, 0.5, 0.05, 0.9);
    double r540 = ap_skin_reflectance(540, 0.02, 0.5, 0.05, 0.9), r560 = ap_skin_reflectance(560, 0.02, 0.5, 0.05, 0.9);
    double r580 = ap_skin_reflectance(580, 0.02, 0.5, 0.05, 0.9);
    printf("light skin R(450) %.3f R(540) %.3f R(560) %.3f R(580) %.3f R(650) %.3f\n", r450, r540, r560, r580, r650);
    CHECK(r650 > r450 * 1.3, "red reflectance above blue");
    CHECK(r560 > r540 && r560 > r580, "oxy-haemoglobin W: local maximum at 560 nm between the 542/577 bands");
    CHECK(r650 > 0.45 && r650 < 0.75, "light skin R(650) %.3f (measured ~0.55-0.65)", r650);
    double d650 = ap_skin_reflectance(650, 0.45, 0.9, 0.02, 0.75), d450 = ap_skin_reflectance(450, 0.45, 0.9, 0.02, 0.75);
    printf("dark skin R(450) %.3f R(650) %.3f\n", d450, d650);
    CHECK(d650 > 0.08 && d650 < 0.30, "dark skin R(650) %.3f (measured ~0.1-0.25)", d650);
    CHECK(d450 / r450 < d650 / r650, "melanin darkens the blue more than the red");
    /* monotone in melanin, blood reddens */
    float prev = 2.0f;
    for (int k = 0; k <= 20; k++) {
        float rgb[3], lab[3];
        ap_skin_albedo(0.01f + 0.49f * (float)k / 20.0f, 0.7f, 0.02f, 0.75f, rgb);
        ap_rgb_to_lab(rgb, lab);
        CHECK(lab[0] < prev * 100.0f + 1e-3f, "L* not decreasing with melanin at step %d", k);
        prev = lab[0] / 100.0f;
    }
    float a[3], b[3], la[3], lb[3];
    ap_skin_albedo(0.03f, 0.5f, 0.01f, 0.75f, a);
    ap_skin_albedo(0.03f, 0.5f, 0.06f, 0.75f, b);
    ap_rgb_to_lab(a, la);
    ap_rgb_to_lab(b, lb);
    CHECK(lb[1] > la[1] + 2.0f, "more blood must raise a* (%.1f -> %.1f)", la[1], lb[1]);
    float ita_white[3] = {1, 1, 1};
    float lab_w[3];
    ap_rgb_to_lab(ita_white, lab_w);
    CHECK(fabsf(lab_w[0] - 100) < 0.05f && fabsf(lab_w[1]) < 0.05f && fabsf(lab_w[2]) < 0.05f, "white Lab %g %g %g",
          lab_w[0], lab_w[1], lab_w[2]);
}

static void test_params(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    ap_params p;
    ap_params_default(&p);
    CHECK(ap_params_check(&p, &err) == 0, "defaults valid: %s", err.msg);
    CHECK(ap_param_set(&p, "melanin", 0.9, &err) == -1 && strstr(err.msg, "melanin") && strstr(err.msg, "0.5"),
          "melanin 0.9: %s", err.msg);
    CHECK(ap_param_set(&p, "nope", 0.1, &err) == -1 && strstr(err.msg, "nope"), "%s", err.msg);
    CHECK(ap_param_set(&p, "iris", 2.5, &err) == -1, "non-integer iris accepted");
    CHECK(ap_param_set(&p, "iris", 7, &err) == -1, "iris 7 accepted");
    CHECK(ap_param_set(&p, "age", 55, &err) == 0 && p.age == 55.0f, "set age");
    double v;
    CHECK(ap_param_get(&p, "age", &v) == 0 && v == 55.0, "get age");
    p.blood = -0.1f;
    CHECK(ap_params_check(&p, &err) == -1 && strstr(err.msg, "blood"), "%s", err.msg);
    p.blood = NAN;
    CHECK(ap_params_check(&p, &err) == -1, "NaN accepted");
    ap_params_default(&p);
    p.resolution = 32;
    CHECK(ap_params_check(&p, &err) == -1 && strstr(err.msg, "resolution"), "%s", err.msg);
    /* every table entry round-trips through set/get at both ends of its range */
    int n = 0;
    for (const ap_param_info *f = ap_param_table(); f->name; f++, n++) {
        ap_params_default(&p);
        CHECK(ap_param_set(&p, f->name, f->min, &err) == 0, "%s min: %s", f->name, err.msg);
        CHECK(ap_param_set(&p, f->name, f->max, &err) == 0, "%s max: %s", f->name, err.msg);
        CHECK(ap_param_get(&p, f->name, &v) == 0 && v == (double)f->max, "%s get", f->name);
        CHECK(ap_param_set(&p, f->name, f->max + (f->is_int ? 1.0 : 0.01 * (f->max - f->min) + 1e-3), &err) == -1,
              "%s above max accepted", f->name);
    }
    CHECK(n == 25, "table has %d entries", n);
    CHECK(ap_params_sample(0, NULL, &p, &err) == -1 && ap_params_sample(7, NULL, &p, &err) == -1, "type 0/7");
    /* the code: any code gives valid parameters; 0 gives the middle; deterministic */
    float beta[AP_CODE_DIM];
    sp_rng r = sp_rng_make(5, 5);
    for (int k = 0; k < 300; k++) {
        for (int i = 0; i < AP_CODE_DIM; i++) beta[i] = (float)(sp_rng_normal(&r) * (k < 100 ? 1.0 : 6.0));
        if (k == 299) beta[3] = NAN;
        ap_params a, b;
        a.resolution = b.resolution = 256;
        ap_params_from_code(beta, &a);
        ap_params_from_code(beta, &b);
        CHECK(ap_params_check(&a, &err) == 0, "code %d invalid: %s", k, err.msg);
        CHECK(!memcmp(&a, &b, sizeof a), "code mapping not deterministic");
    }
    memset(beta, 0, sizeof beta);
    ap_params_from_code(beta, &p);
    CHECK(fabsf(p.melanin - sqrtf(0.01f * 0.5f)) < 1e-3f, "beta=0 melanin %.4f is the log-middle", p.melanin);
    /* the code spreads skin types: fraction of N(0,1) codes per ITA class */
    int cls[7] = {0};
    for (int k = 0; k < 3000; k++) {
        for (int i = 0; i < AP_CODE_DIM; i++) beta[i] = (float)sp_rng_normal(&r);
        ap_params_from_code(beta, &p);
        float rgb[3];
        ap_skin_albedo(p.melanin, p.eumelanin, p.blood, p.oxygenation, rgb);
        float ita = ap_ita_deg(rgb);
        int c = ita > 55 ? 0 : ita > 41 ? 1 : ita > 28 ? 2 : ita > 10 ? 3 : ita > -30 ? 4 : 5;
        cls[c]++;
    }
    printf("beta_t ~ N(0,1): ITA classes very light..dark: %d %d %d %d %d %d (of 3000)\n", cls[0], cls[1], cls[2],
           cls[3], cls[4], cls[5]);
    for (int c = 0; c < 6; c++) CHECK(cls[c] > 150, "ITA class %d gets only %d of 3000 codes", c, cls[c]);
    CHECK(ap_iris_index("hazel") == AP_IRIS_HAZEL && ap_iris_index("violet") == -1 && !strcmp(ap_iris_name(6), "grey"),
          "iris names");
}

int main(void)
{
    test_bands();
    test_spectra();
    test_params();
    return sp_test_result();
}
