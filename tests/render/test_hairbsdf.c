/* test_bsdf: statistical tests of the Chiang 2016 hair BSDF (render/rt_hairbsdf).
 * White furnace by quadrature over the sphere (no absorption: the integral of f|cos| is 1) and
 * by importance sampling (weights are exactly 1 then), the pdf integrates to 1, samples follow
 * the pdf (chi-square over a (sin theta, phi) histogram), eval == weight * pdf, reciprocity
 * where the model is reciprocal, and melanin darkens. */
#include <math.h>
#include <string.h>

#include "rt_hairbsdf.h"
#include "sp_rng.h"
#include "sp_test.h"

#define PI 3.14159265358979323846

static void dir_from(double z, double phi, float w[3])
{
    double r = sqrt(fmax(0.0, 1.0 - z * z));
    w[0] = (float)z;
    w[1] = (float)(r * cos(phi));
    w[2] = (float)(r * sin(phi));
}

/* Midpoint quadrature over the sphere in (z = sin theta, phi): d omega = dz dphi. */
static void integrate(const rt_hair_params *hp, float h, const float wo[3], int nz, int nphi, double f_int[3],
                      double *pdf_int)
{
    f_int[0] = f_int[1] = f_int[2] = 0;
    *pdf_int = 0;
    double dz = 2.0 / nz, dp = 2 * PI / nphi;
    for (int i = 0; i < nz; i++)
        for (int j = 0; j < nphi; j++) {
            float wi[3], f[3];
            dir_from(-1 + (i + 0.5) * dz, -PI + (j + 0.5) * dp, wi);
            rt_hair_eval(hp, h, wo, wi, f);
            for (int c = 0; c < 3; c++) f_int[c] += f[c] * dz * dp;
            *pdf_int += rt_hair_pdf(hp, h, wo, wi) * dz * dp;
        }
}

static void test_furnace(void)
{
    const float hs[] = {-0.9f, -0.4f, 0.0f, 0.35f, 0.85f};
    const float bms[] = {0.1f, 0.3f, 0.7f, 1.0f};
    const float bns[] = {0.2f, 0.5f, 0.9f};
    const float thetas[] = {0.0f, 0.7f};
    double worst = 0, worst_pdf = 0;
    for (unsigned a = 0; a < sizeof hs / sizeof *hs; a++)
        for (unsigned b = 0; b < sizeof bms / sizeof *bms; b++)
            for (unsigned c = 0; c < sizeof bns / sizeof *bns; c++) {
                unsigned t = (a + b + c) % 2;
                rt_hair_params hp = {{0, 0, 0}, bms[b], bns[c], 2.f, 1.55f};
                float wo[3];
                dir_from(sin(thetas[t]), 0.4, wo);
                double fi[3], pi;
                integrate(&hp, hs[a], wo, bms[b] < 0.2f ? 360 : 160, 320, fi, &pi);
                double e = fabs(fi[1] - 1.0), ep = fabs(pi - 1.0);
                if (e > worst) worst = e;
                if (ep > worst_pdf) worst_pdf = ep;
                CHECK(e < 0.02, "white furnace h=%g beta_m=%g beta_n=%g: integral %g", hs[a], bms[b], bns[c], fi[1]);
                CHECK(ep < 0.02, "pdf integral h=%g beta_m=%g beta_n=%g: %g", hs[a], bms[b], bns[c], pi);
            }
    printf("white furnace (quadrature, 60 configurations): max |E-1| = %.4f, max |pdf integral-1| = %.4f\n",
           worst, worst_pdf);
}

