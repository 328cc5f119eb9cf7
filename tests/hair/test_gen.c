/* test_gen: the hair generator on the real ICT head.
 * Every named style generates (bald gives no scalp strands); no control point of any strand
 * (scalp hair, facial hair, eyebrows, eyelashes) lies inside the head, checked against the real
 * triangles (skin closed by ICT's mouth and eye sockets) by ray parity from inside the skull, for several styles on the neutral head and on an extreme
 * identity; roots lie on the posed surface; the strand count follows the request; the result
 * is deterministic; lashes move with a blink; grey fraction; LOD keeps coverage. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hr_gen.h"
#include "hr_io.h"
#include "hr_test_ict.h"
#include "hr_test_parity.h"
#include "sp_labels.h"
#include "sp_test.h"

typedef struct world {
    hr_test_head h;
    hr_mesh m;
    hr_scalp *sc;
    hr_face *face;
    float *pos_m;
    float marks[26 * 3];
} world;

static void world_make(world *w, int nid, const int *ids, const float *wts)
{
    sp_err err;
    REQUIRE(hr_test_head_load(&w->h, nid, ids, wts, &err) == 0, "%s", err.msg);
    w->m = hr_test_head_view(&w->h, 1);
    REQUIRE(hr_scalp_build(&w->m, &w->sc, &err) == 0, "%s", err.msg);
    hr_face_marks mk;
    hr_test_face_marks(&w->h, &mk, w->marks);
    REQUIRE(hr_face_build(&w->m, &mk, &w->face, &err) == 0, "%s", err.msg);
    w->pos_m = malloc(sizeof(float) * 3 * (size_t)w->h.nverts);
    for (int i = 0; i < 3 * w->h.nverts; i++) w->pos_m[i] = w->h.pos[i] * 0.01f;
}

static void world_free(world *w)
{
    free(w->pos_m);
    hr_face_free(w->face);
    hr_scalp_free(w->sc);
    hr_test_head_free(&w->h);
}

static long count_label(const hr_strands *s, int label)
{
    long n = 0;
    for (int i = 0; i < s->nstrands; i++) n += s->label[i] == label;
    return n;
}

/* Posed centre as hr_posed uses it (template C + mean cap displacement is what the library
 * does; the parity test only needs some point inside the skull: the template C shifted by the
 * mean displacement of the head-top vertices is one). */
static void inside_point(const world *w, float c[3])
{
    hr_scalp_centre(c);
    double d[3] = {0, 0, 0};
    int n = 0;
    for (int i = 0; i < w->h.nverts; i++)
        if (w->h.tmpl[i * 3 + 1] > 10.f) {
            for (int k = 0; k < 3; k++) d[k] += (w->h.pos[i * 3 + k] - w->h.tmpl[i * 3 + k]) * 0.01f;
            n++;
        }
    for (int k = 0; k < 3; k++) c[k] += (float)(d[k] / n);
}

