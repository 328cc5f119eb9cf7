/* write: annotation JSON, image and mask files of a sample; see write.h. */
#include "write.h"

#include "sp_labels.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "exr.h"
#include "img.h"
#include "lmk.h"
#include "sp_file.h"
#include "sp_math.h"

int wr_file_crc(const char *path, uint32_t *crc, sp_err *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) return sp_err_set(err, "%s: cannot read back", path);
    uLong c = crc32(0L, Z_NULL, 0);
    unsigned char buf[1 << 16];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0) c = crc32(c, buf, (uInt)n);
    int bad = ferror(f);
    fclose(f);
    if (bad) return sp_err_set(err, "%s: read error", path);
    *crc = (uint32_t)c;
    return 0;
}

int wr_bytes(const char *path, const void *data, size_t len, uint32_t *crc, sp_err *err)
{
    if (crc) *crc = (uint32_t)crc32(crc32(0L, Z_NULL, 0), data, (uInt)len);
    return sp_file_write_atomic(path, data, len, err);
}

static void mat3(jw *w, const float m[9])
{
    jw_arr_begin(w);
    for (int r = 0; r < 3; r++) jw_num_array(w, m + 3 * r, 3, 7);
    jw_arr_end(w);
}

/* Yaw/pitch/roll (degrees) of a rotation given in the "viewer" frame (x image right, y up,
 * z towards the camera): M = Ry(yaw) Rx(pitch) Rz(roll). */
static void ypr(const float M[9], float out[3])
{
    float s = -M[5];
    if (s > 1) s = 1;
    if (s < -1) s = -1;
    out[0] = atan2f(M[2], M[8]) / SP_DEG2RAD;
    out[1] = asinf(s) / SP_DEG2RAD;
    out[2] = atan2f(M[3], M[4]) / SP_DEG2RAD;
}

static void cam_apply(const rt_camera *c, const float v[3], float out[3], int translate)
{
    for (int r = 0; r < 3; r++)
        out[r] = c->R[r][0] * v[0] + c->R[r][1] * v[1] + c->R[r][2] * v[2] +
                 (translate ? c->t[r] : 0.0f);
}

/* "face_mask": the face region (sp_label_is_face at the pixel centre) as COCO's uncompressed
 * RLE (column-major runs, starting with a run of 0s), and "face_mask_area" in pixels. */
static void face_mask(jw *w, const rt_frame *f)
{
    jw_key(w, "face_mask");
    jw_obj_begin(w);
    jw_key(w, "size");
    jw_arr_begin(w);
    jw_int(w, f->height);
    jw_int(w, f->width);
    jw_arr_end(w);
    jw_key(w, "counts");
    jw_arr_begin(w);
    int cur = 0;
    int64_t run = 0, area = 0;
    for (int x = 0; x < f->width; x++)
        for (int y = 0; y < f->height; y++) {
            int v = sp_label_is_face(f->label[(size_t)y * (size_t)f->width + (size_t)x]);
            area += v;
            if (v != cur) {
                jw_int(w, run);
                run = 0;
                cur = v;
            }
            run++;
        }
    jw_int(w, run);
    jw_arr_end(w);
    jw_obj_end(w);
    jw_key(w, "face_mask_area");
    jw_int(w, area);
}

/* Head-model axes to camera axes (Rhc), and yaw/pitch/roll of diag(1,-1,-1) Rhc. */
static void head_pose(const pl_result *res, float Rhc[9], float angles[3])
{
    const rt_camera *c = &res->cam;
    float M[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            float s = 0;
            for (int k = 0; k < 3; k++) s += c->R[i][k] * res->head->head_R[3 * k + j];
            Rhc[3 * i + j] = s;
        }
    for (int j = 0; j < 9; j++) M[j] = (j < 3 ? 1.0f : -1.0f) * Rhc[j];
    ypr(M, angles);
}