static void test_furnace_sampled(void)
{
    sp_rng r = sp_rng_make(7, 1);
    double sum = 0, maxdev = 0, maxrel = 0;
    int n = 0;
    for (int k = 0; k < 20000; k++) {
        rt_hair_params hp = {{0, 0, 0}, 0.05f + 0.95f * sp_rng_f01(&r), 0.05f + 0.95f * sp_rng_f01(&r),
                             4.f * sp_rng_f01(&r), 1.55f};
        float h = -1.f + 2.f * sp_rng_f01(&r), wo[3], wi[3], w[3], pdf, f[3];
        dir_from(-1 + 2 * sp_rng_d01(&r), 2 * PI * sp_rng_d01(&r), wo);
        float u[4] = {sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r)};
        rt_hair_sample(&hp, h, wo, u, wi, w, &pdf);
        if (pdf <= 0) continue;
        n++;
        sum += w[1];
        if (fabs(w[1] - 1.0) > maxdev) maxdev = fabs(w[1] - 1.0);
        /* consistency of the three entry points */
        rt_hair_eval(&hp, h, wo, wi, f);
        float p2 = rt_hair_pdf(&hp, h, wo, wi);
        double rel = fabs(p2 - pdf) / pdf + fabs(f[1] - w[1] * pdf) / (f[1] + 1e-20);
        if (rel > maxrel) maxrel = rel;
    }
    printf("sampled white furnace: %d samples, mean weight %.5f, max |w-1| %.2e, eval/pdf mismatch %.2e\n", n,
           sum / n, maxdev, maxrel);
    CHECK(n > 19900, "too many failed samples: %d", n);
    CHECK(maxdev < 1e-3, "weights deviate from 1 with no absorption: %g", maxdev);
    CHECK(maxrel < 1e-3, "sample/eval/pdf inconsistent: %g", maxrel);
}

/* Upper tail of chi-square with k dof (Wilson-Hilferty). */
static double chi2_pvalue(double x, int k)
{
    double z = (pow(x / k, 1.0 / 3.0) - (1 - 2.0 / (9 * k))) / sqrt(2.0 / (9 * k));
    return 0.5 * erfc(z / sqrt(2.0));
}

static void test_chi2(float beta_m, float beta_n, float h, float theta_o, float sigma)
{
    enum { NZ = 16, NP = 32, SUB = 12, NS = 400000 };
    rt_hair_params hp = {{sigma, sigma * 1.5f, sigma * 2.5f}, beta_m, beta_n, 2.f, 1.55f};
    float wo[3];
    dir_from(sin(theta_o), 1.1, wo);
    static double expct[NZ][NP];
    static long obs[NZ][NP];
    memset(obs, 0, sizeof obs);
    double tot = 0;
    for (int i = 0; i < NZ; i++)
        for (int j = 0; j < NP; j++) {
            double e = 0, dz = 2.0 / NZ / SUB, dp = 2 * PI / NP / SUB;
            for (int a = 0; a < SUB; a++)
                for (int b = 0; b < SUB; b++) {
                    float wi[3];
                    dir_from(-1 + 2.0 * i / NZ + (a + 0.5) * dz, -PI + 2 * PI * j / NP + (b + 0.5) * dp, wi);
                    e += rt_hair_pdf(&hp, h, wo, wi) * dz * dp;
                }
            expct[i][j] = e * NS;
            tot += e;
        }
    sp_rng r = sp_rng_make(11, (uint64_t)(beta_m * 1000 + beta_n * 100));
    for (int k = 0; k < NS; k++) {
        float u[4] = {sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r)}, wi[3], w[3], pdf;
        rt_hair_sample(&hp, h, wo, u, wi, w, &pdf);
        double phi = atan2(wi[2], wi[1]);
        int i = (int)((wi[0] + 1) * 0.5 * NZ), j = (int)((phi + PI) / (2 * PI) * NP);
        if (i < 0) i = 0;
        if (i >= NZ) i = NZ - 1;
        if (j < 0) j = 0;
        if (j >= NP) j = NP - 1;
        obs[i][j]++;
    }
    /* pool bins with expected < 5 into one */
    double chi = 0, pe = 0;
    long po = 0;
    int dof = 0;
    for (int i = 0; i < NZ; i++)
        for (int j = 0; j < NP; j++) {
            if (expct[i][j] < 5) {
                pe += expct[i][j];
                po += obs[i][j];
            } else {
                chi += ((double)obs[i][j] - expct[i][j]) * ((double)obs[i][j] - expct[i][j]) / expct[i][j];
                dof++;
            }
        }
    if (pe > 0) {
        chi += ((double)po - pe) * ((double)po - pe) / pe;
        dof++;
    }
    dof -= 1;
    double pv = chi2_pvalue(chi, dof);
    printf("chi-square beta_m=%.2f beta_n=%.2f h=%.2f theta_o=%.2f: pdf integral %.4f, chi2 %.1f / %d dof, p = %.3g\n",
           beta_m, beta_n, h, theta_o, tot, chi, dof, pv);
    CHECK(pv > 1e-3, "sampling does not follow the pdf (p = %g)", pv);
}