static void check_no_penetration(world *w, const char *who, int style, int facial, int nstr)
{
    sp_err err;
    hr_params p;
    hr_params_default(&p, style);
    p.facial = facial;
    p.strand_count = nstr;
    hr_strands s;
    REQUIRE(hr_generate(&p, w->sc, w->face, &w->m, &s, &err) == 0, "%s", err.msg);
    float c[3];
    inside_point(w, c);
    parity P;
    parity_build(&P, w->pos_m, w->h.tris_closed, w->h.ntris_closed, c);
    long tested = 0, inside = 0;
    double worst_root = 0;
    for (int i = 0; i < s.nstrands; i++) {
        int lab = s.label[i];
        for (int j = 1; j < s.count[i]; j++) {
            const float *q = s.xyz + (s.first[i] + j) * 3;
            if (q[1] < -0.10f) continue; /* below the neck opening the mesh does not enclose anything */
            tested++;
            if (parity_inside(&P, q)) {
                if (inside < 5)
                    fprintf(stderr, "  %s %s: strand %d (%s) point %d at (%.4f %.4f %.4f) is inside the head\n", who,
                            hr_style_name(style), i, sp_label_name(lab), j, q[0], q[1], q[2]);
                inside++;
            }
        }
    }
    /* roots on the posed surface: distance to the nearest triangle plane within its triangle */
    for (int i = 0; i < s.nstrands; i += s.nstrands / 100 + 1) {
        const float *q = s.xyz + s.first[i] * 3;
        double best = 1e9;
        for (int t = 0; t < w->h.ntris; t++) {
            const int *v = w->h.tris + t * 3;
            const float *A = w->pos_m + v[0] * 3, *B = w->pos_m + v[1] * 3, *C = w->pos_m + v[2] * 3;
            double e1[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]}, e2[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
            double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            if (nl <= 0) continue;
            double ap[3] = {q[0] - A[0], q[1] - A[1], q[2] - A[2]};
            double dist = fabs(ap[0] * n[0] + ap[1] * n[1] + ap[2] * n[2]) / nl;
            if (dist > best) continue;
            /* inside the triangle (projected)? */
            double a11 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2], a12 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
            double a22 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
            double r1 = ap[0] * e1[0] + ap[1] * e1[1] + ap[2] * e1[2], r2 = ap[0] * e2[0] + ap[1] * e2[1] + ap[2] * e2[2];
            double det = a11 * a22 - a12 * a12, l1 = (r1 * a22 - r2 * a12) / det, l2 = (r2 * a11 - r1 * a12) / det;
            if (l1 < -1e-4 || l2 < -1e-4 || l1 + l2 > 1 + 1e-4) continue;
            best = dist;
        }
        if (best > worst_root) worst_root = best;
    }
    printf("%-9s %-14s + %-9s: %6d strands, %7ld control points tested, %ld inside the head; roots within %.1f um of the surface\n",
           who, hr_style_name(style), hr_facial_name(facial), s.nstrands, tested, inside, worst_root * 1e6);
    CHECK(inside == 0, "%s %s: %ld of %ld control points inside the head", who, hr_style_name(style), inside, tested);
    CHECK(worst_root < 1e-5, "roots not on the surface: %g m", worst_root);
    parity_free(&P);
    hr_strands_free(&s);
}

static void test_styles(world *w)
{
    sp_err err;
    for (int st = 0; st < HR_STYLE_COUNT; st++) {
        hr_params p;
        hr_params_default(&p, st);
        p.strand_count = 4000;
        CHECK(hr_style_find(hr_style_name(st)) == st, "style name round trip");
        hr_strands s;
        REQUIRE(hr_generate(&p, w->sc, w->face, &w->m, &s, &err) == 0, "%s", err.msg);
        long nh = count_label(&s, SP_LABEL_HAIR);
        double len = 0;
        for (int i = 0; i < s.nstrands; i++)
            if (s.label[i] == SP_LABEL_HAIR)
                for (int j = 1; j < s.count[i]; j++) {
                    const float *a = s.xyz + (s.first[i] + j - 1) * 3, *b = a + 3;
                    len += sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) + (b[2] - a[2]) * (b[2] - a[2]));
                }
        printf("style %-14s: %5ld scalp strands, mean length %5.1f cm; brows %ld+%ld, lashes %ld\n", hr_style_name(st), nh,
               nh ? len / (double)nh * 100 : 0.0, count_label(&s, SP_LABEL_EYEBROW_HAIR_RIGHT), count_label(&s, SP_LABEL_EYEBROW_HAIR_LEFT),
               count_label(&s, SP_LABEL_EYELASHES));
        if (st == HR_STYLE_BALD) CHECK(nh == 0, "bald has %ld scalp strands", nh);
        else CHECK(fabs((double)nh - 4000.0) < 0.06 * 4000, "%s: %ld strands for 4000 requested", hr_style_name(st), nh);
        CHECK(count_label(&s, SP_LABEL_EYEBROW_HAIR_LEFT) > 100 && count_label(&s, SP_LABEL_EYEBROW_HAIR_RIGHT) > 100, "eyebrows missing");
        CHECK(count_label(&s, SP_LABEL_EYELASHES) > 150, "eyelashes missing");
        for (int i = 0; i < s.nstrands; i++) {
            const float *r = s.xyz + s.first[i] * 3;
            if (s.label[i] == SP_LABEL_EYEBROW_HAIR_LEFT && r[0] <= 0) { CHECK(0, "left brow strand on the right"); break; }
            if (s.label[i] == SP_LABEL_EYEBROW_HAIR_RIGHT && r[0] >= 0) { CHECK(0, "right brow strand on the left"); break; }
        }
        if (st == HR_STYLE_BUZZ) CHECK(len / (double)nh < 0.01, "buzz strands too long");
        if (st == HR_STYLE_LONG_STRAIGHT) CHECK(len / (double)nh > 0.25, "long hair too short: %g", len / (double)nh);
        hr_strands_free(&s);
    }
}

