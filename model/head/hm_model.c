/* hm_model: the model file (write/load), heads, and the evaluation G.
 *
 * Evaluation order, all on welded vertices (see hm_internal.h):
 *   1. identity:   base = template + sum_i identity_i * D_i      (cached per head)
 *   2. expression: x = base + sum_e w_e * E_e + pupil            (each shape only over the
 *                  welded range where it is non-zero, found at load)
 *   3. gaze:       each eye's two shells rotated about the eye centre
 *   4. pose:       rigid rotation about the neck pivot, blended to zero down the neck
 *   5. normals:    area-weighted over welded triangles (smooth across UV seams), then
 *                  gathered to output vertices with positions; landmarks from barycentrics.
 * Gaze also drives the eyeLook* shapes (lids follow the eye) and blink adds to eyeBlink_*:
 * the builder removed the eyeball part of the eyeLook* deltas, so the eye turns once. */
#include "hm_internal.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sp_math.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}



static const char *const part_names[HM_PART_COUNT] = {
    "face", "head_neck", "mouth_socket", "eye_socket_left", "eye_socket_right", "gums_tongue",
    "tooth00", "tooth01", "tooth02", "tooth03", "tooth04", "tooth05", "tooth06", "tooth07",
    "tooth08", "tooth09", "tooth10", "tooth11", "tooth12", "tooth13", "tooth14", "tooth15",
    "tooth16", "tooth17", "tooth18", "tooth19", "tooth20", "tooth21", "tooth22", "tooth23",
    "tooth24", "tooth25", "tooth26", "tooth27", "tooth28", "tooth29", "tooth30", "tooth31",
    "cornea_left", "eyeball_left", "cornea_right", "eyeball_right", "lacrimal_left",
    "lacrimal_right", "eyelashes_left", "eyelashes_right"};

const char *hm_part_name(int part) { return (part >= 0 && part < HM_PART_COUNT) ? part_names[part] : NULL; }

void hm_params_neutral(hm_params *p) { memset(p, 0, sizeof *p); }

int hm_model_ict_vertex(const hm_model *m, int i) { return (i >= 0 && i < HM_ICT_NV) ? m->ict_to_out[i] : -1; }
const int32_t *hm_model_ict68(const hm_model *m) { return m->ict68; }

void hm_model_clear(hm_model *m)
{
    free(m->tmpl0); free(m->out_src); free(m->uv); free(m->tmpl); free(m->tris);
    free(m->tri_part); free(m->tri_label); free(m->tri_region);
    free(m->id_d); free(m->ex_d); free(m->pu_d); free(m->lm_vid); free(m->lm_w); free(m->wtris);
    for (int e = 0; e < 2; e++)
        for (int k = 0; k < 2; k++) free(m->lid[e][k]);
    memset(m, 0, sizeof *m);
}

void hm_model_free(hm_model *m)
{
    if (!m) return;
    hm_model_clear(m);
    free(m);
}

static const char *lid_tensor[2][2] = {{"lid_margin_right_upper", "lid_margin_right_lower"},
                                       {"lid_margin_left_upper", "lid_margin_left_lower"}};

/* ------------------------------------------------------------------ writing */

