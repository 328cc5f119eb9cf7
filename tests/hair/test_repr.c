/* test_repr: the strand representation and scalp texture on the real ICT head.
 * Legendre orthonormality; exact fit of degree-5 offsets; evaluation at k points lies on the
 * same curve; fit error of realistic resampled strands (mm); scalp parameterisation on the
 * mesh (coverage, round trips); texture resize changes the strand count; style file round
 * trip and rejection of corrupt files; .hair written, read back and fitted into a texture. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hr_io.h"
#include "hr_repr.h"
#include "hr_scalp.h"
#include "hr_test_ict.h"
#include "sp_rng.h"
#include "sp_test.h"

static void test_orthonormal(void)
{
    enum { N = 20000 };
    double g[HR_NB][HR_NB] = {{0}};
    for (int i = 0; i < N; i++) {
        double s = -1 + (i + 0.5) * 2.0 / N, b[HR_NB];
        hr_legendre_basis(s, b);
        for (int a = 0; a < HR_NB; a++)
            for (int c = 0; c < HR_NB; c++) g[a][c] += b[a] * b[c] * 2.0 / N;
    }
    double worst = 0;
    for (int a = 0; a < HR_NB; a++)
        for (int c = 0; c < HR_NB; c++) worst = fmax(worst, fabs(g[a][c] - (a == c)));
    printf("Legendre basis: max |<phi_a, phi_b> - delta_ab| = %.2e\n", worst);
    CHECK(worst < 1e-6, "basis not ortho-normal: %g", worst);
}

static void test_fit_exact(void)
{
    /* offsets that are exactly a degree-5 series (differences of its evaluation at 100 points)
     * are recovered exactly; evaluation at 12 points lies on the 100-point curve (every 9th) */
    float coef[HR_NCOEF], offs[HR_NOFF * 3], back[HR_NCOEF];
    float w100[100 * HR_NB], w12[12 * HR_NB], p100[300], p12[36];
    hr_eval_matrix(100, w100);
    hr_eval_matrix(12, w12);
    sp_rng r = sp_rng_make(1, 1);
    for (int k = 0; k < HR_NCOEF; k++) coef[k] = (float)(0.002 * sp_rng_normal(&r));
    hr_strand_eval_tbn(coef, 100, w100, p100);
    CHECK(p100[0] == 0.f && p100[1] == 0.f && p100[2] == 0.f, "first point is not the root");
    for (int i = 0; i < HR_NOFF * 3; i++) offs[i] = p100[i + 3] - p100[i];
    hr_strand_fit(offs, back);
    double worst = 0, e12 = 0, emid = 0;
    for (int k = 0; k < HR_NCOEF; k++) worst = fmax(worst, fabs(back[k] - coef[k]));
    CHECK(worst < 2e-6, "degree-5 offsets not recovered: %g", worst);
    hr_strand_eval_tbn(coef, 12, w12, p12);
    for (int j = 0; j < 12; j++)
        for (int ax = 0; ax < 3; ax++) e12 = fmax(e12, fabs(p12[j * 3 + ax] - p100[j * 9 * 3 + ax]));
    /* an offset is close to the series sampled at its cell midpoint */
    for (int i = 0; i < HR_NOFF; i++) {
        double b[HR_NB];
        hr_legendre_basis(-1.0 + (2.0 * i + 1.0) / HR_NOFF, b);
        for (int ax = 0; ax < 3; ax++) {
            double s = 0;
            for (int n = 0; n < HR_NB; n++) s += b[n] * coef[ax * HR_NB + n];
            emid = fmax(emid, fabs(s - offs[i * 3 + ax]));
        }
    }
    printf("exact recovery %.2e m; 12-point vs 100-point curve %.3f um; offset vs midpoint sample %.2f um\n", worst,
           e12 * 1e6, emid * 1e6);
    CHECK(e12 < 1e-6, "12 points not on the 100-point curve: %g m", e12);
    CHECK(emid < 20e-6, "offsets far from the midpoint samples: %g m", emid);
}

