/* hm_build: ICT-FaceKit Light + canonical FaceMesh -> one model file.
 *
 * Steps: read vertex_indices.json (expression order, 68 landmarks) and the neutral OBJ;
 * read the 100 identity, 53 expression and 2 PupilDilate OBJs as deltas from the neutral
 * (cm -> m); drop eye blend and eye occlusion (Unreal helpers, not surfaces); triangulate
 * quads along the a-c diagonal of each "f a b c d" (one fixed rule, so every shape and
 * identity shares the same triangles); split vertices at UV seams (ICT's UVs are per corner);
 * find each eye's rotation centre and optical axis; remove the eyeball part of the eyeLook*
 * deltas (gaze rotates the eyeball itself) after measuring the angle they encode; register
 * the FaceMesh landmarks (hm_register.c); assign labels and regions (hm_labels.c); write the
 * safetensors file atomically. */
#include "hm_internal.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <zlib.h>

#include "fm_canon.h"
#include "hm_paths.h"
#include "sp_paths.h"
#include "sp_file.h"
#include "sp_labels.h"

#define HM_PI_D 3.14159265358979323846

/* ICT polygon ranges of the parts (README tables), inclusive. Parts share vertices along
 * their seams (face/head), so a face's part comes from its polygon index, not its vertices. */
typedef struct frange { int lo, hi, part; } frange;
static const frange ict_parts[] = {
    {0, 9229, HM_PART_FACE},             {9230, 11143, HM_PART_HEAD_NECK},
    {11144, 13225, HM_PART_MOUTH_SOCKET}, {13226, 13629, HM_PART_EYE_SOCKET_LEFT},
    {13630, 14033, HM_PART_EYE_SOCKET_RIGHT}, {14034, 17005, HM_PART_GUMS_TONGUE},
    /* teeth 17006..21495: per tooth below */
    {21496, 22295, HM_PART_CORNEA_LEFT},  {22296, 23093, HM_PART_EYEBALL_LEFT},
    {23094, 23893, HM_PART_CORNEA_RIGHT}, {23894, 24691, HM_PART_EYEBALL_RIGHT},
    {24692, 24854, HM_PART_LACRIMAL_LEFT}, {24855, 25017, HM_PART_LACRIMAL_RIGHT},
    /* 25018..25303: eye blend and eye occlusion, dropped */
    {25304, 25843, HM_PART_EYELASHES_LEFT}, {25844, 26383, HM_PART_EYELASHES_RIGHT}};
static const int tooth_first_face[HM_N_TEETH + 1] = {
    17006, 17204, 17398, 17593, 17718, 17886, 17980, 18054, 18128, 18202, 18276, 18370,
    18538, 18663, 18858, 19052, 19250, 19434, 19616, 19832, 19973, 20104, 20194, 20289,
    20373, 20457, 20552, 20642, 20773, 20914, 21130, 21312, 21496};