int hm_model_write(const hm_model *m, const char *path, int deltas_f16, const char *const *meta,
                   sp_err *err)
{
    hm_st_writer w;
    hm_st_init(&w);
    int rc = -1;
    uint16_t *h16 = NULL;
    size_t n_id = (size_t)HM_N_IDENTITY * 3 * (size_t)m->nv0, n_ex = (size_t)HM_N_EXPRESSION * 3 * (size_t)m->nv0,
           n_pu = (size_t)HM_N_PUPIL * 3 * (size_t)m->nv0;
    int32_t eye_range[4], part_ranges[2 * HM_PART_COUNT];
    float eye_off[6], eye_axis[6], eye_look[8], neck[5];
    for (int e = 0; e < 2; e++) {
        eye_range[2 * e] = m->eye[e].rot_lo;
        eye_range[2 * e + 1] = m->eye[e].rot_hi;
        for (int k = 0; k < 3; k++) { eye_off[3 * e + k] = m->eye[e].centre_off[k]; eye_axis[3 * e + k] = m->eye[e].axis[k]; }
        for (int k = 0; k < 4; k++) eye_look[4 * e + k] = m->eye[e].look_deg[k];
    }
    for (int p = 0; p < HM_PART_COUNT; p++) { part_ranges[2 * p] = m->part_first[p]; part_ranges[2 * p + 1] = m->part_count[p]; }
    for (int k = 0; k < 3; k++) neck[k] = m->neck_pivot[k];
    neck[3] = m->neck_y0;
    neck[4] = m->neck_y1;
    for (const char *const *kv = meta; kv && kv[0]; kv += 2)
        if (hm_st_meta(&w, kv[0], kv[1], err)) goto done;
    char fv[16];
    snprintf(fv, sizeof fv, "%d", HM_FORMAT_VERSION);
    if (hm_st_meta(&w, "format_version", fv, err) ||
        hm_st_meta(&w, "deltas_dtype", deltas_f16 ? "F16" : "F32", err))
        goto done;
    {
        int64_t s_v0[2] = {m->nv0, 3}, s_v[1] = {m->nv}, s_uv[2] = {m->nv, 2}, s_t[2] = {m->nt, 3},
                s_t1[1] = {m->nt}, s_id[3] = {HM_N_IDENTITY, m->nv0, 3},
                s_ex[3] = {HM_N_EXPRESSION, m->nv0, 3}, s_pu[3] = {HM_N_PUPIL, m->nv0, 3},
                s_lm[2] = {HM_N_LANDMARKS, 3}, s_e2[2] = {2, 2}, s_e3[2] = {2, 3}, s_e4[2] = {2, 4},
                s_n[1] = {5}, s_pr[2] = {HM_PART_COUNT, 2}, s_68[1] = {68};
        const char *dt = deltas_f16 ? "F16" : "F32";
        const void *id = m->id_d, *ex = m->ex_d, *pu = m->pu_d;
        if (deltas_f16) {
            h16 = malloc((n_id + n_ex + n_pu) * sizeof *h16);
            if (!h16) { sp_err_set(err, "out of memory"); goto done; }
            for (size_t i = 0; i < n_id; i++) h16[i] = hm_f32_to_f16(m->id_d[i]);
            for (size_t i = 0; i < n_ex; i++) h16[n_id + i] = hm_f32_to_f16(m->ex_d[i]);
            for (size_t i = 0; i < n_pu; i++) h16[n_id + n_ex + i] = hm_f32_to_f16(m->pu_d[i]);
            id = h16; ex = h16 + n_id; pu = h16 + n_id + n_ex;
        }
        if (hm_st_add(&w, "template", "F32", 2, s_v0, m->tmpl0, err) ||
            hm_st_add(&w, "vertex_source", "I32", 1, s_v, m->out_src, err) ||
            hm_st_add(&w, "uv", "F32", 2, s_uv, m->uv, err) ||
            hm_st_add(&w, "triangles", "I32", 2, s_t, m->tris, err) ||
            hm_st_add(&w, "triangle_part", "U8", 1, s_t1, m->tri_part, err) ||
            hm_st_add(&w, "triangle_label", "U8", 1, s_t1, m->tri_label, err) ||
            hm_st_add(&w, "triangle_region", "U8", 1, s_t1, m->tri_region, err) ||
            hm_st_add(&w, "part_ranges", "I32", 2, s_pr, part_ranges, err) ||
            hm_st_add(&w, "identity_deltas", dt, 3, s_id, id, err) ||
            hm_st_add(&w, "expression_deltas", dt, 3, s_ex, ex, err) ||
            hm_st_add(&w, "pupil_deltas", dt, 3, s_pu, pu, err) ||
            hm_st_add(&w, "landmark_vertices", "I32", 2, s_lm, m->lm_vid, err) ||
            hm_st_add(&w, "landmark_weights", "F32", 2, s_lm, m->lm_w, err) ||
            hm_st_add(&w, "eye_rotated_range", "I32", 2, s_e2, eye_range, err) ||
            hm_st_add(&w, "eye_centre_offset", "F32", 2, s_e3, eye_off, err) ||
            hm_st_add(&w, "eye_axis", "F32", 2, s_e3, eye_axis, err) ||
            hm_st_add(&w, "eye_look_deg", "F32", 2, s_e4, eye_look, err) ||
            hm_st_add(&w, "neck_pivot_blend", "F32", 1, s_n, neck, err) ||
            hm_st_add(&w, "ict68_vertices", "I32", 1, s_68, m->ict68, err))
            goto done;
        for (int e = 0; e < 2; e++)
            for (int k = 0; k < 2; k++) {
                int64_t s[1] = {m->lid_n[e][k]};
                if (hm_st_add(&w, lid_tensor[e][k], "I32", 1, s, m->lid[e][k], err)) goto done;
            }
    }
    rc = hm_st_write(&w, path, err);
done:
    free(h16);
    hm_st_free(&w);
    return rc;
}

/* ------------------------------------------------------------------ loading */

/* Float tensors must be finite and of a plausible size (metres for geometry): a NaN or an
 * exponent flip that got past the checksums (a file resealed by hand, a broken writer) is
 * caught here, before any of it reaches evaluation or Embree. One pass, ~12 ms for the
 * 12.6 M floats of the model (the CRCs take ~37 ms). */
static int check_floats(const char *path, const char *name, const float *v, size_t n, float lo, float hi, sp_err *err)
{
    size_t i = 0;
    for (; i + 1024 <= n; i += 1024) { /* branch-free blocks: ~1 ns per value */
        int ok = 1;
        for (size_t k = 0; k < 1024; k++) ok &= (v[i + k] >= lo) & (v[i + k] <= hi);
        if (!ok) break;
    }
    for (; i < n; i++)
        if (!(v[i] >= lo && v[i] <= hi)) {
            if (!isfinite(v[i]))
                return sp_err_input(err, "%s: model file is corrupt: tensor '%s' element %zu is %s; rebuild it with "
                                    "'sphear-gen model build'", path, name, i, isnan(v[i]) ? "NaN" : "infinite");
            return sp_err_input(err, "%s: model file is corrupt: tensor '%s' element %zu is %g, outside the plausible "
                                "range [%g, %g]; rebuild it with 'sphear-gen model build'", path, name, i, (double)v[i],
                                (double)lo, (double)hi);
        }
    return 0;
}

static int get_copy(const hm_st_file *f, const char *name, const char *dtype, int ndim,
                    const int64_t *shape, void **dst, hm_st_tensor *t, sp_err *err)
{
    if (hm_st_get(f, name, dtype, ndim, shape, t, err)) return -1;
    *dst = malloc(t->nbytes ? t->nbytes : 1);
    if (!*dst) return sp_err_set(err, "%s: out of memory", f->path);
    memcpy(*dst, t->data, t->nbytes);
    return 0;
}

