/* test_hair_approx: the approximations of the hair BSDF's hot path (rt_hairbsdf.c) against the
 * exact formulas in double precision, over a grid of angles and roughnesses. Stated bounds:
 *   fexp, flog: relative 2e-6 (exp on [-87, 88], log on [1e-30, 1e30]); fsincos absolute 3e-6
 *     (|x| < 40: float range reduction), fatan2 absolute 1e-6 (all directions);
 *   Mp (A&S 9.8.1/9.8.2 for I0 in the factored form): relative 1e-3 wherever Mp > 1e-30 (the
 *     series themselves are good to 5e-7; the rest is float rounding of the exponent
 *     (cos_i cos_o - 1)/v at the lowest roughness, 1/v ~ 800, which the exact code had too);
 *   Np (trimmed logistic): relative 1e-4 (likewise the exponent |dphi|/s for s ~ 0.03);
 *   f of the whole model (rt_hair_eval) vs an exact double-precision Chiang evaluation:
 *     relative 2e-4 of the largest channel plus 1e-6 absolute.
 * These errors are far below the noise of any render (the sampling remains exact in Mp's
 * marginal, and eval and pdf share the same approximations, so the estimator's bias is bounded
 * by the same relative error). */
#include <math.h>
#include <stdio.h>

#include "rt_hairbsdf.h"
#include "sp_test.h"

#define PI 3.14159265358979323846

/* log(I0(a) e^{-a}) by the power series in log space (exact to double for any a). */
static double log_i0_scaled(double a)
{
    if (a == 0) return 0;
    double m = -INFINITY, terms[4000];
    int n = (int)(a + 20 * sqrt(a) + 60);
    if (n > 4000) n = 4000;
    for (int k = 0; k < n; k++) {
        terms[k] = 2 * k * log(a / 2) - 2 * lgamma(k + 1.0) - a;
        if (terms[k] > m) m = terms[k];
    }
    double s = 0;
    for (int k = 0; k < n; k++) s += exp(terms[k] - m);
    return m + log(s);
}

static double mp_exact(double ci, double co, double si, double so, double v)
{
    double a = ci * co / v, b = si * so / v, y = 1 / v;
    double log_sinh = y + log1p(-exp(-2 * y)) - log(2.0);
    return exp(log_i0_scaled(a) + a - b - log(2 * v) - log_sinh);
}

static double np_exact(double dphi, double s)
{
    dphi = remainder(dphi, 2 * PI);
    double e = exp(-fabs(dphi) / s);
    double cdf = 1 / (1 + exp(-PI / s)) - 1 / (1 + exp(PI / s));
    return e / (s * (1 + e) * (1 + e)) / cdf;
}

static void test_elementary(void)
{
    double we = 0, wl = 0, ws = 0, wa = 0;
    for (double x = -87; x <= 88; x += 0.01237) {
        double e = fabs(rt_hair_fexp((float)x) - exp((float)x)) / exp((float)x);
        if (e > we) we = e;
    }
    for (double lx = -69; lx <= 69; lx += 0.01173) {
        float x = (float)exp(lx);
        double e = fabs(rt_hair_flog(x) - log(x)) / fmax(fabs(log(x)), 1.0);
        if (e > wl) wl = e;
    }
    for (double x = -40; x <= 40; x += 0.000917) {
        float s, c;
        rt_hair_fsincos((float)x, &s, &c);
        double e = fmax(fabs(s - sin((float)x)), fabs(c - cos((float)x)));
        if (e > ws) ws = e;
    }
    for (double t = -PI; t <= PI; t += 0.000731)
        for (double r = 1e-3; r < 2e3; r *= 10) {
            float y = (float)(r * sin(t)), x = (float)(r * cos(t));
            double e = fabs(rt_hair_fatan2(y, x) - atan2(y, x));
            if (e > wa) wa = e;
        }
    printf("fexp rel %.2e, flog rel %.2e, fsincos abs %.2e, fatan2 abs %.2e\n", we, wl, ws, wa);
    CHECK(we < 2e-6, "fexp: %g", we);
    CHECK(wl < 2e-6, "flog: %g", wl);
    CHECK(ws < 3e-6, "fsincos: %g", ws);
    CHECK(wa < 1e-6, "fatan2: %g", wa);
}

static void test_mp_np(void)
{
    const float bms[] = {0.05f, 0.1f, 0.2f, 0.3f, 0.5f, 0.7f, 1.0f};
    double wm = 0, wn = 0;
    int n = 0;
    for (unsigned b = 0; b < sizeof bms / sizeof *bms; b++) {
        double bm = bms[b], v0 = pow(0.726 * bm + 0.812 * bm * bm + 3.7 * pow(bm, 20), 2);
        const double vs[] = {0.25 * v0, v0, 4 * v0};
        for (int k = 0; k < 3; k++)
            for (double ti = -1.55; ti <= 1.55; ti += 0.0517)
                for (double to = -1.55; to <= 1.55; to += 0.0731) {
                    float ci = (float)cos(ti), si = (float)sin(ti), co = (float)cos(to), so = (float)sin(to);
                    double ex = mp_exact(ci, co, si, so, (float)vs[k]);
                    if (!(ex > 1e-30)) continue;
                    double e = fabs(rt_hair_mp(ci, co, si, so, (float)vs[k]) - ex) / ex;
                    if (e > wm) wm = e;
                    n++;
                }
    }
    const float bns[] = {0.05f, 0.1f, 0.3f, 0.6f, 1.0f};
    for (unsigned b = 0; b < sizeof bns / sizeof *bns; b++) {
        double bn = bns[b];
        float s = (float)(0.626657069 * (0.265 * bn + 1.194 * bn * bn + 5.372 * pow(bn, 22)));
        for (double d = -12; d <= 12; d += 0.00377) {
            double ex = np_exact((float)d, s);
            if (!(ex > 1e-30)) continue;
            double e = fabs(rt_hair_np((float)d, s) - ex) / ex;
            if (e > wn) wn = e;
        }
    }
    printf("Mp: %d points, max relative error %.2e; Np max relative error %.2e\n", n, wm, wn);
    CHECK(n > 10000, "too few Mp points compared: %d", n);
    CHECK(wm < 1e-3, "Mp approximation error %g", wm);
    CHECK(wn < 1e-4, "Np approximation error %g", wn);
}