static void test_reciprocity(void)
{
    sp_rng r = sp_rng_make(5, 2);
    double worst = 0;
    for (int k = 0; k < 2000; k++) {
        rt_hair_params hp;
        rt_hair_params_from_melanin(3.f * sp_rng_f01(&r), sp_rng_f01(&r), &hp);
        hp.alpha = 0.f;
        hp.beta_m = 0.1f + 0.8f * sp_rng_f01(&r);
        hp.beta_n = 0.1f + 0.8f * sp_rng_f01(&r);
        float wo[3], wi[3], f1[3], f2[3];
        double z = -0.95 + 1.9 * sp_rng_d01(&r);
        dir_from(z, 2 * PI * sp_rng_d01(&r), wo);
        dir_from((k & 1) ? z : -z, 2 * PI * sp_rng_d01(&r), wi);
        rt_hair_eval(&hp, 0.f, wo, wi, f1);
        rt_hair_eval(&hp, 0.f, wi, wo, f2);
        for (int c = 0; c < 3; c++) {
            double d = fabs(f1[c] - f2[c]) / (fabs(f1[c]) + fabs(f2[c]) + 1e-6);
            if (d > worst) worst = d;
        }
    }
    printf("reciprocity (alpha=0, h=0, |theta_i|=|theta_o|): max relative difference %.2e\n", worst);
    CHECK(worst < 1e-3, "not reciprocal: %g", worst);
    /* and the asymmetry the tilt creates is real (the test can tell) */
    rt_hair_params hp;
    rt_hair_params_from_melanin(1.f, 0.f, &hp);
    float wo[3], wi[3], f1[3], f2[3];
    dir_from(0.3, 0.0, wo);
    dir_from(-0.1, 2.5, wi);
    rt_hair_eval(&hp, 0.3f, wo, wi, f1);
    rt_hair_eval(&hp, 0.3f, wi, wo, f2);
    CHECK(fabs(f1[1] - f2[1]) > 1e-4 * (f1[1] + f2[1]), "expected asymmetry with alpha != 0, h != 0");
}

static void test_melanin(void)
{
    float wo[3];
    dir_from(0.2, 0.3, wo);
    double prev = 2.0;
    const float eu[] = {0.f, 0.3f, 1.3f, 8.f};
    for (int k = 0; k < 4; k++) {
        rt_hair_params hp;
        rt_hair_params_from_melanin(eu[k], 0.f, &hp);
        double fi[3], pi;
        integrate(&hp, 0.2f, wo, 120, 240, fi, &pi);
        printf("eumelanin %.1f: albedo (single fibre) rgb %.3f %.3f %.3f\n", eu[k], fi[0], fi[1], fi[2]);
        CHECK(fi[1] < prev, "more melanin must absorb more");
        CHECK(fi[0] >= fi[2] - 1e-6, "melanin absorbs blue more than red");
        prev = fi[1];
    }
    float col[3] = {0.5f, 0.3f, 0.1f}, sa[3];
    rt_hair_sigma_a_from_color(col, 0.3f, sa);
    CHECK(sa[0] < sa[1] && sa[1] < sa[2], "sigma_a from a reddish colour orders r<g<b");
}

int main(void)
{
    test_furnace();
    test_furnace_sampled();
    test_chi2(0.3f, 0.3f, 0.2f, 0.3f, 0.f);
    test_chi2(0.15f, 0.5f, -0.7f, -0.8f, 0.5f);
    test_chi2(0.7f, 0.2f, 0.9f, 0.0f, 2.f);
    test_reciprocity();
    test_melanin();
    return sp_test_result();
}
