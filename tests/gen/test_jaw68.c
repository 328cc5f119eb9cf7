/* The 68-point jaw conventions against the 300W mean shape.
 *
 * Reference: a published 300W-style mean shape, OpenFace's TEMPLATE (openface/align_dlib.py,
 * github.com/cmusatyalab/openface, commit 051475225b5ae335918621077313085bbb7ab5a0, Apache-2.0,
 * Copyright 2015-2016 Carnegie Mellon University): the mean of dlib's 68-landmark predictions
 * (dlib's predictor is trained on iBUG 300-W), image axes (x right, y down). Only its numbers are
 * used here.
 *
 * The neutral mean head is projected frontally (orthographic u = x, v = -y), its 51 non-jaw
 * points 17..67 are similarity-fitted onto the template's, and the jaw is measured in the
 * template's frame: the height of 0/16 over the eye-corner line 36-45 in % of the template's
 * height (bounding box of its 68 points, brow to chin), and every jaw point's distance to the
 * template's in inter-ocular distances (IOD, 36-45 of the template).
 *
 * Checks: the 300w jaw is within the bounds below and the facemesh jaw is not (so the bounds can
 * fail); the 300w table in gen/lmk.c is what the derivation gives today (run this test with
 * SPHEAR_JAW68_DERIVE=1 to print the table); both jaws are symmetric and monotonic; and a real
 * run with outputs.jaw_68 = "300w" writes jaw points equal to K x the interpolated
 * landmarks_3d, different from the facemesh run's, with points 17..67 identical. */
#include <cJSON.h>
#include <math.h>
#include <string.h>

#include "gen_util.h"
#include "hm.h"
#include "lmk.h"

static const double tpl[LMK_IBUG68_COUNT][2] = {
    {0.0792396913815, 0.339223741112}, {0.0829219487236, 0.456955367943}, {0.0967927109165, 0.575648016728},
    {0.122141515615, 0.691921601066}, {0.168687863544, 0.800341263616}, {0.239789390707, 0.895732504778},
    {0.325662452515, 0.977068762493}, {0.422318282013, 1.04329000149}, {0.531777802068, 1.06080371126},
    {0.641296298053, 1.03981924107}, {0.738105872266, 0.972268833998}, {0.824444363295, 0.889624082279},
    {0.894792677532, 0.792494155836}, {0.939395486253, 0.681546643421}, {0.96111933829, 0.562238253072},
    {0.970579841181, 0.441758925744}, {0.971193274221, 0.322118743967}, {0.163846223133, 0.249151738053},
    {0.21780354657, 0.204255863861}, {0.291299351124, 0.192367318323}, {0.367460241458, 0.203582210627},
    {0.4392945113, 0.233135599851}, {0.586445962425, 0.228141644834}, {0.660152671635, 0.195923841854},
    {0.737466449096, 0.182360984545}, {0.813236546239, 0.192828009114}, {0.8707571886, 0.235293377042},
    {0.51534533827, 0.31863546193}, {0.516221448289, 0.396200446263}, {0.517118861835, 0.473797687758},
    {0.51816430343, 0.553157797772}, {0.433701156035, 0.604054457668}, {0.475501237769, 0.62076344024},
    {0.520712933176, 0.634268222208}, {0.565874114041, 0.618796581487}, {0.607054002672, 0.60157671656},
    {0.252418718401, 0.331052263829}, {0.298663015648, 0.302646354002}, {0.355749724218, 0.303020650651},
    {0.403718978315, 0.33867711083}, {0.352507175597, 0.349987615384}, {0.296791759886, 0.350478978225},
    {0.631326076346, 0.334136672344}, {0.679073381078, 0.29645404267}, {0.73597236153, 0.294721285802},
    {0.782865376271, 0.321305281656}, {0.740312274764, 0.341849376713}, {0.68499850091, 0.343734332172},
    {0.353167761422, 0.746189164237}, {0.414587777921, 0.719053835073}, {0.477677654595, 0.706835892494},
    {0.522732900812, 0.717092275768}, {0.569832064287, 0.705414478982}, {0.635195811927, 0.71565572516},
    {0.69951672331, 0.739419187253}, {0.639447159575, 0.805236879972}, {0.576410514055, 0.835436670169},
    {0.525398405766, 0.841706377792}, {0.47641545769, 0.837505914975}, {0.41379548902, 0.810045601727},
    {0.380084785646, 0.749979603086}, {0.477955996282, 0.74513234612}, {0.523389793327, 0.748924302636},
    {0.571057789237, 0.74332894691}, {0.672409137852, 0.744177032192}, {0.572539621444, 0.776609286626},
    {0.5240106503, 0.783370783245}, {0.477561227414, 0.778476346951},
};