/* get_copy for an F32 tensor whose every value must lie in [lo, hi]. */
static int get_floats(const hm_st_file *f, const char *name, int ndim, const int64_t *shape, float lo, float hi,
                      float **dst, hm_st_tensor *t, sp_err *err)
{
    if (get_copy(f, name, "F32", ndim, shape, (void **)dst, t, err)) return -1;
    return check_floats(f->path, name, *dst, t->nbytes / sizeof(float), lo, hi, err);
}

/* Reads a small F32 tensor of exactly n values into dst, checking them. */
static int get_small(const hm_st_file *f, const char *name, int ndim, const int64_t *shape, float lo, float hi,
                     float *dst, size_t n, sp_err *err)
{
    hm_st_tensor t;
    if (hm_st_get(f, name, "F32", ndim, shape, &t, err)) return -1;
    memcpy(dst, t.data, n * sizeof(float));
    return check_floats(f->path, name, dst, n, lo, hi, err);
}

#define HM_MAX_DELTA_M 1.0f    /* ICT's largest delta is 3.8 cm */
#define HM_MAX_COORD_M 10.0f   /* template coordinates: a head is 0.3 m */

static int get_deltas(const hm_st_file *f, const char *name, int f16, int n, int nv0, float **dst,
                      sp_err *err)
{
    hm_st_tensor t;
    int64_t s[3] = {n, nv0, 3};
    if (hm_st_get(f, name, f16 ? "F16" : "F32", 3, s, &t, err)) return -1;
    size_t cnt = (size_t)n * (size_t)nv0 * 3;
    *dst = malloc(cnt * sizeof(float) + 1);
    if (!*dst) return sp_err_set(err, "%s: out of memory", f->path);
    if (f16) {
        const unsigned char *b = t.data;
        for (size_t i = 0; i < cnt; i++) (*dst)[i] = hm_f16_to_f32((uint16_t)(b[2 * i] | (b[2 * i + 1] << 8)));
    } else
        memcpy(*dst, t.data, cnt * sizeof(float));
    return check_floats(f->path, name, *dst, cnt, -HM_MAX_DELTA_M, HM_MAX_DELTA_M, err);
}

/* Welded range [lo, hi) where a shape's deltas are non-zero. */
static void nonzero_range(const float *d, int nv0, int *lo, int *hi)
{
    int a = 0, b = nv0;
    while (a < nv0 && d[3 * a] == 0 && d[3 * a + 1] == 0 && d[3 * a + 2] == 0) a++;
    while (b > a && d[3 * b - 3] == 0 && d[3 * b - 2] == 0 && d[3 * b - 1] == 0) b--;
    *lo = a;
    *hi = b;
}

/* format version, checksums, delta type, expression names */
static int load_header(hm_st_file *f, hm_model *m, sp_err *err)
{
    const char *path = f->path;
    const char *fv = hm_st_meta_get(f, "format_version");
    if (!fv || atoi(fv) != HM_FORMAT_VERSION)
        return sp_err_input(err, "%s: model format version %s, this build reads version %d%s (rebuild it with "
                            "`sphear-gen model build -o %s`)", path, fv ? fv : "(none)", HM_FORMAT_VERSION,
                            fv && atoi(fv) < HM_FORMAT_VERSION ? "; older files carry no checksums" : "", path);
    if (!f->header_crc)
        return sp_err_input(err, "%s: model file is corrupt (its header checksum is missing); rebuild it with 'sphear-gen model build'", path);
    if (hm_st_verify(f, err)) return -1;
    const char *dd = hm_st_meta_get(f, "deltas_dtype");
    m->deltas_f16 = dd && strcmp(dd, "F16") == 0;
    const char *names = hm_st_meta_get(f, "expression_names");
    cJSON *a = names ? cJSON_Parse(names) : NULL;
    int ok = cJSON_IsArray(a) && cJSON_GetArraySize(a) == HM_N_EXPRESSION;
    for (int i = 0; ok && i < HM_N_EXPRESSION; i++) {
        cJSON *s = cJSON_GetArrayItem(a, i);
        ok = cJSON_IsString(s) && strcmp(s->valuestring, hm_expression_name(i)) == 0;
    }
    cJSON_Delete(a);
    if (!ok) return sp_err_input(err, "%s: expression_names metadata missing or not ICT's 53 names in order", path);
    return 0;
}