static int ict_face_part(int f)
{
    if (f >= tooth_first_face[0] && f < tooth_first_face[HM_N_TEETH]) {
        for (int k = 0; k < HM_N_TEETH; k++)
            if (f < tooth_first_face[k + 1]) return HM_PART_TOOTH0 + k;
    }
    for (size_t i = 0; i < sizeof ict_parts / sizeof ict_parts[0]; i++)
        if (f >= ict_parts[i].lo && f <= ict_parts[i].hi) return ict_parts[i].part;
    return -1; /* eye blend / occlusion */
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* "<dir>/FaceXModel/<name>.obj.gz" or ".obj", whichever exists. */
static int ict_path(const char *dir, const char *name, char *out, size_t n, sp_err *err)
{
    snprintf(out, n, "%s/FaceXModel/%s.obj.gz", dir, name);
    if (sp_path_exists(out)) return 0;
    snprintf(out, n, "%s/FaceXModel/%s.obj", dir, name);
    if (sp_path_exists(out)) return 0;
    return sp_err_set(err, "%s/FaceXModel/%s.obj(.gz): missing ICT-FaceKit file (incomplete copy? "
                      "expected the full FaceXModel folder of commit %s)", dir, name, HM_ICT_COMMIT);
}

/* The start of a (possibly gzipped) OBJ up to its first "vt" line: shape files need only
 * their vertex block, a third of the file, so the rest is not even inflated. */
static int read_vertex_block(const char *path, char **out, size_t *len, sp_err *err)
{
    gzFile g = gzopen(path, "rb");
    if (!g) return sp_err_set(err, "%s: cannot open", path);
    size_t cap = 1 << 20, n = 0;
    char *buf = malloc(cap + 1);
    if (!buf) { gzclose(g); return sp_err_set(err, "%s: out of memory", path); }
    for (;;) {
        if (cap - n < (1 << 18)) {
            char *nb = realloc(buf, 2 * cap + 1);
            if (!nb) { free(buf); gzclose(g); return sp_err_set(err, "%s: out of memory", path); }
            buf = nb;
            cap *= 2;
        }
        int r = gzread(g, buf + n, 1 << 18);
        if (r < 0) {
            int e;
            sp_err_set(err, "%s: read error (corrupt gzip?): %s", path, gzerror(g, &e));
            free(buf);
            gzclose(g);
            return -1;
        }
        size_t from = n > 3 ? n - 3 : 0;
        n += (size_t)r;
        buf[n] = 0;
        if (r == 0 || strstr(buf + from, "\nvt ")) break;
    }
    gzclose(g);
    *out = buf;
    *len = n;
    return 0;
}

static int read_obj(const char *dir, const char *name, int vertices_only, hm_obj *o, sp_err *err)
{
    char p[4096];
    if (ict_path(dir, name, p, sizeof p, err)) return -1;
    char *text = NULL;
    size_t len = 0;
    if ((vertices_only ? read_vertex_block(p, &text, &len, err) : sp_file_read_all(p, &text, &len, err))) return -1;
    int rc = hm_obj_parse(p, text, len, vertices_only, o, err);
    free(text);
    if (rc == 0 && o->nv != HM_ICT_NV) {
        sp_err_set(err, "%s: %d vertices, expected %d (not ICT-FaceKit Light?)", p, o->nv, HM_ICT_NV);
        hm_obj_free(o);
        return -1;
    }
    return rc;
}

static int read_json_indices(const char *dir, int32_t ict68[68], sp_err *err)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/FaceXModel/vertex_indices.json", dir);
    char *text;
    size_t len;
    if (sp_file_read_all(p, &text, &len, err)) return -1;
    cJSON *j = cJSON_ParseWithLength(text, len);
    free(text);
    if (!j) return sp_err_set(err, "%s: not valid JSON", p);
    int rc = -1;
    cJSON *ex = cJSON_GetObjectItemCaseSensitive(j, "expressions");
    cJSON *lm = cJSON_GetObjectItemCaseSensitive(j, "idx_to_landmark_verts");
    if (!cJSON_IsArray(ex) || cJSON_GetArraySize(ex) != HM_N_EXPRESSION) {
        sp_err_set(err, "%s: \"expressions\" is not a list of %d names", p, HM_N_EXPRESSION);
        goto done;
    }
    for (int i = 0; i < HM_N_EXPRESSION; i++) {
        cJSON *s = cJSON_GetArrayItem(ex, i);
        if (!cJSON_IsString(s) || strcmp(s->valuestring, hm_expression_name(i)) != 0) {
            sp_err_set(err, "%s: expressions[%d] is %s, expected \"%s\"", p, i,
                       cJSON_IsString(s) ? s->valuestring : "(not a string)", hm_expression_name(i));
            goto done;
        }
    }
    if (!cJSON_IsArray(lm) || cJSON_GetArraySize(lm) != 68) {
        sp_err_set(err, "%s: \"idx_to_landmark_verts\" is not a list of 68 indices", p);
        goto done;
    }
    for (int i = 0; i < 68; i++) {
        cJSON *v = cJSON_GetArrayItem(lm, i);
        if (!cJSON_IsNumber(v) || v->valueint < 0 || v->valueint >= HM_ICT_NV) {
            sp_err_set(err, "%s: idx_to_landmark_verts[%d] is not a vertex index", p, i);
            goto done;
        }
        ict68[i] = v->valueint;
    }
    rc = 0;
done:
    cJSON_Delete(j);
    return rc;
}

/* ---- eyes ---- */