void wr_summary(jw *w, const pl_result *res)
{
    float Rhc[9], a[3];
    head_pose(res, Rhc, a);
    const char *base = strrchr(res->hdri_path, '/');
    jw_obj_begin(w);
    jw_key(w, "yaw_deg");
    jw_num(w, a[0], 2);
    jw_key(w, "pitch_deg");
    jw_num(w, a[1], 2);
    jw_key(w, "roll_deg");
    jw_num(w, a[2], 2);
    static const char *const types[] = {"I", "II", "III", "IV", "V", "VI"};
    const smp_sample *s = res->sample;
    int fz = s->appearance.fitzpatrick;
    jw_key(w, "fitzpatrick");
    jw_str(w, fz >= 1 && fz <= 6 ? types[fz - 1] : "?");
    jw_key(w, "hair_style");
    jw_str(w, hr_style_name(s->hair.p.style));
    jw_key(w, "expression");
    jw_str(w, s->expression);
    jw_key(w, "hdri");
    jw_str(w, base ? base + 1 : res->hdri_path);
    static const char *const sources[] = {"hdri", "sky", "studio"};
    int src = s->lighting.source;
    jw_key(w, "light_source");
    jw_str(w, src >= 0 && src <= 2 ? sources[src] : "?");
    jw_obj_end(w);
}