/* the sizes and the large tensors (copied, value-checked) */
static int load_arrays(hm_st_file *f, hm_model *m, sp_err *err)
{
    hm_st_tensor t;
    if (hm_st_get(f, "template", "F32", 2, (int64_t[]){-1, 3}, &t, err)) return -1;
    m->nv0 = (int)t.shape[0];
    if (hm_st_get(f, "vertex_source", "I32", 1, (int64_t[]){-1}, &t, err)) return -1;
    m->nv = (int)t.shape[0];
    if (hm_st_get(f, "triangles", "I32", 2, (int64_t[]){-1, 3}, &t, err)) return -1;
    m->nt = (int)t.shape[0];
    if (m->nv0 < 3 || m->nv < 3 || m->nt < 1)
        return sp_err_input(err, "%s: model file is corrupt: %d welded vertices, %d vertices, %d triangles (expected at least "
                            "3, 3 and 1)", f->path, m->nv0, m->nv, m->nt);
    int64_t s_v0[2] = {m->nv0, 3}, s_v[1] = {m->nv}, s_uv[2] = {m->nv, 2}, s_t[2] = {m->nt, 3},
            s_t1[1] = {m->nt}, s_lm[2] = {HM_N_LANDMARKS, 3};
    if (get_floats(f, "template", 2, s_v0, -HM_MAX_COORD_M, HM_MAX_COORD_M, &m->tmpl0, &t, err) ||
        get_copy(f, "vertex_source", "I32", 1, s_v, (void **)&m->out_src, &t, err) ||
        get_floats(f, "uv", 2, s_uv, -1000.f, 1000.f, &m->uv, &t, err) ||
        get_copy(f, "triangles", "I32", 2, s_t, (void **)&m->tris, &t, err) ||
        get_copy(f, "triangle_part", "U8", 1, s_t1, (void **)&m->tri_part, &t, err) ||
        get_copy(f, "triangle_label", "U8", 1, s_t1, (void **)&m->tri_label, &t, err) ||
        get_copy(f, "triangle_region", "U8", 1, s_t1, (void **)&m->tri_region, &t, err) ||
        get_copy(f, "landmark_vertices", "I32", 2, s_lm, (void **)&m->lm_vid, &t, err) ||
        get_floats(f, "landmark_weights", 2, s_lm, -1.f, 2.f, &m->lm_w, &t, err) ||
        get_deltas(f, "identity_deltas", m->deltas_f16, HM_N_IDENTITY, m->nv0, &m->id_d, err) ||
        get_deltas(f, "expression_deltas", m->deltas_f16, HM_N_EXPRESSION, m->nv0, &m->ex_d, err) ||
        get_deltas(f, "pupil_deltas", m->deltas_f16, HM_N_PUPIL, m->nv0, &m->pu_d, err))
        return -1;
    return 0;
}

/* part ranges, eyes, neck, ICT's 68 points, lid margins */
static int load_small_tensors(hm_st_file *f, hm_model *m, sp_err *err)
{
    hm_st_tensor t;
    int64_t s_pr[2] = {HM_PART_COUNT, 2};
    int32_t pr[2 * HM_PART_COUNT], er[4];
    float eo[6], ea[6], el[8], nk[5];
    if (hm_st_get(f, "part_ranges", "I32", 2, s_pr, &t, err)) return -1;
    memcpy(pr, t.data, sizeof pr);
    if (hm_st_get(f, "eye_rotated_range", "I32", 2, (int64_t[]){2, 2}, &t, err)) return -1;
    memcpy(er, t.data, sizeof er);
    if (get_small(f, "eye_centre_offset", 2, (int64_t[]){2, 3}, -1.f, 1.f, eo, 6, err) ||
        get_small(f, "eye_axis", 2, (int64_t[]){2, 3}, -1.01f, 1.01f, ea, 6, err) ||
        get_small(f, "eye_look_deg", 2, (int64_t[]){2, 4}, -360.f, 360.f, el, 8, err) ||
        get_small(f, "neck_pivot_blend", 1, (int64_t[]){5}, -HM_MAX_COORD_M, HM_MAX_COORD_M, nk, 5, err))
        return -1;
    if (!(nk[4] > nk[3]))
        return sp_err_input(err, "%s: model file is corrupt: neck blend starts at y = %g m and ends at y = %g m (expected "
                            "start < end)", f->path, (double)nk[3], (double)nk[4]);
    if (hm_st_get(f, "ict68_vertices", "I32", 1, (int64_t[]){68}, &t, err)) return -1;
    memcpy(m->ict68, t.data, sizeof m->ict68);
    for (int p = 0; p < HM_PART_COUNT; p++) { m->part_first[p] = pr[2 * p]; m->part_count[p] = pr[2 * p + 1]; }
    for (int e = 0; e < 2; e++) {
        m->eye[e].rot_lo = er[2 * e];
        m->eye[e].rot_hi = er[2 * e + 1];
        for (int k = 0; k < 3; k++) { m->eye[e].centre_off[k] = eo[3 * e + k]; m->eye[e].axis[k] = ea[3 * e + k]; }
        for (int k = 0; k < 4; k++) m->eye[e].look_deg[k] = el[4 * e + k];
    }
    for (int k = 0; k < 3; k++) m->neck_pivot[k] = nk[k];
    m->neck_y0 = nk[3];
    m->neck_y1 = nk[4];
    for (int e = 0; e < 2; e++)
        for (int k = 0; k < 2; k++) {
            if (get_copy(f, lid_tensor[e][k], "I32", 1, (int64_t[]){-1}, (void **)&m->lid[e][k], &t, err)) return -1;
            m->lid_n[e][k] = (int)t.shape[0];
        }
    return 0;
}