/* ---- the whole model in double (Chiang 2016 as in rt_hairbsdf.c, exact functions) ---- */
static double fres(double c, double eta)
{
    c = fabs(c);
    if (c > 1) c = 1;
    double st = sqrt(1 - c * c) / eta;
    if (st >= 1) return 1;
    double ct = sqrt(1 - st * st);
    double rp = (eta * c - ct) / (eta * c + ct), rs = (c - eta * ct) / (c + eta * ct);
    return 0.5 * (rp * rp + rs * rs);
}

static void eval_exact(const rt_hair_params *p, double h, const float wo[3], const float wi[3], double f[3])
{
    double bm = p->beta_m, bn = p->beta_n, eta = p->eta;
    double v0 = pow(0.726 * bm + 0.812 * bm * bm + 3.7 * pow(bm, 20), 2);
    double v[4] = {v0, 0.25 * v0, 4 * v0, 4 * v0};
    double s = 0.626657069 * (0.265 * bn + 1.194 * bn * bn + 5.372 * pow(bn, 22));
    double so = wo[0], co = sqrt(fmax(0, 1 - so * so)), si = wi[0], ci = sqrt(fmax(0, 1 - si * si));
    double phi = atan2(wi[2], wi[1]) - atan2(wo[2], wo[1]);
    double go = asin(h), st = so / eta, ct = sqrt(1 - st * st);
    double etap = sqrt(eta * eta - so * so) / co, sgt = h / etap, cgt = sqrt(1 - sgt * sgt), gt = asin(sgt);
    double fr = fres(co * sqrt(1 - h * h), eta);
    double al = p->alpha * PI / 180;
    const double ang[4] = {-2 * al, al, 4 * al, 0};
    for (int c = 0; c < 3; c++) f[c] = 0;
    for (int c = 0; c < 3; c++) {
        double T = exp(-p->sigma_a[c] * 2 * cgt / ct);
        double ap[4];
        ap[0] = fr;
        ap[1] = (1 - fr) * (1 - fr) * T;
        ap[2] = ap[1] * T * fr;
        ap[3] = ap[2] * fr * T / (1 - T * fr);
        for (int q = 0; q < 4; q++) {
            double sop = sin(asin(so) + ang[q]), cop = fabs(cos(asin(so) + ang[q]));
            double m = mp_exact(ci, cop, si, sop, v[q]);
            double nn = q < 3 ? np_exact(phi - (2 * q * gt - 2 * go + q * PI), s) : 1 / (2 * PI);
            f[c] += m * nn * ap[q];
        }
    }
}

static void test_model(void)
{
    const float bms[] = {0.1f, 0.3f, 0.7f}, bns[] = {0.2f, 0.3f, 0.8f}, hs[] = {-0.8f, 0.f, 0.5f};
    double worst = 0;
    int n = 0;
    for (unsigned a = 0; a < 3; a++)
        for (unsigned b = 0; b < 3; b++)
            for (unsigned c = 0; c < 3; c++) {
                rt_hair_params hp;
                rt_hair_params_from_melanin(0.3f + (float)a, 0.2f * (float)b, &hp);
                hp.beta_m = bms[a];
                hp.beta_n = bns[b];
                for (double to = -1.3; to <= 1.3; to += 0.37)
                    for (double ti = -1.4; ti <= 1.4; ti += 0.13)
                        for (double ph = -3.1; ph <= 3.1; ph += 0.29) {
                            float wo[3] = {(float)sin(to), (float)cos(to), 0.f};
                            float wi[3] = {(float)sin(ti), (float)(cos(ti) * cos(ph)), (float)(cos(ti) * sin(ph))};
                            float f[3];
                            double fe[3];
                            rt_hair_eval(&hp, hs[c], wo, wi, f);
                            eval_exact(&hp, hs[c], wo, wi, fe);
                            double mx = fmax(fe[0], fmax(fe[1], fe[2]));
                            for (int k = 0; k < 3; k++) {
                                double e = fabs(f[k] - fe[k]) / (mx + 5e-3);
                                if (e > worst) worst = e;
                            }
                            n++;
                        }
            }
    printf("f vs exact double Chiang: %d configurations, max error %.2e of the largest channel\n", n, worst);
    CHECK(worst < 2e-4, "model approximation error %g", worst);
}

int main(void)
{
    test_elementary();
    test_mp_np();
    test_model();
    return sp_test_result();
}