/* Bounds, from the measurement this test prints: 300w 0/16 0.05 % from the template's height,
 * 3/13 0.029/0.002 IOD; facemesh 0/16 8.2 % (above the eyes where 300W is below), 3/13 0.22 IOD. */
#define BOUND_HEIGHT_PCT 1.5
#define BOUND_ERR3_IOD 0.05

/* The jaw path: the face oval from just above 162 (subject's right temple) down over the chin
 * 152 and up to 251, as gen/lmk.c's 300w table walks it; path[j] and path[26 - j] are mirror
 * partners. */
#define PATH_N 27
static int path_vertex(int j)
{
    const lmk_group *g = lmk_groups();
    while (strcmp(g->name, "face_oval")) g++;
    return g->index[((31 - j) % g->count + g->count) % g->count];
}

typedef struct jaw_stats {
    double h[2];      /* height of 0 and 16 over the 36-45 line, % of face height (+ = below) */
    double err[17];   /* jaw point error, IOD */
    double mean_err;
} jaw_stats;

static double tpl_height(void)
{
    double lo = 1e30, hi = -1e30;
    for (int k = 0; k < LMK_IBUG68_COUNT; k++) {
        if (tpl[k][1] < lo) lo = tpl[k][1];
        if (tpl[k][1] > hi) hi = tpl[k][1];
    }
    return hi - lo;
}

static double tpl_iod(void) { return hypot(tpl[45][0] - tpl[36][0], tpl[45][1] - tpl[36][1]); }

/* Signed distance of p below the line through a and b (y down), in % of the template height. */
static double height_pct(const double p[2], const double a[2], const double b[2])
{
    double dx = b[0] - a[0], dy = b[1] - a[1], l = hypot(dx, dy);
    return 100.0 * ((p[0] - a[0]) * -dy + (p[1] - a[1]) * dx) / l / tpl_height();
}

/* The similarity (scale, rotation, translation) taking pts[17..67] closest to the template's:
 * out = [c -s; s c] p + t. */
static void fit_nonjaw(double (*pts)[2], double T[4])
{
    double mp[2] = {0, 0}, mq[2] = {0, 0};
    for (int k = 17; k < LMK_IBUG68_COUNT; k++)
        for (int d = 0; d < 2; d++) {
            mp[d] += pts[k][d] / 51;
            mq[d] += tpl[k][d] / 51;
        }
    double a = 0, b = 0, ss = 0;
    for (int k = 17; k < LMK_IBUG68_COUNT; k++) {
        double px = pts[k][0] - mp[0], py = pts[k][1] - mp[1];
        double qx = tpl[k][0] - mq[0], qy = tpl[k][1] - mq[1];
        a += px * qx + py * qy;
        b += px * qy - py * qx;
        ss += px * px + py * py;
    }
    T[0] = a / ss;
    T[1] = b / ss;
    T[2] = mq[0] - (T[0] * mp[0] - T[1] * mp[1]);
    T[3] = mq[1] - (T[1] * mp[0] + T[0] * mp[1]);
}

static void apply(const double T[4], const double p[2], double out[2])
{
    out[0] = T[0] * p[0] - T[1] * p[1] + T[2];
    out[1] = T[1] * p[0] + T[0] * p[1] + T[3];
}

/* Frontal projection of a 3D head-frame point: image x = subject's left = +x, image y down. */
static void front(const float p[3], double out[2])
{
    out[0] = p[0];
    out[1] = -p[1];
}

/* The 68 points of a convention on the neutral head, in the template's frame. */
static void aligned68(const float *lm3d, lmk_jaw jaw, double T[4], double out[LMK_IBUG68_COUNT][2])
{
    double raw[LMK_IBUG68_COUNT][2];
    for (int k = 0; k < LMK_IBUG68_COUNT; k++) {
        float p[3];
        lmk_blend_eval(lmk_ibug68_blend(jaw, k), lm3d, 3, p);
        front(p, raw[k]);
    }
    fit_nonjaw(raw, T);
    for (int k = 0; k < LMK_IBUG68_COUNT; k++) apply(T, raw[k], out[k]);
}

static jaw_stats measure(const double (*a)[2])
{
    jaw_stats st;
    st.h[0] = height_pct(a[0], a[36], a[45]);
    st.h[1] = height_pct(a[16], a[36], a[45]);
    st.mean_err = 0;
    for (int k = 0; k < 17; k++) {
        st.err[k] = hypot(a[k][0] - tpl[k][0], a[k][1] - tpl[k][1]) / tpl_iod();
        st.mean_err += st.err[k] / 17;
    }
    return st;
}