/* validate indices: a corrupt file must give an error, not a crash */
static int load_validate(const hm_model *m, const char *path, sp_err *err)
{
    for (int i = 0; i < m->nv; i++)
        if (m->out_src[i] >= (uint32_t)m->nv0) return sp_err_input(err, "%s: model file is corrupt: vertex_source[%d] = %u, expected < %d", path, i, m->out_src[i], m->nv0);
    for (int i = 0; i < 3 * m->nt; i++)
        if (m->tris[i] >= (uint32_t)m->nv) return sp_err_input(err, "%s: model file is corrupt: triangles[%d] has vertex %u, expected < %d", path, i / 3, m->tris[i], m->nv);
    for (int i = 0; i < m->nt; i++)
        if (m->tri_part[i] >= HM_PART_COUNT) return sp_err_input(err, "%s: model file is corrupt: triangle_part[%d] = %d, expected < %d", path, i, m->tri_part[i], HM_PART_COUNT);
    for (int l = 0; l < HM_N_LANDMARKS; l++) {
        /* a landmark is three vertices, or (iris centres) none */
        const int32_t *v = m->lm_vid + 3 * l;
        int none = v[0] == -1 && v[1] == -1 && v[2] == -1, centre = l == 468 || l == 473;
        int ok = (none && centre) || (v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[0] < m->nv0 && v[1] < m->nv0 && v[2] < m->nv0);
        if (!ok) return sp_err_input(err, "%s: model file is corrupt: landmark_vertices[%d] = (%d, %d, %d) out of range", path, l, v[0], v[1], v[2]);
    }
    for (int p = 0; p < HM_PART_COUNT; p++)
        if (m->part_first[p] < 0 || m->part_count[p] < 0 || m->part_first[p] > m->nt - m->part_count[p])
            return sp_err_input(err, "%s: model file is corrupt: part_ranges[%d] = (%d, %d) outside the %d triangles", path, p,
                                m->part_first[p], m->part_count[p], m->nt);
    for (int e = 0; e < 2; e++) {
        if (m->eye[e].rot_lo < 0 || m->eye[e].rot_hi > m->nv0 || m->eye[e].rot_lo >= m->eye[e].rot_hi)
            return sp_err_input(err, "%s: model file is corrupt: eye_rotated_range[%d] = [%d, %d) outside the %d welded vertices", path, e,
                                m->eye[e].rot_lo, m->eye[e].rot_hi, m->nv0);
        for (int k = 0; k < 2; k++)
            for (int i = 0; i < m->lid_n[e][k]; i++)
                if (m->lid[e][k][i] >= (uint32_t)m->nv) return sp_err_input(err, "%s: model file is corrupt: %s[%d] out of range", path, lid_tensor[e][k], i);
    }
    for (int i = 0; i < 68; i++)
        if (m->ict68[i] < 0 || m->ict68[i] >= HM_ICT_NV) return sp_err_input(err, "%s: model file is corrupt: ict68_vertices[%d] out of range", path, i);
    return 0;
}

/* derived arrays: template per output vertex, welded triangles, ICT -> output ids, delta ranges */
static int load_derive(hm_model *m, sp_err *err)
{
    m->tmpl = malloc(sizeof(float) * 3 * (size_t)m->nv);
    m->wtris = malloc(sizeof(uint32_t) * 3 * (size_t)m->nt);
    if (!m->tmpl || !m->wtris) return sp_err_set(err, "out of memory");
    for (int i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++) m->tmpl[3 * i + k] = m->tmpl0[3 * m->out_src[i] + (uint32_t)k];
    for (int i = 0; i < 3 * m->nt; i++) m->wtris[i] = m->out_src[m->tris[i]];
    for (int i = 0; i < HM_ICT_NV; i++) m->ict_to_out[i] = -1;
    for (int i = m->nv - 1; i >= 0; i--) {
        int w = (int)m->out_src[i];
        int ict = w < 24999 ? w : w + (25350 - 24999 + 1);
        if (ict < HM_ICT_NV) m->ict_to_out[ict] = i;
    }
    for (int e = 0; e < HM_N_EXPRESSION; e++) nonzero_range(m->ex_d + (size_t)e * 3 * (size_t)m->nv0, m->nv0, &m->ex_lo[e], &m->ex_hi[e]);
    for (int e = 0; e < HM_N_PUPIL; e++) nonzero_range(m->pu_d + (size_t)e * 3 * (size_t)m->nv0, m->nv0, &m->pu_lo[e], &m->pu_hi[e]);
    return 0;
}

/* Everything after the container: format version, checksums, tensors, value checks. */
static int load_model(hm_st_file *f, hm_model **out, sp_err *err)
{
    hm_model *m = calloc(1, sizeof *m);
    if (!m) return sp_err_set(err, "out of memory");
    if (load_header(f, m, err) || load_arrays(f, m, err) || load_small_tensors(f, m, err) ||
        load_validate(m, f->path, err) || load_derive(m, err)) {
        hm_model_free(m);
        return -1;
    }
    *out = m;
    return 0;
}

int hm_model_load(const char *path, hm_model **out, sp_err *err)
{
    *out = NULL;
    hm_st_file f;
    if (hm_st_open(path, &f, err)) return -1;
    int rc = load_model(&f, out, err);
    hm_st_close(&f);
    return rc;
}

int hm_model_load_mem(const char *name, const void *buf, size_t len, hm_model **out, sp_err *err)
{
    *out = NULL;
    hm_st_file f;
    if (hm_st_open_mem(name, buf, len, &f, err)) return -1;
    int rc = load_model(&f, out, err);
    hm_st_close(&f);
    return rc;
}

/* ------------------------------------------------------------------ heads */

struct hm_head_cache {
    double t[5];   /* seconds spent: identity, expression, gaze, pose, normals+gather (bench) */
    float identity[HM_N_IDENTITY];
    int valid;
    float *base;   /* [3*nv0] template + identity */
    float *x;      /* [3*nv0] working positions */
    float *n;      /* [3*nv0] normal accumulator */
    float *wblend; /* [nv0] pose weight per welded vertex */
};

const double *hm_head_timings(const hm_head *h) { return h->cache->t; }

void hm_head_free(hm_head *h)
{
    if (!h) return;
    if (h->cache) {
        free(h->cache->base);
        free(h->cache->x);
        free(h->cache->n);
        free(h->cache->wblend);
        free(h->cache);
    }
    free(h->pos);
    free(h->nrm);
    free(h);
}