/* Least-squares sphere through points (algebraic fit: |p|^2 = 2 c.p + k). */
static void sphere_fit(const float *pts, const int *idx, int n, double c[3], double *r)
{
    double A[4][4] = {{0}}, b[4] = {0};
    for (int i = 0; i < n; i++) {
        const float *p = pts + 3 * idx[i];
        double row[4] = {2 * p[0], 2 * p[1], 2 * p[2], 1}, rhs = (double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2];
        for (int a = 0; a < 4; a++) {
            b[a] += row[a] * rhs;
            for (int k = 0; k < 4; k++) A[a][k] += row[a] * row[k];
        }
    }
    /* Gaussian elimination with partial pivoting */
    for (int col = 0; col < 4; col++) {
        int piv = col;
        for (int r2 = col + 1; r2 < 4; r2++) if (fabs(A[r2][col]) > fabs(A[piv][col])) piv = r2;
        for (int k = 0; k < 4; k++) { double t = A[col][k]; A[col][k] = A[piv][k]; A[piv][k] = t; }
        double t = b[col]; b[col] = b[piv]; b[piv] = t;
        for (int r2 = col + 1; r2 < 4; r2++) {
            double f = A[r2][col] / A[col][col];
            for (int k = col; k < 4; k++) A[r2][k] -= f * A[col][k];
            b[r2] -= f * b[col];
        }
    }
    double x[4];
    for (int r2 = 3; r2 >= 0; r2--) {
        double s = b[r2];
        for (int k = r2 + 1; k < 4; k++) s -= A[r2][k] * x[k];
        x[r2] = s / A[r2][r2];
    }
    c[0] = x[0]; c[1] = x[1]; c[2] = x[2];
    *r = sqrt(x[3] + c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
}

/* Eye centre (sphere fit of the opaque eyeball shell without its pupil funnel) and optical
 * axis (through the centroid of the corneal cap of the outer shell), on positions pos (cm). */
static void eye_frame(const float *pos, int cornea_lo, int cornea_hi, int ball_lo, int ball_hi,
                      double c[3], double a[3])
{
    int n = ball_hi - ball_lo + 1;
    int *idx = malloc(sizeof(int) * (size_t)(n + cornea_hi - cornea_lo + 1));
    double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
    for (int i = ball_lo; i <= ball_hi; i++)
        for (int k = 0; k < 3; k++) { lo[k] = fmin(lo[k], pos[3 * i + k]); hi[k] = fmax(hi[k], pos[3 * i + k]); }
    for (int k = 0; k < 3; k++) c[k] = 0.5 * (lo[k] + hi[k]);
    double r = 0.25 * ((hi[0] - lo[0]) + (hi[1] - lo[1]));
    for (int it = 0; it < 3; it++) {
        int m = 0;
        for (int i = ball_lo; i <= ball_hi; i++) {
            double d = sqrt(pow(pos[3 * i] - c[0], 2) + pow(pos[3 * i + 1] - c[1], 2) + pow(pos[3 * i + 2] - c[2], 2));
            if (fabs(d - r) < 0.12 * r) idx[m++] = i;
        }
        if (m >= 10) sphere_fit(pos, idx, m, c, &r);
    }
    a[0] = 0; a[1] = 0; a[2] = 1;
    for (int it = 0; it < 3; it++) {
        double s[3] = {0, 0, 0};
        int m = 0;
        for (int i = cornea_lo; i <= cornea_hi; i++) {
            double d[3] = {pos[3 * i] - c[0], pos[3 * i + 1] - c[1], pos[3 * i + 2] - c[2]};
            double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (l > 0 && (d[0] * a[0] + d[1] * a[1] + d[2] * a[2]) / l > cos(25.0 * HM_PI_D / 180.0)) {
                for (int k = 0; k < 3; k++) s[k] += d[k];
                m++;
            }
        }
        double l = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        if (m && l > 0) for (int k = 0; k < 3; k++) a[k] = s[k] / l;
    }
    free(idx);
}

/* ---- FaceMesh source lookup ---- */
static int find_facemesh(const char *given, char *out, size_t n, sp_err *err)
{
    const char *cand[3];
    char srcdef[4096] = "", root[4096] = "<data root>";
    sp_err root_err = {{0}, SP_ERR_RUNTIME};
    if (sp_root_path("node_modules/@mediapipe/face_mesh", srcdef, sizeof srcdef, &root_err)) srcdef[0] = 0;
    if (sp_root_dir(root, sizeof root, &root_err)) snprintf(root, sizeof root, "the data root (%s)", root_err.msg);
    cand[0] = given && *given ? given : NULL;
    cand[1] = cand[0] ? NULL : getenv("SPHEAR_FACEMESH");
    cand[2] = cand[0] ? NULL : srcdef;
    for (int i = 0; i < 3; i++) {
        if (!cand[i] || !*cand[i]) continue;
        char p[4096];
        size_t l = strlen(cand[i]);
        if (l > 5 && strcmp(cand[i] + l - 5, ".data") == 0) snprintf(p, sizeof p, "%s", cand[i]);
        else snprintf(p, sizeof p, "%s/face_mesh_solution_packed_assets.data", cand[i]);
        if (sp_path_exists(p)) { snprintf(out, n, "%s", p); return 0; }
        if (i == 0) return sp_err_set(err, "%s: face_mesh_solution_packed_assets.data not found", cand[i]);
    }
    return sp_err_set(err, "FaceMesh package not found: give --facemesh FILE, set SPHEAR_FACEMESH, or "
                      "run `npm install` in %s (package @mediapipe/face_mesh@0.4.1657299874)", root);
}

static char *read_text(const char *path)
{
    char *t;
    size_t l;
    sp_err e;
    return sp_file_read_all(path, &t, &l, &e) ? NULL : t;
}

int hm_labels_assign(hm_model *m, const float *lm_cm, sp_err *err);

/* welded template and the identity, expression and pupil deltas (metres) */
static int build_shapes(const char *dir, const hm_obj *neu, hm_model *m, sp_err *err)
{
    m->nv0 = HM_ICT_NV - (25350 - 24999 + 1);
    size_t n3 = 3 * (size_t)m->nv0;
    m->tmpl0 = malloc(n3 * sizeof(float));
    m->id_d = calloc((size_t)HM_N_IDENTITY * n3, sizeof(float));
    m->ex_d = calloc((size_t)HM_N_EXPRESSION * n3, sizeof(float));
    m->pu_d = calloc((size_t)HM_N_PUPIL * n3, sizeof(float));
    if (!m->tmpl0 || !m->id_d || !m->ex_d || !m->pu_d) return sp_err_set(err, "out of memory");
    for (int i = 0; i < HM_ICT_NV; i++) {
        int w = hm_ict_to_welded(i);
        if (w >= 0) for (int k = 0; k < 3; k++) m->tmpl0[3 * w + k] = 0.01f * neu->v[3 * i + k];
    }
    for (int s = 0; s < HM_N_IDENTITY + HM_N_EXPRESSION + HM_N_PUPIL; s++) {
        char name[64];
        float *dst;
        if (s < HM_N_IDENTITY) { snprintf(name, sizeof name, "identity%03d", s); dst = m->id_d + (size_t)s * n3; }
        else if (s < HM_N_IDENTITY + HM_N_EXPRESSION) {
            snprintf(name, sizeof name, "%s", hm_expression_name(s - HM_N_IDENTITY));
            dst = m->ex_d + (size_t)(s - HM_N_IDENTITY) * n3;
        } else {
            snprintf(name, sizeof name, "PupilDilate_%c", s == HM_N_IDENTITY + HM_N_EXPRESSION ? 'L' : 'R');
            dst = m->pu_d + (size_t)(s - HM_N_IDENTITY - HM_N_EXPRESSION) * n3;
        }
        hm_obj o;
        if (read_obj(dir, name, 1, &o, err)) return -1;
        for (int i = 0; i < HM_ICT_NV; i++) {
            int w = hm_ict_to_welded(i);
            if (w < 0) continue;
            for (int k = 0; k < 3; k++) {
                float d = 0.01f * (o.v[3 * i + k] - neu->v[3 * i + k]);
                dst[3 * w + k] = fabsf(d) < 1e-7f ? 0.0f : d; /* exact zeros let eval skip ranges */
            }
        }
        hm_obj_free(&o);
    }
    return 0;
}

/* The neutral's polygons as triangles (a-c diagonal) on welded vertices: tv (welded), tvt (UV
 * index), tp (part), *nt of them. The arrays hold 2 * nf + 16 triangles. */
static int build_triangulate(const hm_obj *neu, uint32_t *tv, int *tvt, uint8_t *tp, int *nt_out, sp_err *err)
{
    int nt = 0;
    for (int f = 0; f < neu->nf; f++) {
        int s = neu->f_start[f], n = neu->f_start[f + 1] - s;
        int part = ict_face_part(f);
        if (part < 0) continue;
        for (int k = 0; k < n; k++)
            if (hm_ict_to_welded(neu->f_v[s + k]) < 0)
                return sp_err_set(err, "neutral mesh face %d (part %s) uses dropped vertex %d", f, hm_part_name(part), neu->f_v[s + k]);
        for (int k = 1; k + 1 < n; k++) {
            int c3[3] = {s, s + k, s + k + 1};
            for (int j = 0; j < 3; j++) {
                tv[3 * nt + j] = (uint32_t)hm_ict_to_welded(neu->f_v[c3[j]]);
                tvt[3 * nt + j] = neu->f_vt[c3[j]];
            }
            tp[nt++] = (uint8_t)part;
        }
    }
    *nt_out = nt;
    return 0;
}

/* UV-split output vertices: one per (welded vertex, UV) pair, found through chains per welded
 * vertex; ovt is the UV index of each triangle corner of m->wtris. Sets m->tris, out_src, uv, nv,
 * tmpl and ict_to_out. */
static int build_out_vertices(hm_model *m, const hm_obj *neu, const int *ovt, sp_err *err)
{
    int nt = m->nt;
    int *head = malloc(sizeof(int) * (size_t)m->nv0), *next = malloc(sizeof(int) * 3 * (size_t)nt);
    int *key_vt = malloc(sizeof(int) * 3 * (size_t)nt);
    m->tris = malloc(sizeof(uint32_t) * 3 * (size_t)nt);
    m->out_src = malloc(sizeof(uint32_t) * 3 * (size_t)nt);
    m->uv = malloc(sizeof(float) * 6 * (size_t)nt);
    if (!head || !next || !key_vt || !m->tris || !m->out_src || !m->uv) {
        free(head); free(next); free(key_vt);
        return sp_err_set(err, "out of memory");
    }
    for (int i = 0; i < m->nv0; i++) head[i] = -1;
    int nv = 0;
    for (int c = 0; c < 3 * nt; c++) {
        int w = (int)m->wtris[c], vt = ovt[c], o = head[w];
        float u = vt >= 0 ? neu->vt[2 * vt] : 0, v = vt >= 0 ? neu->vt[2 * vt + 1] : 0;
        while (o >= 0 && !(m->uv[2 * o] == u && m->uv[2 * o + 1] == v)) o = next[o];
        if (o < 0) {
            o = nv++;
            m->out_src[o] = (uint32_t)w;
            m->uv[2 * o] = u;
            m->uv[2 * o + 1] = v;
            key_vt[o] = vt;
            next[o] = head[w];
            head[w] = o;
        }
        m->tris[c] = (uint32_t)o;
    }
    m->nv = nv;
    free(head); free(next); free(key_vt);
    m->tmpl = malloc(sizeof(float) * 3 * (size_t)nv);
    if (!m->tmpl) return sp_err_set(err, "out of memory");
    for (int i = 0; i < nv; i++)
        for (int k = 0; k < 3; k++) m->tmpl[3 * i + k] = m->tmpl0[3 * m->out_src[i] + (uint32_t)k];
    for (int i = 0; i < HM_ICT_NV; i++) m->ict_to_out[i] = -1;
    for (int i = nv - 1; i >= 0; i--) {
        int w = (int)m->out_src[i];
        m->ict_to_out[w < 24999 ? w : w + (25350 - 24999 + 1)] = i;
    }
    return 0;
}

/* triangles, part per triangle (every part one range), UV-split output vertices */
static int build_triangles(const hm_obj *neu, hm_model *m, sp_err *err)
{
    int maxt = 2 * neu->nf + 16;
    uint32_t *tv = malloc(sizeof(uint32_t) * 3 * (size_t)maxt);
    int *tvt = malloc(sizeof(int) * 3 * (size_t)maxt);
    uint8_t *tp = malloc((size_t)maxt);
    int *ovt = NULL;
    int nt = 0, rc = -1;
    if (!tv || !tvt || !tp) { sp_err_set(err, "out of memory"); goto done; }
    if (build_triangulate(neu, tv, tvt, tp, &nt, err)) goto done;
    /* stable counting sort by part so every part is one range */
    int cnt[HM_PART_COUNT] = {0}, first[HM_PART_COUNT];
    for (int i = 0; i < nt; i++) cnt[tp[i]]++;
    for (int p = 0, acc = 0; p < HM_PART_COUNT; p++) { first[p] = acc; m->part_first[p] = acc; m->part_count[p] = cnt[p]; acc += cnt[p]; }
    m->nt = nt;
    m->wtris = malloc(sizeof(uint32_t) * 3 * (size_t)nt);
    m->tri_part = malloc((size_t)nt);
    m->tri_label = calloc((size_t)nt, 1);
    m->tri_region = calloc((size_t)nt, 1);
    ovt = malloc(sizeof(int) * 3 * (size_t)nt);
    if (!m->wtris || !m->tri_part || !m->tri_label || !m->tri_region || !ovt) { sp_err_set(err, "out of memory"); goto done; }
    for (int i = 0; i < nt; i++) {
        int d = first[tp[i]]++;
        m->tri_part[d] = tp[i];
        for (int j = 0; j < 3; j++) { m->wtris[3 * d + j] = tv[3 * i + j]; ovt[3 * d + j] = tvt[3 * i + j]; }
    }
    rc = build_out_vertices(m, neu, ovt, err);
done:
    free(tv); free(tvt); free(tp); free(ovt);
    return rc;
}

/* eyes: frame on the neutral (cm), eyeLook angles, and eyeball-free eyeLook deltas */
static int build_eyes(hm_model *m, sp_err *err)
{
    size_t n3 = 3 * (size_t)m->nv0;
    float *pos_cm = malloc(n3 * sizeof(float));
    if (!pos_cm) return sp_err_set(err, "out of memory");
    for (size_t k = 0; k < n3; k++) pos_cm[k] = 100.0f * m->tmpl0[k];
    /* ICT sclera (outer) / iris (inner) ranges per eye; welded == ICT below 24999 */
    const int rng[2][4] = {{23021, 23790, 23791, 24590}, {21451, 22220, 22221, 23020}};
    const int look[2][4] = {{HM_EXPR_EYE_LOOK_UP_R, HM_EXPR_EYE_LOOK_DOWN_R, HM_EXPR_EYE_LOOK_IN_R, HM_EXPR_EYE_LOOK_OUT_R},
                            {HM_EXPR_EYE_LOOK_UP_L, HM_EXPR_EYE_LOOK_DOWN_L, HM_EXPR_EYE_LOOK_IN_L, HM_EXPR_EYE_LOOK_OUT_L}};
    for (int e = 0; e < 2; e++) {
        hm_eye *E = &m->eye[e];
        double c[3], a[3];
        eye_frame(pos_cm, rng[e][0], rng[e][1], rng[e][2], rng[e][3], c, a);
        E->rot_lo = rng[e][0];
        E->rot_hi = rng[e][3] + 1;
        double s[3] = {0, 0, 0};
        for (int i = E->rot_lo; i < E->rot_hi; i++)
            for (int k = 0; k < 3; k++) s[k] += pos_cm[3 * i + k];
        for (int k = 0; k < 3; k++) {
            E->centre_off[k] = (float)(0.01 * (c[k] - s[k] / (E->rot_hi - E->rot_lo)));
            E->axis[k] = (float)a[k];
        }
        /* ICT's eyeLook* shapes move only the lids (the eyeballs are rigged apart), so
         * the gaze angle that weight 1 stands for is not in the data: we take ARKit's
         * convention of weight 1 at the end of the eye's range, about 30 degrees. */
        for (int q = 0; q < 4; q++) E->look_deg[q] = 30.0f;
    }
    /* if a future ICT release moves the eyeballs in eyeLook*, gaze must not turn them twice */
    for (int e = 0; e < 2; e++)
        for (int q = 0; q < 4; q++) {
            float *d = m->ex_d + (size_t)look[e][q] * n3;
            for (int ee = 0; ee < 2; ee++)
                for (int i = m->eye[ee].rot_lo; i < m->eye[ee].rot_hi; i++) d[3 * i] = d[3 * i + 1] = d[3 * i + 2] = 0.0f;
        }
    free(pos_cm);
    return 0;
}

/* neck pivot: behind and below the jaw's top (ICT 68-pt 0 and 16, at the ears), where
 * the head turns on the neck; pose weight ramps from the lower neck to below the chin. */
static void build_neck(hm_model *m)
{
    const float *a = m->tmpl0 + 3 * hm_ict_to_welded(m->ict68[0]), *b = m->tmpl0 + 3 * hm_ict_to_welded(m->ict68[16]);
    const float *chin = m->tmpl0 + 3 * hm_ict_to_welded(m->ict68[8]);
    float ymin = 1e9f;
    for (int i = 0; i < m->nv0; i++) ymin = fminf(ymin, m->tmpl0[3 * i + 1]);
    m->neck_pivot[0] = 0.0f;
    m->neck_pivot[1] = 0.5f * (a[1] + b[1]) - 0.025f;
    m->neck_pivot[2] = 0.5f * (a[2] + b[2]) - 0.02f;
    m->neck_y0 = ymin + 0.02f;
    m->neck_y1 = chin[1] - 0.01f;
}

/* landmarks registered on the neutral (lm_cm: their positions, cm), then the labels */
static int build_landmarks(hm_model *m, const fm_canon *canon, hm_build_report *rep, sp_err *err)
{
    size_t n3 = 3 * (size_t)m->nv0;
    m->lm_vid = calloc(3 * HM_N_LANDMARKS, sizeof(int32_t));
    m->lm_w = calloc(3 * HM_N_LANDMARKS, sizeof(float));
    float *lm_cm = calloc(3 * HM_N_LANDMARKS, sizeof(float));
    float *pos_cm = malloc(n3 * sizeof(float));
    int rc = -1;
    if (!m->lm_vid || !m->lm_w || !lm_cm || !pos_cm) { sp_err_set(err, "out of memory"); goto done; }
    for (size_t k = 0; k < n3; k++) pos_cm[k] = 100.0f * m->tmpl0[k];
    /* the committed table (tools/landmark-triangulate.sh) replaces the registration's rows; it
     * is read first so a bad file fails fast. The registration still runs: its figures go to
     * the report (the table keeps its iris and lid/lip contact rows). */
    char lm_path[4096];
    int32_t tab_vid[3 * HM_N_LANDMARKS];
    float tab_w[3 * HM_N_LANDMARKS];
    /* SPHEAR_LANDMARKS=FILE reads another table; =registration keeps the registration's rows
     * (what tools/landmark-triangulate.sh fits from, so a remade table never drifts) */
    const char *env = getenv("SPHEAR_LANDMARKS");
    int use_table = !(env && strcmp(env, "registration") == 0);
    if (!use_table) lm_path[0] = 0;
    else if (env && *env) snprintf(lm_path, sizeof lm_path, "%s", env);
    else if (sp_root_path("model/head/landmarks_triangulated.json", lm_path, sizeof lm_path, err)) goto done;
    if (use_table && hm_lmfile_read(lm_path, m->tmpl0, m->nv0, tab_vid, tab_w, err)) goto done;
    hm_reg_input in = {m->nv0, pos_cm, m->nt, m->wtris, m->tri_part, m->ict68,
                       canon->v, canon->nt, canon->tris, m->eye};
    if (hm_register_landmarks(&in, m->lm_vid, m->lm_w, lm_cm, rep, err)) goto done;
    if (use_table) {
        memcpy(m->lm_vid, tab_vid, sizeof tab_vid);
        memcpy(m->lm_w, tab_w, sizeof tab_w);
        for (int k = 0; k < HM_N_LANDMARKS; k++) {
            const int32_t *v = m->lm_vid + 3 * k;
            for (int c = 0; c < 3; c++) {
                float x = 0.0f;
                if (v[0] >= 0) for (int i = 0; i < 3; i++) x += m->lm_w[3 * k + i] * pos_cm[3 * v[i] + c];
                lm_cm[3 * k + c] = x;
            }
        }
        for (int k = 468; k < HM_N_LANDMARKS; k += 5)
            if (m->lm_vid[3 * k] < 0)
                for (int c = 0; c < 3; c++)
                    lm_cm[3 * k + c] = 0.25f * (lm_cm[3 * (k + 1) + c] + lm_cm[3 * (k + 2) + c] + lm_cm[3 * (k + 3) + c] + lm_cm[3 * (k + 4) + c]);
    }
    free(pos_cm);
    pos_cm = NULL;
    rc = hm_labels_assign(m, lm_cm, err);
done:
    free(pos_cm);
    free(lm_cm);
    return rc;
}

/* the model file, with its metadata (sources, licence, names), parent directories created */
static int build_write(const hm_model *m, const char *dir, const char *out_path, sp_err *err)
{
    char *lic_path = malloc(8192), *lic = NULL;
    if (lic_path) {
        snprintf(lic_path, 8192, "%s/LICENSE", dir);
        lic = read_text(lic_path);
        free(lic_path);
    }
    cJSON *names = cJSON_CreateArray(), *parts = cJSON_CreateArray(), *labels = cJSON_CreateArray();
    for (int i = 0; i < HM_N_EXPRESSION; i++) cJSON_AddItemToArray(names, cJSON_CreateString(hm_expression_name(i)));
    for (int i = 0; i < HM_PART_COUNT; i++) cJSON_AddItemToArray(parts, cJSON_CreateString(hm_part_name(i)));
    for (int i = 0; i < SP_LABEL_COUNT; i++) cJSON_AddItemToArray(labels, cJSON_CreateString(sp_label_name(i)));
    char *ns = cJSON_PrintUnformatted(names), *ps = cJSON_PrintUnformatted(parts), *ls = cJSON_PrintUnformatted(labels);
    cJSON_Delete(names); cJSON_Delete(parts); cJSON_Delete(labels);
    const char *meta[] = {
        "name", "sphear-head",
        "source", "ICT-FaceKit Light (USC ICT, MIT license), github.com/ICT-VGL/ICT-FaceKit",
        "source_commit", HM_ICT_COMMIT,
        "ict_license", lic ? lic : "MIT License, Copyright (c) 2020 USC Institute for Creative Technologies",
        "landmarks_source", "@mediapipe/face_mesh@0.4.1657299874 canonical face geometry (Apache-2.0)",
        "landmarks_table", "model/head/landmarks_triangulated.json (tools/landmark-triangulate.sh: FaceMesh detections on template renders, registration prior)",
        "units", "metres",
        "frame", "ICT axes: +y up, +z forward out of the face, +x towards the subject's left",
        "expression_names", ns,
        "part_names", ps,
        "label_names", ls,
        "landmark_embedding", "landmark_vertices/landmark_weights: barycentric on welded vertices (template row ids); rows with -1 (iris centres 468, 473) are the mean of their 4 rim points",
        NULL, NULL};
    int wr = 0;
    if (!ns || !ps || !ls) wr = sp_err_set(err, "out of memory");
    char parent[4096];
    snprintf(parent, sizeof parent, "%s", out_path);
    char *slash = strrchr(parent, '/');
    if (!wr && slash && slash != parent) { *slash = 0; wr = sp_mkdirs(parent, err); }
    if (!wr) wr = hm_model_write(m, out_path, 0, meta, err);
    free(lic); free(ns); free(ps); free(ls);
    return wr;
}

int hm_model_build(const char *ict_dir_in, const char *facemesh_in, const char *out_path,
                   hm_build_report *rep_out, sp_err *err)
{
    double t0 = now_s();
    hm_build_report rep;
    memset(&rep, 0, sizeof rep);
    char dir[2048], fm_path[4096];
    if (hm_find_ict_dir(ict_dir_in, dir, sizeof dir, err)) return -1;
    if (find_facemesh(facemesh_in, fm_path, sizeof fm_path, err)) return -1;
    fm_canon canon;
    if (fm_canon_load(fm_path, &canon, err)) return -1;

    hm_model M, *m = &M;
    memset(m, 0, sizeof M);
    hm_obj neu;
    memset(&neu, 0, sizeof neu);
    int rc = -1;
    if (read_json_indices(dir, m->ict68, err)) goto done;
    if (read_obj(dir, "generic_neutral_mesh", 0, &neu, err)) goto done;
    if (neu.nf != HM_ICT_NF) { sp_err_set(err, "%s: %d faces in the neutral mesh, expected %d", dir, neu.nf, HM_ICT_NF); goto done; }
    if (build_shapes(dir, &neu, m, err)) goto done;
    rep.import_seconds = now_s() - t0;
    if (build_triangles(&neu, m, err)) goto done;
    if (build_eyes(m, err)) goto done;
    build_neck(m);
    if (build_landmarks(m, &canon, &rep, err)) goto done;
    if (build_write(m, dir, out_path, err)) goto done;
    rep.nverts = m->nv;
    rep.ntris = m->nt;
    rep.total_seconds = now_s() - t0;
    if (rep_out) *rep_out = rep;
    rc = 0;
done:
    hm_obj_free(&neu);
    fm_canon_free(&canon);
    hm_model_clear(m);
    return rc;
}