/* Path parameter s = j + w of a 300w table entry, -1 if it is not on the path. */
static double blend_param(lmk_blend b)
{
    for (int j = 0; j < PATH_N; j++)
        if (path_vertex(j) == b.a && (b.w == 0 ? b.a == b.b : j + 1 < PATH_N && path_vertex(j + 1) == b.b))
            return (double)j + (double)b.w;
    return -1;
}

/* Re-derives the 300w jaw on the aligned neutral head al: each jaw point is the point of the
 * oval path nearest to the template's, except 0 and 16, which the 300W convention places by
 * height (ear level, just below the eye corners): there, the path point at the template's height
 * over the eye-corner line. Then made symmetric: the mean of point k and the mirror of point
 * 16 - k (s -> 26 - s). */
static void derive(const float *lm3d, const double T[4], const double (*al)[2], double s_out[17])
{
    double P[PATH_N][2];
    for (int j = 0; j < PATH_N; j++) {
        double f[2];
        front(lm3d + 3 * path_vertex(j), f);
        apply(T, f, P[j]);
    }
    double s[17];
    for (int k = 0; k < 17; k++) {
        double best = 1e30;
        for (int j = 0; j + 1 < PATH_N; j++) {
            double dx = P[j + 1][0] - P[j][0], dy = P[j + 1][1] - P[j][1];
            double t = ((tpl[k][0] - P[j][0]) * dx + (tpl[k][1] - P[j][1]) * dy) / (dx * dx + dy * dy);
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            if (k == 0 || k == 16) {
                /* where the segment crosses the template's height (linear along it) */
                double q[2] = {P[j + 1][0], P[j + 1][1]};
                double h0 = height_pct(P[j], al[36], al[45]), h1 = height_pct(q, al[36], al[45]);
                double want = height_pct(tpl[k], tpl[36], tpl[45]);
                if ((h0 - want) * (h1 - want) > 0 || h0 == h1) continue;
                t = (want - h0) / (h1 - h0);
            }
            double d = hypot(P[j][0] + t * dx - tpl[k][0], P[j][1] + t * dy - tpl[k][1]);
            if (d < best) {
                best = d;
                s[k] = j + t;
            }
        }
    }
    for (int k = 0; k < 17; k++) s_out[k] = 0.5 * (s[k] + (PATH_N - 1) - s[16 - k]);
}

static void print_table(const double s[17])
{
    printf("static const lmk_blend jaw300w[17] = {\n");
    for (int k = 0; k < 17; k++) {
        int j = (int)floor(s[k]);
        double w = round((s[k] - j) * 1000) / 1000;
        if (w >= 1) { j++; w = 0; }
        int a = path_vertex(j), b = w > 0 ? path_vertex(j + 1) : a;
        printf("    {%d, %d, %.3ff}, /* %d */\n", a, b, w, k);
    }
    printf("};\n");
}


static void check_symmetry(lmk_jaw jaw, const int flip[HM_N_LANDMARKS])
{
    for (int k = 0; k < LMK_IBUG68_COUNT; k++) {
        int q = lmk_ibug68_mirror(k);
        lmk_blend b = lmk_ibug68_blend(jaw, k), m = lmk_ibug68_blend(jaw, q);
        CHECK(q >= 0 && lmk_ibug68_mirror(q) == k, "%s %d: mirror %d does not pair back", lmk_jaw_name(jaw), k, q);
        int ok = b.w == 0 ? m.w == 0 && m.a == flip[b.a] && m.b == m.a
                          : m.a == flip[b.b] && m.b == flip[b.a] && fabsf(m.w - (1 - b.w)) < 1e-6f;
        CHECK(ok, "%s %d {%d %d %.3f} and %d {%d %d %.3f} are not mirror images", lmk_jaw_name(jaw), k, b.a,
              b.b, b.w, q, m.a, m.b, m.w);
    }
}