hm_head *hm_head_new(const hm_model *m)
{
    hm_head *h = calloc(1, sizeof *h);
    if (!h) return NULL;
    h->cache = calloc(1, sizeof *h->cache);
    h->pos = malloc(sizeof(float) * 3 * (size_t)m->nv);
    h->nrm = malloc(sizeof(float) * 3 * (size_t)m->nv);
    if (!h->cache || !h->pos || !h->nrm) { hm_head_free(h); return NULL; }
    struct hm_head_cache *c = h->cache;
    c->base = malloc(sizeof(float) * 3 * (size_t)m->nv0);
    c->x = malloc(sizeof(float) * 3 * (size_t)m->nv0);
    c->n = malloc(sizeof(float) * 3 * (size_t)m->nv0);
    c->wblend = malloc(sizeof(float) * (size_t)m->nv0);
    if (!c->base || !c->x || !c->n || !c->wblend) { hm_head_free(h); return NULL; }
    for (int i = 0; i < m->nv0; i++) {
        float y = m->tmpl0[3 * i + 1], t = (y - m->neck_y0) / (m->neck_y1 - m->neck_y0);
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        c->wblend[i] = t * t * (3 - 2 * t);
    }
    h->nverts = m->nv;
    h->uv = m->uv;
    h->tmpl = m->tmpl;
    h->ntris = m->nt;
    h->tris = m->tris;
    h->tri_part = m->tri_part;
    h->tri_label = m->tri_label;
    h->tri_region = m->tri_region;
    for (int p = 0; p < HM_PART_COUNT; p++) { h->part_first[p] = m->part_first[p]; h->part_count[p] = m->part_count[p]; }
    for (int k = 0; k < HM_N_TEETH; k++) {
        h->tooth_first[k] = m->part_first[HM_PART_TOOTH0 + k];
        h->tooth_count[k] = m->part_count[HM_PART_TOOTH0 + k];
    }
    for (int e = 0; e < 2; e++)
        for (int k = 0; k < 2; k++) { h->lid_margin[e][k] = m->lid[e][k]; h->lid_margin_n[e][k] = m->lid_n[e][k]; }
    hm_params p;
    hm_params_neutral(&p);
    sp_err err;
    if (hm_eval(m, &p, h, &err)) { hm_head_free(h); return NULL; }
    return h;
}

#define HM_EVAL_MAX_M 1000.0f /* no evaluated vertex is farther from the origin (per axis) */

static float clamp01(float x) { return x < 0 ? 0 : (x > 1 ? 1 : x); }

/* Rotation taking +z to the gaze direction (yaw about +y towards +x, pitch up). */
static sp_m3 gaze_rot(float yaw_deg, float pitch_deg)
{
    return sp_m3_mul(sp_m3_rot_y(yaw_deg * SP_DEG2RAD), sp_m3_rot_x(-pitch_deg * SP_DEG2RAD));
}

/* The error for welded vertex w evaluated to v: names its part and output vertex. */
static int eval_fail(const hm_model *m, int w, const float *v, sp_err *err)
{
    int part = -1, o = -1;
    for (int t = 0; t < m->nt && part < 0; t++)
        for (int k = 0; k < 3; k++)
            if (m->wtris[3 * t + k] == (uint32_t)w) { part = m->tri_part[t]; break; }
    for (int i = 0; i < m->nv && o < 0; i++)
        if (m->out_src[i] == (uint32_t)w) o = i;
    const char *pn = part >= 0 ? hm_part_name(part) : "none";
    if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]))
        return sp_err_input(err, "model evaluation produced a non-finite vertex (part %s, vertex %d): the model file "
                            "or parameters are corrupt", pn, o);
    return sp_err_input(err, "model evaluation produced a vertex %g m from the origin (part %s, vertex %d; at most "
                        "%g m expected): the model file or parameters are corrupt",
                        sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]), pn, o, (double)HM_EVAL_MAX_M);
}

/* 1. identity: base = template + identity deltas (cached per identity) */
static void eval_identity(const hm_model *m, const hm_params *p, struct hm_head_cache *c)
{
    const size_t n3 = 3 * (size_t)m->nv0;
    if (c->valid && memcmp(c->identity, p->identity, sizeof c->identity) == 0) return;
    memcpy(c->base, m->tmpl0, n3 * sizeof(float));
    for (int i = 0; i < HM_N_IDENTITY; i++) {
        float w = p->identity[i];
        if (w == 0.0f) continue;
        const float *d = m->id_d + (size_t)i * n3;
        float *b = c->base;
        for (size_t k = 0; k < n3; k++) b[k] += w * d[k];
    }
    memcpy(c->identity, p->identity, sizeof c->identity);
    c->valid = 1;
}

