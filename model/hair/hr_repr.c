/* hr_repr: Legendre strand series and the scalp texture (see hr_repr.h).
 *
 * The least-squares fit uses a 6 x 99 projection matrix (A^T A)^-1 A^T built once
 * (pthread_once) in double precision, A[i][n] = the cell integral of phi_n for offset i; the
 * cells are short, so A^T A is within 0.1 % of (99/2)^2 (2/99) I and the fit is nearly a plain
 * projection, well conditioned. Evaluation uses
 * the exact antiderivative of P_n, (P_{n+1} - P_{n-1}) / (2n + 1), so the curve through the
 * control points is the same whatever k is. */
#include "hr_repr.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

static void legendre_p(double s, int nmax, double *p)
{
    p[0] = 1.0;
    if (nmax >= 1) p[1] = s;
    for (int n = 1; n < nmax; n++) p[n + 1] = ((2 * n + 1) * s * p[n] - n * p[n - 1]) / (n + 1);
}

void hr_legendre_basis(double s, double out[HR_NB])
{
    double p[HR_NB];
    legendre_p(s, HR_DEG, p);
    for (int n = 0; n < HR_NB; n++) out[n] = p[n] * sqrt((2.0 * n + 1.0) / 2.0);
}

static float g_proj[HR_NB][HR_NOFF];
static pthread_once_t g_once = PTHREAD_ONCE_INIT;

static void build_proj(void)
{
    double phi[HR_NOFF][HR_NB], g[HR_NB][HR_NB * 2];
    /* offset i is the integral of the series over its cell [t_i, t_i+1], scaled by 99/2, so that
     * running sums of offsets are exactly the evaluated points (hr_eval_matrix) */
    for (int i = 0; i < HR_NOFF; i++) {
        double a[HR_NB + 1], b[HR_NB + 1];
        legendre_p(-1.0 + 2.0 * i / HR_NOFF, HR_NB, a);
        legendre_p(-1.0 + 2.0 * (i + 1) / HR_NOFF, HR_NB, b);
        for (int n = 0; n < HR_NB; n++) {
            double ia = n == 0 ? -1.0 + 2.0 * i / HR_NOFF + 1.0 : (a[n + 1] - a[n - 1]) / (2.0 * n + 1.0);
            double ib = n == 0 ? -1.0 + 2.0 * (i + 1) / HR_NOFF + 1.0 : (b[n + 1] - b[n - 1]) / (2.0 * n + 1.0);
            phi[i][n] = 0.5 * HR_NOFF * (ib - ia) * sqrt((2.0 * n + 1.0) / 2.0);
        }
    }
    for (int a = 0; a < HR_NB; a++)
        for (int b = 0; b < HR_NB; b++) {
            double sum = 0;
            for (int i = 0; i < HR_NOFF; i++) sum += phi[i][a] * phi[i][b];
            g[a][b] = sum;
            g[a][HR_NB + b] = (a == b);
        }
    /* Gauss-Jordan on the SPD Gram matrix (no pivoting needed). */
    for (int c = 0; c < HR_NB; c++) {
        double d = g[c][c];
        for (int k = 0; k < 2 * HR_NB; k++) g[c][k] /= d;
        for (int r = 0; r < HR_NB; r++) {
            if (r == c) continue;
            double f = g[r][c];
            for (int k = 0; k < 2 * HR_NB; k++) g[r][k] -= f * g[c][k];
        }
    }
    for (int a = 0; a < HR_NB; a++)
        for (int i = 0; i < HR_NOFF; i++) {
            double sum = 0;
            for (int b = 0; b < HR_NB; b++) sum += g[a][HR_NB + b] * phi[i][b];
            g_proj[a][i] = (float)sum;
        }
}

void hr_strand_fit(const float offs[HR_NOFF * 3], float coef[HR_NCOEF])
{
    pthread_once(&g_once, build_proj);
    for (int ax = 0; ax < 3; ax++)
        for (int n = 0; n < HR_NB; n++) {
            float sum = 0.f;
            for (int i = 0; i < HR_NOFF; i++) sum += g_proj[n][i] * offs[i * 3 + ax];
            coef[ax * HR_NB + n] = sum;
        }
}

void hr_strand_fit_points(const float pts[HR_NPTS * 3], float coef[HR_NCOEF])
{
    float offs[HR_NOFF * 3];
    for (int i = 0; i < HR_NOFF; i++)
        for (int ax = 0; ax < 3; ax++) offs[i * 3 + ax] = pts[(i + 1) * 3 + ax] - pts[i * 3 + ax];
    hr_strand_fit(offs, coef);
}