/* Two runs of the real binary differing only in outputs.jaw_68. */
static void check_dataset(void)
{
    const char *bin = sp_test_need_env("SPHEAR_BIN");
    const char *srcdir = sp_test_need_env("SPHEAR_SOURCE_DIR");
    char root[4096];
    sp_pathf(root, sizeof root, "%s/test_gen_jaw68", sp_test_env("TMPDIR_TEST", "."));
    gu_run(NULL, "rm -rf %s", root);
    static const char *const jaws[2] = {"facemesh", "300w"};
    for (int r = 0; r < 2; r++)
        REQUIRE(gu_run(NULL,
                       "%s %s/recipes/quickstart.toml -n 2 -o %s/%s --set image.width=64 "
                       "--set image.height=64 --set image.spp=1 --set image.max_depth=1 "
                       "--set outputs.masks=false --set hair.style=bald "
                       "--set outputs.landmarks_68=true --set outputs.jaw_68=%s >/dev/null",
                       bin, srcdir, root, jaws[r], jaws[r]) == 0,
                "run with outputs.jaw_68=%s failed", jaws[r]);
    double max_proj = 0, min_jaw_diff = 1e30;
    for (int i = 0; i < 2; i++) {
        cJSON *j[2];
        for (int r = 0; r < 2; r++) {
            char p[4400];
            sp_pathf(p, sizeof p, "%s/%s/annotations/%06d.json", root, jaws[r], i);
            size_t len;
            char *t = gu_read(p, &len);
            REQUIRE(t, "cannot read %s", p);
            j[r] = cJSON_Parse(t);
            free(t);
            REQUIRE(j[r], "%s: bad JSON", p);
            cJSON *conv = cJSON_GetObjectItem(j[r], "jaw_68");
            CHECK(cJSON_IsString(conv) && !strcmp(conv->valuestring, jaws[r]), "%s: jaw_68 is not \"%s\"", p,
                  jaws[r]);
        }
        cJSON *l68[2] = {cJSON_GetObjectItem(j[0], "landmarks_68"), cJSON_GetObjectItem(j[1], "landmarks_68")};
        cJSON *v68 = cJSON_GetObjectItem(j[1], "visibility_68");
        cJSON *l3 = cJSON_GetObjectItem(j[1], "landmarks_3d"), *vis = cJSON_GetObjectItem(j[1], "visibility");
        cJSON *K = cJSON_GetObjectItem(cJSON_GetObjectItem(j[1], "camera"), "K");
        REQUIRE(cJSON_GetArraySize(l68[0]) == 68 && cJSON_GetArraySize(l68[1]) == 68 &&
                    cJSON_GetArraySize(l3) == HM_N_LANDMARKS && cJSON_GetArraySize(v68) == 68,
                "sample %d: landmark arrays", i);
#define AT(a, i, c) cJSON_GetArrayItem(cJSON_GetArrayItem(a, i), c)->valuedouble
        double fx = AT(K, 0, 0), cx = AT(K, 0, 2), fy = AT(K, 1, 1), cy = AT(K, 1, 2);
        double W = cJSON_GetObjectItem(j[1], "width")->valuedouble;
        double H = cJSON_GetObjectItem(j[1], "height")->valuedouble;
        for (int k = 0; k < LMK_IBUG68_COUNT; k++) {
            double u[2] = {AT(l68[0], k, 0), AT(l68[1], k, 0)}, v[2] = {AT(l68[0], k, 1), AT(l68[1], k, 1)};
            if (k >= 17) {
                CHECK(u[0] == u[1] && v[0] == v[1], "sample %d point %d differs between the jaws", i, k);
                continue;
            }
            lmk_blend b = lmk_ibug68_blend(LMK_JAW_300W, k);
            double p[3];
            for (int c = 0; c < 3; c++) p[c] = (1 - b.w) * AT(l3, b.a, c) + b.w * AT(l3, b.b, c);
            double e = hypot(fx * p[0] / p[2] + cx - u[1], fy * p[1] / p[2] + cy - v[1]);
            if (e > max_proj) max_proj = e;
            CHECK(e < 0.05, "sample %d jaw %d: %.3f px from K x interpolated landmarks_3d", i, k, e);
            double uu = fx * p[0] / p[2] + cx, vv = fy * p[1] / p[2] + cy;
            int inside = p[2] > 0 && uu >= 0 && vv >= 0 && uu < W && vv < H;
            int want = inside ? cJSON_GetArrayItem(vis, lmk_blend_nearer(b))->valueint : 3;
            CHECK(cJSON_GetArrayItem(v68, k)->valueint == want, "sample %d jaw %d: visibility %d, nearer landmark %d",
                  i, k, cJSON_GetArrayItem(v68, k)->valueint, want);
            if (k == 0 || k == 3 || k == 13 || k == 16) {
                double d = hypot(u[0] - u[1], v[0] - v[1]);
                if (d < min_jaw_diff) min_jaw_diff = d;
            }
        }
#undef AT
        cJSON_Delete(j[0]);
        cJSON_Delete(j[1]);
    }
    printf("dataset: 300w jaw vs K x interpolated landmarks_3d max %.4f px; jaw 0/3/13/16 moved >= %.2f px "
           "from the facemesh run\n", max_proj, min_jaw_diff);
    CHECK(min_jaw_diff > 0.5, "300w jaw points 0/3/13/16 barely differ from facemesh (%.3f px)", min_jaw_diff);
    gu_run(NULL, "rm -rf %s", root);
}