/* 2a. expression weights: user's, plus blink and the gaze-driven lid shapes */
static int eval_weights(const hm_model *m, const hm_params *p, float w[HM_N_EXPRESSION], sp_err *err)
{
    for (int e = 0; e < HM_N_EXPRESSION; e++) {
        if (!isfinite(p->expression[e])) return sp_err_set(err, "expression[%d] is not finite", e);
        w[e] = clamp01(p->expression[e]);
    }
    if (!isfinite(p->gaze_yaw_deg) || !isfinite(p->gaze_pitch_deg) || !isfinite(p->head_yaw_deg) ||
        !isfinite(p->head_pitch_deg) || !isfinite(p->head_roll_deg) || !isfinite(p->blink) || !isfinite(p->pupil))
        return sp_err_set(err, "pose/gaze/blink/pupil parameters must be finite");
    w[HM_EXPR_EYE_BLINK_L] = clamp01(w[HM_EXPR_EYE_BLINK_L] + p->blink);
    w[HM_EXPR_EYE_BLINK_R] = clamp01(w[HM_EXPR_EYE_BLINK_R] + p->blink);
    /* look_deg order: up, down, in, out. Yaw > 0 looks towards +x: the left eye (at +x)
     * looks out, the right eye in. */
    float yaw = p->gaze_yaw_deg, pitch = p->gaze_pitch_deg;
    const hm_eye *L = &m->eye[HM_EYE_LEFT], *R = &m->eye[HM_EYE_RIGHT];
#define ADDW(e, a, deg) w[e] = clamp01(w[e] + ((deg) > 0 ? (a) / (deg) : 0))
    if (pitch > 0) { ADDW(HM_EXPR_EYE_LOOK_UP_L, pitch, L->look_deg[0]); ADDW(HM_EXPR_EYE_LOOK_UP_R, pitch, R->look_deg[0]); }
    if (pitch < 0) { ADDW(HM_EXPR_EYE_LOOK_DOWN_L, -pitch, L->look_deg[1]); ADDW(HM_EXPR_EYE_LOOK_DOWN_R, -pitch, R->look_deg[1]); }
    if (yaw > 0) { ADDW(HM_EXPR_EYE_LOOK_OUT_L, yaw, L->look_deg[3]); ADDW(HM_EXPR_EYE_LOOK_IN_R, yaw, R->look_deg[2]); }
    if (yaw < 0) { ADDW(HM_EXPR_EYE_LOOK_IN_L, -yaw, L->look_deg[2]); ADDW(HM_EXPR_EYE_LOOK_OUT_R, -yaw, R->look_deg[3]); }
#undef ADDW
    return 0;
}

/* 2b. x = base + expression and pupil deltas */
static void eval_expression(const hm_model *m, const hm_params *p, const float w[HM_N_EXPRESSION],
                            const float *base, float *x)
{
    const size_t n3 = 3 * (size_t)m->nv0;
    memcpy(x, base, n3 * sizeof(float));
    for (int e = 0; e < HM_N_EXPRESSION; e++) {
        if (w[e] == 0.0f) continue;
        const float *d = m->ex_d + (size_t)e * n3;
        for (size_t k = 3 * (size_t)m->ex_lo[e]; k < 3 * (size_t)m->ex_hi[e]; k++) x[k] += w[e] * d[k];
    }
    float pu = p->pupil < -1 ? -1 : (p->pupil > 1 ? 1 : p->pupil);
    for (int e = 0; pu != 0.0f && e < HM_N_PUPIL; e++) {
        const float *d = m->pu_d + (size_t)e * n3;
        for (size_t k = 3 * (size_t)m->pu_lo[e]; k < 3 * (size_t)m->pu_hi[e]; k++) x[k] += pu * d[k];
    }
}

/* 3. gaze: rotate each eye's shells about its centre; the (unposed) centres and gaze rays */
static void eval_gaze(const hm_model *m, const hm_params *p, float *x, sp_v3 centre[2], sp_v3 dir[2])
{
    sp_m3 G = gaze_rot(p->gaze_yaw_deg, p->gaze_pitch_deg);
    for (int e = 0; e < 2; e++) {
        const hm_eye *E = &m->eye[e];
        double s[3] = {0, 0, 0};
        for (int i = E->rot_lo; i < E->rot_hi; i++)
            for (int k = 0; k < 3; k++) s[k] += x[3 * i + k];
        double inv = 1.0 / (E->rot_hi - E->rot_lo);
        sp_v3 cc = sp_v3_make((float)(s[0] * inv) + E->centre_off[0], (float)(s[1] * inv) + E->centre_off[1],
                              (float)(s[2] * inv) + E->centre_off[2]);
        centre[e] = cc;
        /* gaze ray = visual axis: straight ahead at rest, turned by the gaze. ICT's optical
         * axes (E->axis, through cornea and iris) sit ~3.6 deg outward, like the human angle
         * kappa, so they are not the line of sight. */
        dir[e] = sp_m3_apply(G, sp_v3_make(0.0f, 0.0f, 1.0f));
        if (p->gaze_yaw_deg == 0.0f && p->gaze_pitch_deg == 0.0f) continue;
        for (int i = E->rot_lo; i < E->rot_hi; i++) {
            sp_v3 q = sp_v3_sub(sp_v3_make(x[3 * i], x[3 * i + 1], x[3 * i + 2]), cc);
            q = sp_v3_add(sp_m3_apply(G, q), cc);
            x[3 * i] = q.x; x[3 * i + 1] = q.y; x[3 * i + 2] = q.z;
        }
    }
}