void hr_eval_matrix(int k, float *w)
{
    for (int j = 0; j < k; j++) {
        double f = k > 1 ? (double)j / (k - 1) : 0.0;
        double t = -1.0 + 2.0 * f;
        double p[HR_NB + 1];
        legendre_p(t, HR_NB, p);
        for (int n = 0; n < HR_NB; n++) {
            double integral = n == 0 ? t + 1.0 : (p[n + 1] - p[n - 1]) / (2.0 * n + 1.0);
            w[j * HR_NB + n] = (float)(0.5 * HR_NOFF * integral * sqrt((2.0 * n + 1.0) / 2.0));
        }
    }
}

void hr_strand_eval_tbn(const float coef[HR_NCOEF], int k, const float *w, float *out)
{
    for (int j = 0; j < k; j++) {
        const float *wj = w + j * HR_NB;
        for (int ax = 0; ax < 3; ax++) {
            const float *c = coef + ax * HR_NB;
            out[j * 3 + ax] = wj[0] * c[0] + wj[1] * c[1] + wj[2] * c[2] + wj[3] * c[3] + wj[4] * c[4] + wj[5] * c[5];
        }
    }
}

int hr_style_alloc(hr_style *s, int res, sp_err *err)
{
    memset(s, 0, sizeof *s);
    if (res < 1 || res > 4096) return sp_err_set(err, "hair style: resolution %d outside [1, 4096]", res);
    size_t n = (size_t)res * (size_t)res;
    s->coef = calloc(n * HR_NCOEF, sizeof(float));
    s->density = calloc(n, sizeof(float));
    if (!s->coef || !s->density) {
        hr_style_free(s);
        return sp_err_set(err, "hair style: out of memory for %dx%d texels", res, res);
    }
    s->res = res;
    return 0;
}

void hr_style_free(hr_style *s)
{
    if (!s) return;
    free(s->coef);
    free(s->density);
    memset(s, 0, sizeof *s);
}

void hr_style_sample(const hr_style *s, float u, float v, float coef[HR_NCOEF], float *density)
{
    int r = s->res;
    float x = u * (float)r - 0.5f, y = v * (float)r - 0.5f;
    int x0 = (int)floorf(x), y0 = (int)floorf(y);
    float fx = x - (float)x0, fy = y - (float)y0;
    int xa = x0 < 0 ? 0 : (x0 >= r ? r - 1 : x0), xb = x0 + 1 < 0 ? 0 : (x0 + 1 >= r ? r - 1 : x0 + 1);
    int ya = y0 < 0 ? 0 : (y0 >= r ? r - 1 : y0), yb = y0 + 1 < 0 ? 0 : (y0 + 1 >= r ? r - 1 : y0 + 1);
    float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    size_t i00 = (size_t)ya * (size_t)r + (size_t)xa, i10 = (size_t)ya * (size_t)r + (size_t)xb, i01 = (size_t)yb * (size_t)r + (size_t)xa, i11 = (size_t)yb * (size_t)r + (size_t)xb;
    if (density)
        *density = w00 * s->density[i00] + w10 * s->density[i10] + w01 * s->density[i01] + w11 * s->density[i11];
    if (coef) {
        const float *c00 = s->coef + i00 * HR_NCOEF, *c10 = s->coef + i10 * HR_NCOEF;
        const float *c01 = s->coef + i01 * HR_NCOEF, *c11 = s->coef + i11 * HR_NCOEF;
        for (int k = 0; k < HR_NCOEF; k++) coef[k] = w00 * c00[k] + w10 * c10[k] + w01 * c01[k] + w11 * c11[k];
    }
}

int hr_style_resize(const hr_style *src, int res, hr_style *dst, sp_err *err)
{
    if (hr_style_alloc(dst, res, err)) return -1;
    for (int j = 0; j < res; j++)
        for (int i = 0; i < res; i++) {
            size_t t = (size_t)j * (size_t)res + (size_t)i;
            hr_style_sample(src, ((float)i + 0.5f) / (float)res, ((float)j + 0.5f) / (float)res, dst->coef + t * HR_NCOEF, dst->density + t);
        }
    return 0;
}

long hr_style_count(const hr_style *s, float threshold)
{
    long n = 0;
    for (long t = 0; t < (long)s->res * s->res; t++) n += s->density[t] >= threshold;
    return n;
}