/* A realistic strand: leaves the scalp along n, bends back and falls under gravity, with a
 * gentle wave; built as a fine polyline of 400 points in TBN coordinates. */
static void make_strand(sp_rng *r, float len, float wave, float freq, float *pts400)
{
    float dir[3] = {0.3f * (float)sp_rng_normal(r), 0.2f * (float)sp_rng_normal(r), 1.f};
    float g[3] = {1.f, 0.3f * (float)sp_rng_normal(r), -0.4f};
    float x[3] = {0, 0, 0}, step = len / 399.f, ph = 6.28f * sp_rng_f01(r);
    for (int i = 0; i < 400; i++) {
        float s = (float)i / 399.f;
        for (int k = 0; k < 3; k++) pts400[i * 3 + k] = x[k];
        pts400[i * 3 + 1] += wave * (sinf(ph + freq * s) - sinf(ph));
        for (int k = 0; k < 3; k++) dir[k] += 0.02f * g[k];
        float l = sqrtf(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        for (int k = 0; k < 3; k++) x[k] += step * dir[k] / l;
    }
}

static void test_fit_error(void)
{
    sp_rng r = sp_rng_make(2, 2);
    float w[100 * HR_NB];
    hr_eval_matrix(100, w);
    const float lens[] = {0.05f, 0.2f, 0.45f};
    for (int li = 0; li < 3; li++) {
        for (int wv = 0; wv < 3; wv++) {
            double sum = 0, mx = 0;
            int n = 0;
            for (int s = 0; s < 200; s++) {
                float fine[1200], pts[300], coef[HR_NCOEF], back[300];
                make_strand(&r, lens[li], wv ? 0.01f : 0.f, wv == 2 ? 9.f : 4.f, fine);
                hr_resample_polyline(fine, 400, pts);
                hr_strand_fit_points(pts, coef);
                hr_strand_eval_tbn(coef, 100, w, back);
                for (int i = 0; i < 100; i++) {
                    double dx = back[i * 3] - pts[i * 3], dy = back[i * 3 + 1] - pts[i * 3 + 1], dz = back[i * 3 + 2] - pts[i * 3 + 2];
                    double e = sqrt(dx * dx + dy * dy + dz * dz);
                    sum += e;
                    mx = fmax(mx, e);
                    n++;
                }
            }
            printf("fit error, %2.0f cm strands%s: mean %.3f mm, max %.3f mm\n", lens[li] * 100,
                   wv == 1 ? " with a 1 cm wave of 0.64 turns" : (wv == 2 ? " with a 1 cm wave of 1.4 turns" : ""),
                   sum / n * 1000, mx * 1000);
            if (wv == 0) CHECK(sum / n < 0.5e-3 * (lens[li] / 0.2f) + 0.05e-3, "smooth strand fit too coarse: %g mm", sum / n * 1000);
            if (wv == 1) CHECK(sum / n < 1.5e-3, "gentle wave fit error %g mm", sum / n * 1000);
        }
    }
}

static void test_scalp_and_resize(const hr_test_head *h)
{
    hr_mesh m = hr_test_head_view(h, 0);
    sp_err err;
    hr_scalp *sc;
    REQUIRE(hr_scalp_build(&m, &sc, &err) == 0, "%s", err.msg);
    hr_posed *ps;
    REQUIRE(hr_posed_build(sc, &m, &ps, &err) == 0, "%s", err.msg);
    int res = 128, inside = 0, found = 0;
    double uvmax = 0, dmax = 0;
    for (int j = 0; j < res; j++)
        for (int i = 0; i < res; i++) {
            float u = ((float)i + 0.5f) / (float)res, v = ((float)j + 0.5f) / (float)res;
            float x = 2 * (u - 0.5f), y = 2 * (v - 0.5f);
            if (x * x + y * y > 1) continue;
            inside++;
            int tri;
            float bary[3], root[3], t[3], b[3], n[3], uu, vv, d[3];
            if (hr_scalp_locate(sc, u, v, &tri, bary)) continue;
            found++;
            hr_posed_frame(ps, tri, bary, root, t, b, n);
            hr_scalp_uv_of(root, &uu, &vv);
            uvmax = fmax(uvmax, fmax(fabs(uu - u), fabs(vv - v)));
            hr_scalp_dir_of(u, v, d);
            float c[3];
            hr_scalp_centre(c);
            float q[3] = {root[0] - c[0], root[1] - c[1], root[2] - c[2]};
            float l = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
            dmax = fmax(dmax, fabs(q[0] / l - d[0]) + fabs(q[1] / l - d[1]) + fabs(q[2] / l - d[2]));
            CHECK(fabsf(t[0] * n[0] + t[1] * n[1] + t[2] * n[2]) < 1e-4f, "frame not orthogonal");
            /* the normal points away from the centre */
            CHECK(q[0] * n[0] + q[1] * n[1] + q[2] * n[2] > 0.f, "normal points inwards at uv %g %g", u, v);
        }
    printf("scalp disc: %d of %d texels at %d^2 land on the head; uv round trip %.2e, direction %.2e\n", found,
           inside, res, uvmax, dmax);
    CHECK(found > 0.9 * inside, "scalp parameterisation covers only %d of %d texels", found, inside);
    CHECK(uvmax < 5e-3, "located root is not at the queried uv: %g", uvmax);
    CHECK(dmax < 3e-2, "root not on the ray from the centre: %g", dmax);

    /* resize: a style with density 1 over the located texels */
    hr_style s;
    REQUIRE(hr_style_alloc(&s, 256, &err) == 0, "%s", err.msg);
    for (int j = 0; j < 256; j++)
        for (int i = 0; i < 256; i++) {
            int tri;
            float bary[3];
            size_t tx = (size_t)j * 256 + (size_t)i;
            s.density[tx] = hr_scalp_locate(sc, ((float)i + 0.5f) / 256, ((float)j + 0.5f) / 256, &tri, bary) == 0;
            for (int k = 0; k < HR_NCOEF; k++) s.coef[tx * HR_NCOEF + (size_t)k] = 0.001f * (float)k + 0.0001f * (float)i - 0.0002f * (float)j;
        }
    long c256 = hr_style_count(&s, 0.5f);
    const int sizes[] = {64, 128, 512};
    for (int q = 0; q < 3; q++) {
        hr_style d;
        REQUIRE(hr_style_resize(&s, sizes[q], &d, &err) == 0, "%s", err.msg);
        long c = hr_style_count(&d, 0.5f);
        double expect = (double)c256 * (double)sizes[q] * sizes[q] / (256.0 * 256.0);
        printf("resize 256 -> %d: strands %ld -> %ld (expected %.0f by area)\n", sizes[q], c256, c, expect);
        CHECK(fabs((double)c - expect) < 0.03 * expect, "strand count after resize %ld, expected ~%.0f", c, expect);
        /* a linear ramp in the coefficients survives bilinear resampling exactly (away from the border) */
        int i = sizes[q] / 2, j = sizes[q] / 3;
        float u = ((float)i + 0.5f) / (float)sizes[q], v = ((float)j + 0.5f) / (float)sizes[q];
        float e0 = 0.001f * 3 + 0.0001f * (u * 256 - 0.5f) - 0.0002f * (v * 256 - 0.5f);
        CHECK(fabsf(d.coef[((size_t)j * (size_t)sizes[q] + (size_t)i) * HR_NCOEF + 3] - e0) < 1e-6f, "bilinear ramp not preserved");
        hr_style_free(&d);
    }

    /* style file round trip and corrupt files */
    const char *path = "hair_test_style.sph";
    REQUIRE(hr_style_save(path, &s, "test", &err) == 0, "%s", err.msg);
    hr_style l;
    REQUIRE(hr_style_load(path, &l, &err) == 0, "%s", err.msg);
    CHECK(l.res == 256 && !memcmp(l.coef, s.coef, sizeof(float) * 256 * 256 * HR_NCOEF) &&
              !memcmp(l.density, s.density, sizeof(float) * 256 * 256),
          "style file round trip differs");
    hr_style_free(&l);
    char *buf;
    size_t len;
    REQUIRE(sp_file_read_all(path, &buf, &len, &err) == 0, "%s", err.msg);
    REQUIRE(sp_file_write_atomic(path, buf, len / 2, &err) == 0, "%s", err.msg);
    CHECK(hr_style_load(path, &l, &err) != 0, "truncated style file accepted");
    printf("truncated style file: %s\n", err.msg);
    buf[12] ^= 0x55;
    REQUIRE(sp_file_write_atomic(path, buf, len, &err) == 0, "%s", err.msg);
    CHECK(hr_style_load(path, &l, &err) != 0, "corrupt header accepted");
    free(buf);
    remove(path);
    hr_style_free(&s);
    hr_posed_free(ps);
    hr_scalp_free(sc);
}

static void test_hair_roundtrip(const hr_test_head *h)
{
    hr_mesh m = hr_test_head_view(h, 0);
    sp_err err;
    hr_scalp *sc;
    REQUIRE(hr_scalp_build(&m, &sc, &err) == 0, "%s", err.msg);
    hr_posed *ps;
    REQUIRE(hr_posed_build(sc, &m, &ps, &err) == 0, "%s", err.msg);
    /* strands in the head frame (cm, z-up as many .hair files are), roots on the scalp */
    enum { NS = 3000, NP = 60 };
    hr_polys p = {0};
    p.count = malloc(sizeof(int) * NS);
    p.first = malloc(sizeof(long) * NS);
    p.xyz = malloc(sizeof(float) * 3 * NS * NP);
    float *truth = malloc(sizeof(float) * 3 * NS * HR_NPTS);
    float *uvs = malloc(sizeof(float) * 2 * NS);
    sp_rng r = sp_rng_make(3, 3);
    int ns = 0;
    while (ns < NS) {
        float u = sp_rng_f01(&r), v = sp_rng_f01(&r), bary[3], root[3], t[3], b[3], n[3];
        int tri;
        if ((u - 0.5f) * (u - 0.5f) + (v - 0.5f) * (v - 0.5f) > 0.16f) continue;
        if (hr_scalp_locate(sc, u, v, &tri, bary)) continue;
        hr_posed_frame(ps, tri, bary, root, t, b, n);
        /* a smooth strand: up off the scalp, back along t, down under gravity; depends smoothly on uv */
        float len = 0.12f + 0.1f * u;
        float fine[HR_NPTS * 3], src[NP * 3];
        for (int j = 0; j < NP; j++) {
            float s = (float)j / (NP - 1), a = s * len;
            float along = a * (0.7f + 0.2f * v), up = 0.02f * sinf(3.f * s) + 0.004f * s, side = 0.01f * s * s * (u - 0.5f);
            float drop = 0.3f * a * s;
            for (int k = 0; k < 3; k++) src[j * 3 + k] = root[k] + along * t[k] + side * b[k] + up * n[k];
            src[j * 3 + 1] -= drop;
        }
        hr_resample_polyline(src, NP, fine);
        memcpy(truth + (size_t)ns * 3 * HR_NPTS, fine, sizeof fine);
        uvs[ns * 2] = u;
        uvs[ns * 2 + 1] = v;
        p.count[ns] = NP;
        p.first[ns] = (long)ns * NP;
        for (int j = 0; j < NP; j++) { /* metres, y-up -> centimetres, z-up */
            float *x = src + j * 3, *o = p.xyz + ((size_t)ns * NP + (size_t)j) * 3;
            o[0] = x[0] * 100.f; o[1] = -x[2] * 100.f; o[2] = x[1] * 100.f;
        }
        ns++;
    }
    p.nstrands = NS;
    p.npoints = (long)NS * NP;
    const char *path = "hair_test_roundtrip.hair";
    REQUIRE(hr_hair_write(path, &p, "sphear-gen test", &err) == 0, "%s", err.msg);
    hr_polys q;
    REQUIRE(hr_hair_read(path, &q, &err) == 0, "%s", err.msg);
    CHECK(q.nstrands == NS && q.npoints == p.npoints && !memcmp(q.xyz, p.xyz, sizeof(float) * 3 * (size_t)p.npoints),
          ".hair read back differs");
    hr_polys_free(&q);
    hr_import_opts o;
    hr_import_opts_default(&o);
    o.z_up = 1;
    hr_style st;
    int used;
    REQUIRE(hr_hair_import(path, sc, &m, &o, &st, &used, &err) == 0, "%s", err.msg);
    CHECK(used == NS, "only %d of %d strands fitted", used, NS);
    /* evaluate the texture at each strand's root uv and compare with the strand */
    float w[HR_NPTS * HR_NB];
    hr_eval_matrix(HR_NPTS, w);
    double sum = 0, mx = 0;
    long cnt = 0;
    for (int i = 0; i < NS; i++) {
        float coef[HR_NCOEF], dens, tbn[HR_NPTS * 3], bary[3], root[3], t[3], b[3], n[3];
        int tri;
        hr_style_sample(&st, uvs[i * 2], uvs[i * 2 + 1], coef, &dens);
        REQUIRE(hr_scalp_locate(sc, uvs[i * 2], uvs[i * 2 + 1], &tri, bary) == 0, "root lost");
        hr_posed_frame(ps, tri, bary, root, t, b, n);
        hr_strand_eval_tbn(coef, HR_NPTS, w, tbn);
        for (int j = 0; j < HR_NPTS; j++) {
            const float *x = tbn + j * 3, *tr = truth + ((size_t)i * HR_NPTS + (size_t)j) * 3;
            double e = 0;
            for (int k = 0; k < 3; k++) {
                double c = root[k] + x[0] * t[k] + x[1] * b[k] + x[2] * n[k] - tr[k];
                e += c * c;
            }
            e = sqrt(e);
            sum += e;
            mx = fmax(mx, e);
            cnt++;
        }
    }
    printf(".hair round trip: %d strands -> %dx%d texture (%ld texels filled) -> strands: mean %.3f mm, max %.3f mm\n",
           NS, st.res, st.res, hr_style_count(&st, 0.5f), sum / (double)cnt * 1000, mx * 1000);
    CHECK(sum / (double)cnt < 1.0e-3, "round trip error %g mm", sum / (double)cnt * 1000);
    /* not a .hair file */
    REQUIRE(sp_file_write_atomic(path, "HAIX", 4, &err) == 0, "%s", err.msg);
    CHECK(hr_hair_read(path, &q, &err) != 0, "bad magic accepted");
    printf("bad .hair: %s\n", err.msg);
    remove(path);
    hr_style_free(&st);
    free(p.count);
    free(p.first);
    free(p.xyz);
    free(truth);
    free(uvs);
    hr_posed_free(ps);
    hr_scalp_free(sc);
}

int main(void)
{
    test_orthonormal();
    test_fit_exact();
    test_fit_error();
    hr_test_head h;
    sp_err err;
    REQUIRE(hr_test_head_load(&h, 0, NULL, NULL, &err) == 0, "%s", err.msg);
    test_scalp_and_resize(&h);
    test_hair_roundtrip(&h);
    hr_test_head_free(&h);
    return sp_test_result();
}