void wr_annotation(jw *w, const pl_result *res, const char *image_name)
{
    const smp_outputs *outs = &res->sample->outputs;
    const rt_camera *c = &res->cam;
    const hm_head *h = res->head;
    char id[32], seed[32];
    snprintf(id, sizeof id, "%06llu", (unsigned long long)res->sample->index);
    snprintf(seed, sizeof seed, "0x%016llx", (unsigned long long)res->sample->seed);

    jw_obj_begin(w);
    jw_key(w, "format");
    jw_str(w, "sphear-gen annotation 2");
    jw_key(w, "id");
    jw_str(w, id);
    jw_key(w, "index");
    jw_int(w, (int64_t)res->sample->index);
    jw_key(w, "seed");
    jw_str(w, seed);
    jw_key(w, "image");
    if (image_name) jw_str(w, image_name);
    else jw_null(w); /* outputs.rgb = false */
    jw_key(w, "width");
    jw_int(w, c->width);
    jw_key(w, "height");
    jw_int(w, c->height);

    jw_key(w, "camera");
    jw_obj_begin(w);
    float K[9] = {c->fx, 0, c->cx, 0, c->fy, c->cy, 0, 0, 1};
    float R[9];
    for (int i = 0; i < 9; i++) R[i] = c->R[i / 3][i % 3];
    jw_key(w, "K");
    mat3(w, K);
    jw_key(w, "R");
    mat3(w, R);
    jw_key(w, "t");
    jw_num_array(w, c->t, 3, 7);
    jw_key(w, "width");
    jw_int(w, c->width);
    jw_key(w, "height");
    jw_int(w, c->height);
    jw_key(w, "position_world");
    jw_num_array(w, res->cam_pos, 3, 7);
    jw_key(w, "convention");
    jw_str(w, "OpenCV: x_cam = R x_world + t; x right, y down, z forward; u = fx x/z + cx; "
              "pixel (i,j) covers [i,i+1)x[j,j+1), centre at i+0.5 (OpenCV functions put centres at integers: subtract 0.5); metres");
    jw_obj_end(w);

    if (outs->landmarks) { /* outputs.landmarks = false: no landmark arrays */
        jw_key(w, "landmarks_2d");
        jw_arr_begin(w);
        for (int i = 0; i < HM_N_LANDMARKS; i++) jw_num_array(w, res->lm2d + 2 * i, 2, 3);
        jw_arr_end(w);
        jw_key(w, "landmarks_3d");
        jw_arr_begin(w);
        for (int i = 0; i < HM_N_LANDMARKS; i++) jw_num_array(w, res->lm3d_cam + 3 * i, 3, 6);
        jw_arr_end(w);
        jw_key(w, "visibility");
        jw_arr_begin(w);
        for (int i = 0; i < HM_N_LANDMARKS; i++) jw_int(w, res->vis[i]);
        jw_arr_end(w);
        if (outs->landmarks_68) {
            /* A point between two landmarks (the 300w jaw) is interpolated in camera space and
             * projected with K, so K x landmarks_3d = landmarks_2d holds for it too; it takes the
             * visibility of its nearer landmark, or "outside" when it falls out of the image. */
            lmk_jaw jaw = lmk_jaw_parse(outs->jaw_68);
            float p68[2 * LMK_IBUG68_COUNT];
            int v68[LMK_IBUG68_COUNT];
            for (int k = 0; k < LMK_IBUG68_COUNT; k++) {
                lmk_blend b = lmk_ibug68_blend(jaw, k);
                v68[k] = res->vis[lmk_blend_nearer(b)];
                if (b.w == 0) {
                    p68[2 * k] = res->lm2d[2 * b.a];
                    p68[2 * k + 1] = res->lm2d[2 * b.a + 1];
                    continue;
                }
                float pc[3];
                lmk_blend_eval(b, res->lm3d_cam, 3, pc);
                float u = 0, v = 0;
                if (pc[2] > 0) {
                    u = c->fx * pc[0] / pc[2] + c->cx;
                    v = c->fy * pc[1] / pc[2] + c->cy;
                }
                if (!(pc[2] > 0 && u >= 0 && v >= 0 && u < (float)c->width && v < (float)c->height))
                    v68[k] = PL_VIS_OUTSIDE;
                p68[2 * k] = u;
                p68[2 * k + 1] = v;
            }
            jw_key(w, "jaw_68");
            jw_str(w, lmk_jaw_name(jaw));
            jw_key(w, "landmarks_68");
            jw_arr_begin(w);
            for (int k = 0; k < LMK_IBUG68_COUNT; k++) jw_num_array(w, p68 + 2 * k, 2, 3);
            jw_arr_end(w);
            jw_key(w, "visibility_68");
            jw_arr_begin(w);
            for (int k = 0; k < LMK_IBUG68_COUNT; k++) jw_int(w, v68[k]);
            jw_arr_end(w);
        }
        jw_key(w, "face_box");
        jw_num_array(w, res->face_box, 4, 3);
    }
    face_mask(w, res->frame);

    /* head pose relative to the camera */
    float Rhc[9], angles[3], tc[3];
    head_pose(res, Rhc, angles);
    float pivot_w[3];
    for (int r2 = 0; r2 < 3; r2++)
        pivot_w[r2] = h->head_R[3 * r2] * h->neck_pivot[0] + h->head_R[3 * r2 + 1] * h->neck_pivot[1] +
                      h->head_R[3 * r2 + 2] * h->neck_pivot[2] + h->head_t[r2];
    cam_apply(c, pivot_w, tc, 1);
    jw_key(w, "head_pose");
    jw_obj_begin(w);
    jw_key(w, "R");
    mat3(w, Rhc);
    jw_key(w, "t");
    jw_num_array(w, tc, 3, 6);
    jw_key(w, "yaw_deg");
    jw_num(w, angles[0], 3);
    jw_key(w, "pitch_deg");
    jw_num(w, angles[1], 3);
    jw_key(w, "roll_deg");
    jw_num(w, angles[2], 3);
    jw_key(w, "convention");
    jw_str(w, "R maps head-model axes (x subject's left, y up, z out of the face) to camera axes; "
              "t = neck pivot in camera space (m). Angles: diag(1,-1,-1) R = Ry(yaw) Rx(pitch) Rz(roll); "
              "0,0,0 = facing the camera upright; yaw > 0 turns the face towards the subject's "
              "left (image right), pitch > 0 tilts it down, roll > 0 tilts the top towards the "
              "subject's right");
    jw_obj_end(w);

    jw_key(w, "gaze");
    jw_obj_begin(w);
    static const char *const eye_names[2] = {"right", "left"};
    for (int e = 0; e < 2; e++) {
        float o[3], d[3];
        cam_apply(c, h->eye_centre[e], o, 1);
        cam_apply(c, h->gaze_dir[e], d, 0);
        float g[3] = {d[0], -d[1], -d[2]};
        jw_key(w, eye_names[e]);
        jw_obj_begin(w);
        jw_key(w, "origin");
        jw_num_array(w, o, 3, 6);
        jw_key(w, "direction");
        jw_num_array(w, d, 3, 6);
        jw_key(w, "yaw_deg");
        jw_num(w, atan2f(g[0], g[2]) / SP_DEG2RAD, 3);
        jw_key(w, "pitch_deg");
        jw_num(w, asinf(g[1] > 1 ? 1 : g[1] < -1 ? -1 : g[1]) / SP_DEG2RAD, 3);
        jw_obj_end(w);
    }
    jw_obj_end(w);

    jw_key(w, "lighting");
    jw_obj_begin(w);
    jw_key(w, "hdri");
    jw_str(w, res->hdri_path); /* "" for a sky or studio */
    {
        static const char *const sources[] = {"hdri", "sky", "studio"};
        const smp_lighting *l = &res->sample->lighting;
        jw_key(w, "source");
        jw_str(w, l->source >= 0 && l->source <= 2 ? sources[l->source] : "?");
        if (l->source == SMP_LIGHT_SKY) {
            jw_key(w, "sun_elevation_deg");
            jw_num(w, l->sky_sun_elevation_deg, 3);
            jw_key(w, "sun_azimuth_deg");
            jw_num(w, l->sky_sun_azimuth_deg, 3);
            jw_key(w, "turbidity");
            jw_num(w, l->sky_turbidity, 3);
        } else if (l->source == SMP_LIGHT_STUDIO) {
            jw_key(w, "area_lights");
            jw_int(w, l->area_count);
        }
    }
    jw_obj_end(w);

    jw_key(w, "missing_teeth");
    jw_arr_begin(w);
    for (int k = 0; k < HM_N_TEETH; k++)
        if (res->missing_teeth[k]) jw_int(w, k);
    jw_arr_end(w);

    jw_key(w, "params");
    smp_write_json(res->sample, w);
    jw_obj_end(w);
    jw_newline(w);
}

