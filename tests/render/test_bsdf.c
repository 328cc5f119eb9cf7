/* BSDF statistics for the layered materials (diffuse/glossy/skin/teeth/wet/eye) and the smooth
 * dielectric, on the pure functions of rt_bsdf.h:
 * - sampling matches the pdf: a chi-square test of sample counts over (theta, phi) bins of the
 *   sphere against the pdf integrated over each bin, with failed samples as one more outcome;
 * - the pdf integrates to the fraction of successful samples (and to at most 1);
 * - sample's weight equals eval / pdf for the direction it returns;
 * - reciprocity: f(wo, wi) = f(wi, wo) (eval returns f |cos_i|, so divide it out);
 * - dielectric: reflection happens with probability F, refraction obeys Snell's law. */
#include <stdio.h>

#include "rt_bsdf.h"
#include "rt_testutil.h"
#include "sp_rng.h"

#define NT 20
#define NP 40
#define SUB 6

static double chi2_pvalue(double chi2, int dof)
{
    /* Wilson-Hilferty normal approximation of the chi-square upper tail */
    double k = dof, z = (pow(chi2 / k, 1.0 / 3.0) - (1.0 - 2.0 / (9.0 * k))) / sqrt(2.0 / (9.0 * k));
    return 0.5 * erfc(z / sqrt(2.0));
}

static sp_v3 sph(double th, double ph) { return sp_v3_make((float)(sin(th) * cos(ph)), (float)(sin(th) * sin(ph)), (float)cos(th)); }

static void test_layered(const char *name, rt_material m, float theta_o)
{
    rt_bsdf b;
    memset(&b, 0, sizeof b);
    rt_bsdf_layered_from_material(&b, &m, sp_v3_make(m.albedo[0], m.albedo[1], m.albedo[2]), m.roughness);
    b.n = b.ng = sp_v3_make(0, 0, 1);
    b.t = sp_v3_make(1, 0, 0);
    b.b = sp_v3_make(0, 1, 0);
    sp_v3 wo = sph(theta_o, 0.3);
    static double expct[NT * NP];
    static long count[NT * NP];
    memset(count, 0, sizeof count);
    double pint = 0;
    for (int i = 0; i < NT; i++)
        for (int j = 0; j < NP; j++) {
            double acc = 0;
            for (int a = 0; a < SUB; a++)
                for (int c = 0; c < SUB; c++) {
                    double th = TU_PI * (i + (a + 0.5) / SUB) / NT, ph = 2 * TU_PI * (j + (c + 0.5) / SUB) / NP;
                    float pdf;
                    rt_bsdf_eval(&b, wo, sph(th, ph), &pdf);
                    acc += pdf * sin(th) * (TU_PI / NT / SUB) * (2 * TU_PI / NP / SUB);
                }
            expct[i * NP + j] = acc;
            pint += acc;
        }
    const int N = 200000;
    sp_rng r = sp_rng_make(1234, sp_hash_str(name));
    long fails = 0;
    double max_wrel = 0, max_recip = 0;
    for (int n = 0; n < N; n++) {
        float u[4] = {sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r)};
        sp_v3 wi, w;
        float pdf;
        int delta;
        if (!rt_bsdf_sample(&b, wo, u, &wi, &w, &pdf, &delta)) { fails++; continue; }
        double th = acos(fmax(-1.0, fmin(1.0, wi.z))), ph = atan2(wi.y, wi.x);
        if (ph < 0) ph += 2 * TU_PI;
        int i = (int)(th / TU_PI * NT), j = (int)(ph / (2 * TU_PI) * NP);
        if (i >= NT) i = NT - 1;
        if (j >= NP) j = NP - 1;
        count[i * NP + j]++;
        if (n % 16 == 0) {
            float pe;
            sp_v3 f = rt_bsdf_eval(&b, wo, wi, &pe);
            double rel = fabs(f.x / pe - w.x) / fmax(1e-6, w.x);
            if (rel > max_wrel) max_wrel = rel;
            float p1, p2;
            sp_v3 fa = rt_bsdf_eval(&b, wo, wi, &p1), fb = rt_bsdf_eval(&b, wi, wo, &p2);
            double ra = fa.y / wi.z, rb = fb.y / wo.z;
            double rr = fabs(ra - rb) / fmax(1e-6, fmax(ra, rb));
            if (rr > max_recip) max_recip = rr;
        }
    }
    /* chi-square with pooled small bins, plus the "no sample" outcome */
    double chi2 = 0, pool_e = 0;
    long pool_o = 0;
    int dof = 0;
    for (int k = 0; k < NT * NP; k++) {
        double e = expct[k] * N;
        if (e < 5) { pool_e += e; pool_o += count[k]; continue; }
        chi2 += ((double)count[k] - e) * ((double)count[k] - e) / e;
        dof++;
    }
    double ef = (1.0 - pint) * N;
    pool_e += ef;
    pool_o += fails;
    if (pool_e > 5) { chi2 += ((double)pool_o - pool_e) * ((double)pool_o - pool_e) / pool_e; dof++; }
    dof -= 1;
    double p = chi2_pvalue(chi2, dof);
    double acc_frac = 1.0 - (double)fails / N;
    printf("%-14s theta_o %4.1f deg: chi2 %.1f dof %d p %.3g | int pdf %.4f, accepted %.4f | w rel %.1e recip %.1e\n",
           name, theta_o * 180 / TU_PI, chi2, dof, p, pint, acc_frac, max_wrel, max_recip);
    CHECK(p > 1e-5, "%s: sampling does not match pdf (chi2 %.1f, dof %d, p %.3g)", name, chi2, dof, p);
    CHECK(pint < 1.005, "%s: pdf integrates to %.4f > 1", name, pint);
    CHECK(fabs(pint - acc_frac) < 0.01, "%s: pdf integral %.4f vs accepted fraction %.4f", name, pint, acc_frac);
    CHECK(max_wrel < 1e-3, "%s: weight != eval/pdf (rel %.2e)", name, max_wrel);
    CHECK(max_recip < 1e-3, "%s: not reciprocal (rel %.2e)", name, max_recip);
}