int main(void)
{
    sp_err err;
    hm_model *m;
    REQUIRE(hm_model_load(sp_test_need_env("SPHEAR_MODEL"), &m, &err) == 0, "%s",
            err.msg);
    hm_head *h = hm_head_new(m);
    hm_params p;
    hm_params_neutral(&p);
    REQUIRE(h && hm_eval(m, &p, h, &err) == 0, "%s", err.msg);

    double T[4], al[2][LMK_IBUG68_COUNT][2];
    jaw_stats st[2];
    for (int jaw = 0; jaw < 2; jaw++) {
        aligned68(h->lm3d, (lmk_jaw)jaw, T, al[jaw]);
        st[jaw] = measure((const double(*)[2])al[jaw]);
    }
    jaw_stats ts = measure(tpl);
    printf("neutral head vs the 300W mean shape (0/16 height over the 36-45 line, %% of face height, + below; "
           "errors in IOD)\n");
    printf("  %-9s %7s %7s %7s %7s %7s %7s\n", "jaw", "h0", "h16", "err0", "err3", "err13", "mean");
    printf("  %-9s %7.2f %7.2f\n", "template", ts.h[0], ts.h[1]);
    for (int jaw = 0; jaw < 2; jaw++)
        printf("  %-9s %7.2f %7.2f %7.3f %7.3f %7.3f %7.3f\n", lmk_jaw_name((lmk_jaw)jaw), st[jaw].h[0],
               st[jaw].h[1], st[jaw].err[0], st[jaw].err[3], st[jaw].err[13], st[jaw].mean_err);
    printf("  per point (IOD):");
    for (int jaw = 0; jaw < 2; jaw++) {
        printf("\n    %-9s", lmk_jaw_name((lmk_jaw)jaw));
        for (int k = 0; k < 17; k++) printf(" %.3f", st[jaw].err[k]);
    }
    printf("\n");

    /* the bounds hold for 300w and fail for facemesh */
    for (int jaw = 0; jaw < 2; jaw++) {
        int in = 1;
        for (int e = 0; e < 2; e++) in &= fabs(st[jaw].h[e] - ts.h[e]) < BOUND_HEIGHT_PCT;
        in &= st[jaw].err[3] < BOUND_ERR3_IOD && st[jaw].err[13] < BOUND_ERR3_IOD;
        if (jaw == LMK_JAW_300W) CHECK(in, "the 300w jaw is outside the bounds");
        else CHECK(!in, "the facemesh jaw is inside the bounds: they cannot fail");
    }

    /* the 300w table is today's derivation */
    double s[17];
    derive(h->lm3d, T, (const double(*)[2])al[1], s);
    if (getenv("SPHEAR_JAW68_DERIVE")) print_table(s);
    for (int k = 0; k < 17; k++) {
        double t = blend_param(lmk_ibug68_blend(LMK_JAW_300W, k));
        CHECK(t >= 0 && fabs(t - s[k]) < 0.005, "300w jaw %d: table at path %.4f, derivation %.4f", k, t, s[k]);
    }

    /* symmetric, and monotonic from 0 to 16 (along the oval and across the image) */
    int flip[HM_N_LANDMARKS];
    lmk_mirror_partners(h->lm3d, flip); /* what labels.json's flip_478 is made from */
    for (int jaw = 0; jaw < 2; jaw++) check_symmetry((lmk_jaw)jaw, flip);
    for (int k = 1; k < 17; k++) {
        CHECK(blend_param(lmk_ibug68_blend(LMK_JAW_300W, k)) > blend_param(lmk_ibug68_blend(LMK_JAW_300W, k - 1)),
              "300w jaw %d is not after %d along the oval", k, k - 1);
        CHECK(k <= 8 ? al[1][k][1] > al[1][k - 1][1] : al[1][k][1] < al[1][k - 1][1],
              "300w jaw %d is not %s %d", k, k <= 8 ? "below" : "above", k - 1);
    }
    CHECK(lmk_jaw_parse("300w") == LMK_JAW_300W && lmk_jaw_parse("facemesh") == LMK_JAW_FACEMESH &&
              lmk_jaw_parse("68") == -1 && lmk_jaw_parse(NULL) == -1,
          "lmk_jaw_parse");
    hm_head_free(h);
    hm_model_free(m);

    check_dataset();
    return sp_test_result();
}