/* 4. pose about the neck pivot, blended down the neck; the head's pose, eye centres and rays */
static void eval_pose(const hm_model *m, const hm_params *p, const float *wblend, float *x,
                      const sp_v3 centre[2], const sp_v3 dir[2], hm_head *h)
{
    sp_m3 R = sp_m3_mul(sp_m3_rot_y(p->head_yaw_deg * SP_DEG2RAD),
                        sp_m3_mul(sp_m3_rot_x(p->head_pitch_deg * SP_DEG2RAD), sp_m3_rot_z(p->head_roll_deg * SP_DEG2RAD)));
    sp_v3 piv = sp_v3_make(m->neck_pivot[0], m->neck_pivot[1], m->neck_pivot[2]);
    sp_v3 t = sp_v3_sub(piv, sp_m3_apply(R, piv));
    int posed = p->head_yaw_deg != 0.0f || p->head_pitch_deg != 0.0f || p->head_roll_deg != 0.0f;
    if (posed)
        for (int i = 0; i < m->nv0; i++) {
            sp_v3 q = sp_v3_make(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
            sp_v3 r = sp_v3_add(sp_m3_apply(R, q), t);
            float b = wblend[i];
            x[3 * i] = q.x + b * (r.x - q.x);
            x[3 * i + 1] = q.y + b * (r.y - q.y);
            x[3 * i + 2] = q.z + b * (r.z - q.z);
        }
    for (int e = 0; e < 2; e++) {
        sp_v3 cc = sp_v3_add(sp_m3_apply(R, centre[e]), t), d = sp_v3_norm(sp_m3_apply(R, dir[e]));
        h->eye_centre[e][0] = cc.x; h->eye_centre[e][1] = cc.y; h->eye_centre[e][2] = cc.z;
        h->gaze_dir[e][0] = d.x; h->gaze_dir[e][1] = d.y; h->gaze_dir[e][2] = d.z;
    }
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++) h->head_R[3 * r + k] = R.m[r][k];
    h->head_t[0] = t.x; h->head_t[1] = t.y; h->head_t[2] = t.z;
    for (int k = 0; k < 3; k++) h->neck_pivot[k] = m->neck_pivot[k];
}

/* 5a. area-weighted vertex normals of the welded positions */
static void eval_normals(const hm_model *m, const float *x, float *nn)
{
    memset(nn, 0, 3 * (size_t)m->nv0 * sizeof(float));
    for (int i = 0; i < m->nt; i++) {
        const uint32_t *tv = m->wtris + 3 * i;
        const float *a = x + 3 * tv[0], *b = x + 3 * tv[1], *d = x + 3 * tv[2];
        float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
        float cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++) nn[3 * tv[k] + (uint32_t)j] += cr[j];
    }
    for (int i = 0; i < m->nv0; i++) {
        float *v = nn + 3 * i;
        float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (l > 0) { v[0] /= l; v[1] /= l; v[2] /= l; }
        else { v[0] = 0; v[1] = 0; v[2] = 1; }
    }
}

/* 5b. gather to output vertices, landmarks */
static void eval_output(const hm_model *m, const float *x, const float *nn, hm_head *h)
{
    for (int i = 0; i < m->nv; i++) {
        const uint32_t s = m->out_src[i];
        for (int k = 0; k < 3; k++) { h->pos[3 * i + k] = x[3 * s + (uint32_t)k]; h->nrm[3 * i + k] = nn[3 * s + (uint32_t)k]; }
    }
    for (int l = 0; l < HM_N_LANDMARKS; l++) {
        const int32_t *vid = m->lm_vid + 3 * l;
        const float *bw = m->lm_w + 3 * l;
        float q[3] = {0, 0, 0};
        if (vid[0] >= 0)
            for (int j = 0; j < 3; j++)
                for (int k = 0; k < 3; k++) q[k] += bw[j] * x[3 * vid[j] + k];
        for (int k = 0; k < 3; k++) h->lm3d[3 * l + k] = q[k];
    }
    /* iris centres (468, 473): the mean of their four rim points, on the iris plane */
    for (int e = 0; e < 2; e++) {
        int c0 = e == HM_EYE_RIGHT ? 468 : 473;
        if (m->lm_vid[3 * c0] >= 0) continue;
        for (int k = 0; k < 3; k++) {
            float s = 0;
            for (int r = 1; r <= 4; r++) s += h->lm3d[3 * (c0 + r) + k];
            h->lm3d[3 * c0 + k] = 0.25f * s;
        }
    }
}

int hm_eval(const hm_model *m, const hm_params *p, hm_head *h, sp_err *err)
{
    struct hm_head_cache *c = h->cache;
    for (int i = 0; i < HM_N_IDENTITY; i++)
        if (!isfinite(p->identity[i])) return sp_err_set(err, "identity[%d] is not finite", i);
    double t0 = now_s(), t1;
    eval_identity(m, p, c);
    t1 = now_s(); c->t[0] += t1 - t0; t0 = t1;
    float w[HM_N_EXPRESSION];
    if (eval_weights(m, p, w, err)) return -1;
    float *x = c->x;
    eval_expression(m, p, w, c->base, x);
    t1 = now_s(); c->t[1] += t1 - t0; t0 = t1;
    sp_v3 centre[2], dir[2];
    eval_gaze(m, p, x, centre, dir);
    t1 = now_s(); c->t[2] += t1 - t0; t0 = t1;
    eval_pose(m, p, c->wblend, x, centre, dir, h);
    t1 = now_s(); c->t[3] += t1 - t0; t0 = t1;
    eval_normals(m, x, c->n);
    /* Nothing non-finite or absurd leaves the evaluator: it would reach Embree (whose ray
     * validity assertion aborts the process) and the annotations. Bounded positions imply
     * finite normals, landmarks (weights checked at load) and eye centres, so one pass over
     * the welded positions suffices (~0.05 ms); it runs before the head's arrays are written. */
    for (int i = 0; i < m->nv0; i++) {
        const float *v = x + 3 * i;
        if (!(fabsf(v[0]) <= HM_EVAL_MAX_M && fabsf(v[1]) <= HM_EVAL_MAX_M && fabsf(v[2]) <= HM_EVAL_MAX_M))
            return eval_fail(m, i, v, err);
    }
    eval_output(m, x, c->n, h);
    c->t[4] += now_s() - t0;
    return 0;
}