static void test_dielectric(float eta, float theta_o)
{
    rt_bsdf b;
    memset(&b, 0, sizeof b);
    b.kind = RT_BSDF_DIELECTRIC;
    b.n = b.ng = sp_v3_make(0, 0, 1);
    b.eta = eta;
    sp_v3 wo = sph(theta_o, 1.0);
    sp_rng r = sp_rng_make(99, 1);
    const int N = 100000;
    int refl = 0;
    double snell = 0;
    for (int n = 0; n < N; n++) {
        float u[4] = {sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r)};
        sp_v3 wi, w;
        float pdf;
        int delta;
        REQUIRE(rt_bsdf_sample(&b, wo, u, &wi, &w, &pdf, &delta), "dielectric sample failed");
        CHECK(delta && fabs(w.x - 1) < 1e-6, "dielectric weight %g", w.x);
        if (wi.z > 0) refl++;
        else {
            double si = sqrt(wo.x * wo.x + wo.y * wo.y), st = sqrt(wi.x * wi.x + wi.y * wi.y);
            snell = fmax(snell, fabs(si - eta * st));
        }
    }
    double F = rt_fresnel_dielectric(wo.z, eta), fr = (double)refl / N;
    double sd = sqrt(F * (1 - F) / N) + 1e-9;
    printf("dielectric eta %.3f theta %4.1f: reflected %.4f, F %.4f (%.1f sigma), snell err %.1e\n", eta,
           theta_o * 180 / TU_PI, fr, F, fabs(fr - F) / sd, snell);
    CHECK(fabs(fr - F) < 5 * sd, "reflection frequency %.4f vs F %.4f", fr, F);
    CHECK(snell < 1e-4, "Snell's law violated by %.2e", snell);
}

int main(void)
{
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    test_layered("diffuse", m, 0.5f);
    m = tu_layered(TU_GLOSSY);
    m.roughness = 0.5f;
    test_layered("glossy", m, 0.2f);
    test_layered("glossy", m, 1.2f);
    m = tu_layered(TU_SKIN);
    test_layered("skin", m, 0.0f);
    test_layered("skin", m, 1.0f);
    m = tu_layered(TU_TEETH);
    test_layered("teeth", m, 0.7f);
    m = tu_layered(TU_WET);
    m.roughness = 0.35f;
    test_layered("wet", m, 0.6f);
    m = tu_layered(TU_GLOSSY);
    m.albedo[0] = m.albedo[1] = m.albedo[2] = 0.02f; /* spec-dominated */
    test_layered("dark glossy", m, 0.9f);
    test_dielectric(1.376f, 0.3f);
    test_dielectric(1.376f, 1.3f);
    test_dielectric(1.0f / 1.376f, 0.5f);
    test_dielectric(1.0f / 1.376f, 1.0f); /* total internal reflection */
    return sp_test_result();
}