static void test_count_determinism_lod(world *w)
{
    sp_err err;
    hr_params p;
    hr_params_default(&p, HR_STYLE_SHOULDER);
    p.strand_count = 20000;
    p.brow_density = 0;
    p.lash_length = 0;
    hr_strands a, b;
    REQUIRE(hr_generate(&p, w->sc, NULL, &w->m, &a, &err) == 0, "%s", err.msg);
    REQUIRE(hr_generate(&p, w->sc, NULL, &w->m, &b, &err) == 0, "%s", err.msg);
    CHECK(a.nstrands == b.nstrands && a.npoints == b.npoints && !memcmp(a.xyz, b.xyz, sizeof(float) * 3 * (size_t)a.npoints),
          "generation is not deterministic");
    CHECK(fabs(a.nstrands - 20000.0) < 0.04 * 20000, "%d strands for 20000", a.nstrands);
    /* same style at a quarter of the strands by texture size: the evaluation grid follows */
    hr_strands_free(&b);
    p.strand_count = 5000;
    REQUIRE(hr_generate(&p, w->sc, NULL, &w->m, &b, &err) == 0, "%s", err.msg);
    CHECK(fabs(b.nstrands - 5000.0) < 0.05 * 5000, "%d strands for 5000", b.nstrands);
    hr_strands_free(&b);
    /* LOD */
    hr_strands l;
    REQUIRE(hr_strands_lod(&a, 4000, 9, &l, &err) == 0, "%s", err.msg);
    double cov_a = 0, cov_l = 0;
    for (int pass = 0; pass < 2; pass++) {
        const hr_strands *s = pass ? &l : &a;
        double cov = 0;
        for (int i = 0; i < s->nstrands; i++)
            for (int j = 1; j < s->count[i]; j++) {
                long q = s->first[i] + j;
                const float *x0 = s->xyz + (q - 1) * 3, *x1 = x0 + 3;
                double seg = sqrt((x1[0] - x0[0]) * (x1[0] - x0[0]) + (x1[1] - x0[1]) * (x1[1] - x0[1]) + (x1[2] - x0[2]) * (x1[2] - x0[2]));
                cov += seg * (s->radius[q - 1] + s->radius[q]);
            }
        if (pass) cov_l = cov;
        else cov_a = cov;
    }
    printf("LOD: %d -> %d strands, coverage (sum of width x length) %.4f -> %.4f m^2 (%.1f %%)\n", a.nstrands, l.nstrands,
           cov_a, cov_l, 100 * (cov_l / cov_a - 1));
    CHECK(fabs(l.nstrands - 4000.0) < 0.06 * 4000, "LOD kept %d strands for a budget of 4000", l.nstrands);
    CHECK(fabs(cov_l / cov_a - 1) < 0.05, "LOD changed coverage by %g", cov_l / cov_a - 1);
    hr_strands_free(&l);
    /* grey */
    hr_strands_free(&a);
    p.grey = 0.5f;
    p.strand_count = 3000;
    REQUIRE(hr_generate(&p, w->sc, NULL, &w->m, &a, &err) == 0, "%s", err.msg);
    int grey = 0;
    for (int i = 0; i < a.nstrands; i++) grey += a.melanin[i * 2] < 0.1f;
    printf("grey 0.5: %d of %d strands unpigmented\n", grey, a.nstrands);
    CHECK(fabs(grey / (double)a.nstrands - 0.5) < 0.05, "grey fraction %g", grey / (double)a.nstrands);
    hr_strands_free(&a);
}