int wr_image_encode(const char *ext, const pl_result *res, const uint8_t *rgb8, int jpeg_quality,
                    void **bytes, size_t *len, sp_err *err)
{
    const rt_frame *f = res->frame;
    if (strcmp(ext, "exr")) return img_encode_u8(ext, f->width, f->height, 3, rgb8, jpeg_quality, bytes, len, err);
    /* EXR through OpenEXR's core like the masks: half R, G, B, and no capture date (OIIO's EXR
     * writer stamps one, which would make the bytes depend on the clock) */
    size_t n = (size_t)f->width * (size_t)f->height;
    float *pl = malloc(sizeof *pl * 3 * n);
    if (!pl) return sp_err_set(err, "image: out of memory");
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) pl[(size_t)k * n + i] = f->rgb[3 * i + (size_t)k];
    exr_channel ch[3] = {{"R", EXR_T_HALF, pl}, {"G", EXR_T_HALF, pl + n}, {"B", EXR_T_HALF, pl + 2 * n}};
    int rc = exr_encode(f->width, f->height, 3, ch, bytes, len, err);
    free(pl);
    return rc;
}

int wr_masks_encode(const pl_result *res, void **bytes, size_t *len, sp_err *err)
{
    const smp_outputs *o = &res->sample->outputs;
    const rt_frame *f = res->frame;
    size_t n = (size_t)f->width * (size_t)f->height;
    float *planes = malloc(sizeof(float) * n * 12);
    uint32_t *label = malloc(sizeof(uint32_t) * n * 2);
    if (!planes || !label) {
        free(planes);
        free(label);
        return sp_err_set(err, "masks: out of memory");
    }
    float *tx = planes, *ty = planes + n, *tz = planes + 2 * n;
    float *nx = planes + 3 * n, *ny = planes + 4 * n, *nz = planes + 5 * n;
    float *ar = planes + 6 * n, *ag = planes + 7 * n, *ab = planes + 8 * n;
    for (size_t i = 0; i < n; i++) {
        tx[i] = f->tmpl[3 * i];
        ty[i] = f->tmpl[3 * i + 1];
        tz[i] = f->tmpl[3 * i + 2];
        label[i] = f->label[i];
        float nw[3] = {f->normal[3 * i], f->normal[3 * i + 1], f->normal[3 * i + 2]}, nc[3];
        cam_apply(&res->cam, nw, nc, 0);
        nx[i] = nc[0];
        ny[i] = nc[1];
        nz[i] = nc[2];
        ar[i] = f->albedo[3 * i];
        ag[i] = f->albedo[3 * i + 1];
        ab[i] = f->albedo[3 * i + 2];
    }
    const rt_frame *b = res->frame_bare;
    float *bx = planes + 9 * n, *by = planes + 10 * n, *bz = planes + 11 * n;
    uint32_t *blabel = label + n;
    if (b)
        for (size_t i = 0; i < n; i++) {
            bx[i] = b->tmpl[3 * i];
            by[i] = b->tmpl[3 * i + 1];
            bz[i] = b->tmpl[3 * i + 2];
            blabel[i] = b->label[i];
        }
    exr_channel ch[16];
    int need = 5 + (o->depth ? 1 : 0) + (o->normals ? 3 : 0) + (o->albedo ? 3 : 0) + (b ? 4 : 0);
    if (need > (int)(sizeof ch / sizeof ch[0])) {
        free(planes);
        free(label);
        return sp_err_set(err, "internal: masks EXR needs %d channels, room for %d", need,
                          (int)(sizeof ch / sizeof ch[0]));
    }
    int k = 0;
    ch[k++] = (exr_channel){"A", EXR_T_HALF, f->alpha};
    ch[k++] = (exr_channel){"label", EXR_T_UINT, label};
    ch[k++] = (exr_channel){"tmpl.X", EXR_T_FLOAT, tx};
    ch[k++] = (exr_channel){"tmpl.Y", EXR_T_FLOAT, ty};
    ch[k++] = (exr_channel){"tmpl.Z", EXR_T_FLOAT, tz};
    if (o->depth) ch[k++] = (exr_channel){"Z", EXR_T_FLOAT, f->depth};
    if (o->normals) {
        ch[k++] = (exr_channel){"N.X", EXR_T_HALF, nx};
        ch[k++] = (exr_channel){"N.Y", EXR_T_HALF, ny};
        ch[k++] = (exr_channel){"N.Z", EXR_T_HALF, nz};
    }
    if (o->albedo) {
        ch[k++] = (exr_channel){"albedo.R", EXR_T_HALF, ar};
        ch[k++] = (exr_channel){"albedo.G", EXR_T_HALF, ag};
        ch[k++] = (exr_channel){"albedo.B", EXR_T_HALF, ab};
    }
    if (b) {
        ch[k++] = (exr_channel){"behind_hair.label", EXR_T_UINT, blabel};
        ch[k++] = (exr_channel){"behind_hair.tmpl.X", EXR_T_FLOAT, bx};
        ch[k++] = (exr_channel){"behind_hair.tmpl.Y", EXR_T_FLOAT, by};
        ch[k++] = (exr_channel){"behind_hair.tmpl.Z", EXR_T_FLOAT, bz};
    }
    int rc = exr_encode(f->width, f->height, k, ch, bytes, len, err);
    free(planes);
    free(label);
    return rc;
}