static void test_blink(void)
{
    world open, closed;
    world_make(&open, 0, NULL, NULL);
    world_make(&closed, 0, NULL, NULL);
    sp_err err;
    REQUIRE(hr_test_head_add_shape(&closed.h, "eyeBlink_L", 1.f, &err) == 0, "%s", err.msg);
    REQUIRE(hr_test_head_add_shape(&closed.h, "eyeBlink_R", 1.f, &err) == 0, "%s", err.msg);
    hr_params p;
    hr_params_default(&p, HR_STYLE_BALD);
    hr_strands a, b;
    REQUIRE(hr_generate(&p, open.sc, open.face, &open.m, &a, &err) == 0, "%s", err.msg);
    /* the face regions come from the template, so the closed head reuses the open one's face */
    REQUIRE(hr_generate(&p, open.sc, open.face, &closed.m, &b, &err) == 0, "%s", err.msg);
    REQUIRE(a.nstrands == b.nstrands, "strand sets differ");
    double dy_upper = 0;
    int n = 0;
    for (int i = 0; i < a.nstrands; i++) {
        if (a.label[i] != SP_LABEL_EYELASHES) continue;
        const float *ra = a.xyz + a.first[i] * 3, *rb = b.xyz + b.first[i] * 3;
        const float *ta = a.xyz + (a.first[i] + a.count[i] - 1) * 3;
        if (ta[1] > ra[1]) { dy_upper += rb[1] - ra[1]; n++; } /* upper lashes curl up */
    }
    dy_upper /= n > 0 ? n : 1;
    printf("blink: %d upper lashes, roots move %.2f mm vertically\n", n, dy_upper * 1000);
    CHECK(n > 100, "upper lashes not found (%d)", n);
    CHECK(dy_upper < -0.003, "upper lash roots did not follow the blink (%.2f mm)", dy_upper * 1000);
    hr_strands_free(&a);
    hr_strands_free(&b);
    world_free(&open);
    world_free(&closed);
}

int main(void)
{
    world w;
    world_make(&w, 0, NULL, NULL);
    test_styles(&w);
    test_count_determinism_lod(&w);
    const int pen_styles[][2] = {{HR_STYLE_SHORT, HR_FACIAL_BEARD}, {HR_STYLE_LONG_STRAIGHT, HR_FACIAL_NONE},
                                 {HR_STYLE_BOB, HR_FACIAL_GOATEE}, {HR_STYLE_PONYTAIL, HR_FACIAL_MOUSTACHE},
                                 {HR_STYLE_AFRO, HR_FACIAL_STUBBLE}, {HR_STYLE_BUN, HR_FACIAL_NONE},
                                 {HR_STYLE_CURLY, HR_FACIAL_NONE}};
    for (unsigned i = 0; i < sizeof pen_styles / sizeof *pen_styles; i++)
        check_no_penetration(&w, "neutral", pen_styles[i][0], pen_styles[i][1], 4000);
    world_free(&w);
    /* an extreme identity: +3 sd on identity 0, -3 sd on identity 5, +2.5 on 12 */
    const int ids[] = {0, 5, 12};
    const float wts[] = {3.f, -3.f, 2.5f};
    world x;
    world_make(&x, 3, ids, wts);
    for (unsigned i = 0; i < sizeof pen_styles / sizeof *pen_styles; i += 2)
        check_no_penetration(&x, "identity", pen_styles[i][0], pen_styles[i][1], 4000);
    world_free(&x);
    test_blink();
    return sp_test_result();
}
