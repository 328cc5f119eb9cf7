/* pipeline: one sample from parameters to rendered frame and projected landmarks; see pipeline.h.
 *
 * Per sample the scene is cleared and refilled: the head is one triangle mesh whose triangles
 * carry a material per part and the model's segmentation label, minus dropped teeth; hair
 * strands are curve sets. Rebuilding a 50k-triangle BVH costs milliseconds, less than keeping
 * per-topology variants alive (missing teeth change the triangle set).
 *
 * The camera is framed from the posed landmarks: it orbits the face centre at the sampled
 * yaw/pitch and looks at it, rolled about its axis, at the distance where the face (forehead
 * point 10 to chin point 152) spans `camera.face_fill` of the image height (or at
 * `camera.distance_m`). */
#include "pipeline.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ap.h"
#include "hr_gen.h"
#include "hr_hm.h"
#include "hr_scalp.h"
#include "img.h"
#include "progress.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_math.h"

#define PL_MAX_ENVS 16
/* Skin map resolution (texels per side of the face tile): at 256x256 images a face spans
 * ~150 pixels, so 512 texels keep ~3 texels per pixel for the pores without costing more
 * than a few percent of the render. */
#define PL_SKIN_RES 512
#define LOD_K 0.5f
#define PL_HAIR_BASIS RT_CURVE_LINEAR


#define BLUR_W 128
#define BLUR_H 64

typedef struct env_slot {
    char path[1024];
    rt_env *env;
    float *blur; /* [3*BLUR_W*BLUR_H] blurred lat-long copy for background.mode = "hdri_blur" */
} env_slot;

struct pl_pipeline {
    const rcp_recipe *r;
    const hm_model *m;
    hm_head *head;
    rt_device *dev;
    rt_scene *scene;
    rt_frame *frame;
    col_display *display;
    env_slot envs[PL_MAX_ENVS];
    int nenvs;
    rt_env *constant_env;
    uint16_t *tri_label16;   /* [ntris] the model's labels, widened once */
    int32_t *tri_mat;        /* [ntris] per-sample material per triangle */
    uint32_t *tris_kept;     /* [3*ntris] triangles after dropping teeth */
    uint16_t *label_kept;
    /* hair: the head view, scalp and face roots are built once per model (on the first
     * evaluated head; the view follows later evaluations of the same head) */
    hr_head_view hview;
    hr_scalp *scalp;
    hr_face *face;
    int hair_ready;
    hr_strands strands, strands_lod;
    /* appearance: the model's UV tiles rasterised once (from the neutral head, so anchors are
     * in template coordinates); maps regenerated per sample into reused buffers */
    hm_head *head0;
    ap_raster *raster;
    ap_maps maps;
    /* mask_behind_hair: the same head without strands, labels only */
    rt_scene *scene_bare;
    rt_frame *frame_bare;
    void (*progress)(void *user, int tiles_done, int tiles_total);
    void *progress_user;
    pl_result res;
};

void pl_set_progress(pl_pipeline *p, void (*fn)(void *user, int tiles_done, int tiles_total),
                     void *user)
{
    p->progress = fn;
    p->progress_user = user;
}

void pl_free(pl_pipeline *p)
{
    if (!p) return;
    for (int i = 0; i < p->nenvs; i++) {
        rt_env_free(p->envs[i].env);
        free(p->envs[i].blur);
    }
    rt_env_free(p->constant_env);
    col_display_free(p->display);
    rt_frame_free(p->frame);
    rt_scene_free(p->scene);
    rt_device_free(p->dev);
    hm_head_free(p->head);
    free(p->tri_label16);
    free(p->tri_mat);
    free(p->tris_kept);
    free(p->label_kept);
    hr_strands_free(&p->strands);
    hr_strands_free(&p->strands_lod);
    ap_maps_free(&p->maps);
    ap_raster_free(p->raster);
    hm_head_free(p->head0);
    hr_face_free(p->face);
    hr_scalp_free(p->scalp);
    if (p->hair_ready) hr_head_view_free(&p->hview);
    rt_frame_free(p->frame_bare);
    rt_scene_free(p->scene_bare);
    free(p);
}

pl_pipeline *pl_new(const rcp_recipe *r, const hm_model *m, int threads, sp_err *err)
{
    pl_pipeline *p = calloc(1, sizeof *p);
    if (!p) { sp_err_set(err, "out of memory"); return NULL; }
    p->r = r;
    p->m = m;
    p->head = hm_head_new(m);
    if (!p->head) { sp_err_set(err, "out of memory (head)"); goto fail; }
    p->dev = rt_device_new(threads, err);
    if (!p->dev) goto fail;
    rt_scene_opts so = {RT_BUILD_MEDIUM, 1, 0};
    p->scene = rt_scene_new(p->dev, &so, err);
    if (!p->scene) goto fail;
    int w = (int)rcp_int(r, "image.width"), h = (int)rcp_int(r, "image.height");
    p->frame = rt_frame_new(w, h, err);
    if (!p->frame) goto fail;
    p->display = col_display_new(rcp_string(r, "image.view"), err);
    if (!p->display) goto fail;
    if (rcp_bool(r, "outputs.mask_behind_hair")) {
        rt_scene_opts bo = {RT_BUILD_FAST, 1, 0};
        p->scene_bare = rt_scene_new(p->dev, &bo, err);
        if (!p->scene_bare) goto fail;
        p->frame_bare = rt_frame_new(w, h, err);
        if (!p->frame_bare) goto fail;
    }
    int nt = p->head->ntris;
    p->tri_label16 = malloc(sizeof *p->tri_label16 * (size_t)nt);
    p->tri_mat = malloc(sizeof *p->tri_mat * (size_t)nt);
    p->tris_kept = malloc(sizeof *p->tris_kept * 3 * (size_t)nt);
    p->label_kept = malloc(sizeof *p->label_kept * (size_t)nt);
    if (!p->tri_label16 || !p->tri_mat || !p->tris_kept || !p->label_kept) {
        sp_err_set(err, "out of memory");
        goto fail;
    }
    for (int i = 0; i < nt; i++) p->tri_label16[i] = p->head->tri_label[i];
    {
        hm_params n0;
        hm_params_neutral(&n0);
        ap_surface surf;
        p->head0 = hm_head_new(m);
        if (!p->head0) { sp_err_set(err, "out of memory (head)"); goto fail; }
        if (hm_eval(m, &n0, p->head0, err)) goto fail;
        ap_surface_from_head(p->head0, &surf);
        if (ap_surface_raster(&surf, PL_SKIN_RES, &p->raster, err)) goto fail;
    }
    return p;
fail:
    pl_free(p);
    return NULL;
}

/* ---- lighting -------------------------------------------------------------------------- */

/* A small, strongly blurred copy of a lat-long map: box-averaged down to BLUR_W x BLUR_H,
 * then repeated 3x3 box filters (wrapping in longitude). A defocused-looking backdrop that
 * keeps the map's colours and brightness. */
static float *blur_env(const float *rgb, int w, int h)
{
    float *a = calloc(3 * BLUR_W * BLUR_H, sizeof *a), *b = malloc(sizeof *b * 3 * BLUR_W * BLUR_H);
    if (!a || !b) { free(a); free(b); return NULL; }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int bx = x * BLUR_W / w, by = y * BLUR_H / h;
            for (int k = 0; k < 3; k++) a[3 * (by * BLUR_W + bx) + k] += rgb[3 * ((size_t)y * (size_t)w + (size_t)x) + k];
        }
    for (int by = 0; by < BLUR_H; by++)
        for (int bx = 0; bx < BLUR_W; bx++) {
            int x0 = bx * w / BLUR_W, x1 = (bx + 1) * w / BLUR_W, y0 = by * h / BLUR_H, y1 = (by + 1) * h / BLUR_H;
            float cnt = (float)((x1 - x0) * (y1 - y0));
            for (int k = 0; k < 3; k++) a[3 * (by * BLUR_W + bx) + k] /= cnt > 0 ? cnt : 1.0f;
        }
    for (int pass = 0; pass < 4; pass++) {
        for (int y = 0; y < BLUR_H; y++)
            for (int x = 0; x < BLUR_W; x++)
                for (int k = 0; k < 3; k++) {
                    float sum = 0;
                    int n = 0;
                    for (int dy = -1; dy <= 1; dy++) {
                        int yy = y + dy;
                        if (yy < 0 || yy >= BLUR_H) continue;
                        for (int dx = -1; dx <= 1; dx++) {
                            int xx = (x + dx + BLUR_W) % BLUR_W;
                            sum += a[3 * (yy * BLUR_W + xx) + k];
                            n++;
                        }
                    }
                    b[3 * (y * BLUR_W + x) + k] = sum / (float)n;
                }
        float *t = a;
        a = b;
        b = t;
    }
    free(b);
    return a;
}

static const env_slot *get_env(pl_pipeline *p, const char *name, sp_err *err)
{
    char path[1024];
    if (rcp_hdri_resolve(p->r, name, path, sizeof path, err)) {
        sp_err_mark_input(err);
        return NULL;
    }
    for (int i = 0; i < p->nenvs; i++)
        if (!strcmp(p->envs[i].path, path)) return &p->envs[i];
    int w, h, c;
    float *data;
    if (img_read_float(path, &w, &h, &c, &data, err)) {
        sp_err_mark_input(err); /* the file the recipe names is missing or corrupt */
        return NULL;
    }
    float *rgb = data;
    if (c != 3) {
        rgb = malloc(sizeof *rgb * 3 * (size_t)w * (size_t)h);
        if (!rgb) { free(data); sp_err_set(err, "%s: out of memory", path); return NULL; }
        for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
            for (int k = 0; k < 3; k++) rgb[3 * i + k] = data[i * (size_t)c + (size_t)(k < c ? k : 0)];
        free(data);
    }
    rt_env *env = rt_env_new_image(rgb, w, h, err);
    float *blur = env ? blur_env(rgb, w, h) : NULL;
    free(rgb);
    if (!env) {
        sp_err_prefix(err, "%s", path);
        sp_err_mark_input(err); /* e.g. negative or non-finite values */
        return NULL;
    }
    if (!blur) {
        rt_env_free(env);
        sp_err_set(err, "%s: out of memory", path);
        return NULL;
    }
    if (p->nenvs == PL_MAX_ENVS) { /* evict the oldest: a run rarely uses this many */
        rt_env_free(p->envs[0].env);
        free(p->envs[0].blur);
        memmove(p->envs, p->envs + 1, sizeof p->envs[0] * (PL_MAX_ENVS - 1));
        p->nenvs--;
    }
    env_slot *sl = &p->envs[p->nenvs++];
    snprintf(sl->path, sizeof sl->path, "%s", path);
    sl->env = env;
    sl->blur = blur;
    return sl;
}

/* Composites the blurred environment behind a frame rendered with a transparent background:
 * each pixel's camera ray looks the blurred map up (rotation and exposure as the renderer
 * applies them; lat-long convention of rt.h). */
static void composite_blur(rt_frame *f, const rt_camera *c, const float *blur, float rot_deg, float ev)
{
    float ca = cosf(-rot_deg * SP_DEG2RAD), sa = sinf(-rot_deg * SP_DEG2RAD), gain = exp2f(ev);
    for (int y = 0; y < f->height; y++)
        for (int x = 0; x < f->width; x++) {
            size_t i = (size_t)y * (size_t)f->width + (size_t)x;
            float a = f->alpha[i];
            if (a >= 1.0f) continue;
            float dc[3] = {((float)x + 0.5f - c->cx) / c->fx, ((float)y + 0.5f - c->cy) / c->fy, 1.0f};
            float d[3];
            for (int k = 0; k < 3; k++) d[k] = c->R[0][k] * dc[0] + c->R[1][k] * dc[1] + c->R[2][k] * dc[2];
            float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            float lx = (ca * d[0] + sa * d[2]) / l, ly = d[1] / l, lz = (-sa * d[0] + ca * d[2]) / l;
            float theta = acosf(ly < -1 ? -1 : ly > 1 ? 1 : ly), phi = atan2f(lx, -lz);
            float s = phi / (2.0f * SP_PI) + 0.5f, t = theta / SP_PI;
            float fx = s * BLUR_W - 0.5f, fy = t * BLUR_H - 0.5f;
            int x0 = (int)floorf(fx), y0 = (int)floorf(fy);
            float wx = fx - (float)x0, wy = fy - (float)y0;
            for (int k = 0; k < 3; k++) {
                float v = 0;
                for (int j = 0; j < 4; j++) {
                    int xx = ((x0 + (j & 1)) % BLUR_W + BLUR_W) % BLUR_W;
                    int yy = y0 + (j >> 1);
                    yy = yy < 0 ? 0 : yy >= BLUR_H ? BLUR_H - 1 : yy;
                    float wgt = ((j & 1) ? wx : 1 - wx) * ((j >> 1) ? wy : 1 - wy);
                    v += wgt * blur[3 * (yy * BLUR_W + xx) + k];
                }
                f->rgb[3 * i + k] += (1.0f - a) * v * gain;
            }
        }
}

/* ---- materials ------------------------------------------------------------------------- */


static float clamp01(double v) { return (float)(v < 0 ? 0 : v > 1 ? 1 : v); }

/* The appearance parameters T(beta_t) of a sample: chromophores drawn inside the sampled
 * Fitzpatrick type's band, then every parameter the recipe names set from the sample. */
static int sample_appearance(const smp_sample *s, ap_params *ap, sp_err *err)
{
    static const char *const types[] = {"I", "II", "III", "IV", "V", "VI"};
    const char *t = smp_choice(s, "appearance.fitzpatrick");
    int fitz = 3;
    for (int i = 0; i < 6; i++)
        if (!strcmp(t, types[i])) fitz = i + 1;
    sp_rng rng = smp_stream(s, "appearance.prior");
    if (ap_params_sample(fitz, &rng, ap, err)) return -1;
    ap->resolution = PL_SKIN_RES;
    ap->age = (float)smp_f(s, "appearance.age");
    ap->freckles = clamp01(smp_f(s, "appearance.freckles"));
    ap->moles = clamp01(smp_f(s, "appearance.moles"));
    ap->redness = clamp01(smp_f(s, "appearance.redness"));
    ap->pores = clamp01(smp_f(s, "appearance.pores"));
    ap->wrinkles = clamp01(smp_f(s, "appearance.wrinkles"));
    if (smp_flag(s, "appearance.makeup")) ap->lip_redness = fmaxf(ap->lip_redness, 0.85f);
    int iris = ap_iris_index(smp_choice(s, "eyes.iris_color"));
    if (iris >= 0) ap->iris = iris;
    ap->sclera_redness = clamp01(smp_f(s, "eyes.sclera_redness"));
    ap->teeth_yellowing = clamp01(smp_f(s, "teeth.discoloration"));
    ap->teeth_staining = clamp01(0.5 * smp_f(s, "teeth.discoloration"));
    ap->teeth_erosion = clamp01(smp_f(s, "teeth.erosion"));
    ap->teeth_cavities = clamp01(smp_f(s, "teeth.cavity_prob"));
    ap->teeth_missing = clamp01(smp_f(s, "teeth.missing_prob"));
    return ap_params_check(ap, err);
}

static rt_texture *tex_of(const ap_image *im, int *bad, sp_err *err)
{
    if (!im->data) return NULL;
    rt_texture *t = rt_texture_new(im->w, im->h, im->channels, im->data, RT_WRAP_REPEAT, 0, err);
    if (!t) *bad = 1;
    return t;
}

/* The head presets as generic render materials (the old SKIN / WET / TEETH). */
static rt_material mat_skin(void)
{
    rt_material k = rt_material_default(RT_MAT_LAYERED);
    k.albedo[0] = 0.70f; k.albedo[1] = 0.48f; k.albedo[2] = 0.38f;
    k.roughness = 0.55f; k.roughness2 = 0.3f; k.lobe_mix = 0.15f;
    k.ior = 1.4f;
    k.grazing_tint[0] = 1.0f; k.grazing_tint[1] = 0.45f; k.grazing_tint[2] = 0.35f;
    k.grazing_strength = 0.6f;
    return k;
}

static rt_material mat_wet(void)
{
    rt_material k = rt_material_default(RT_MAT_LAYERED);
    k.albedo[0] = 0.60f; k.albedo[1] = 0.25f; k.albedo[2] = 0.25f;
    k.roughness = 0.2f; k.ior = 1.37f;
    return k;
}

static rt_material mat_teeth(void)
{
    rt_material k = rt_material_default(RT_MAT_LAYERED);
    k.albedo[0] = 0.85f; k.albedo[1] = 0.82f; k.albedo[2] = 0.72f;
    k.roughness = 0.35f; k.ior = 1.54f;
    k.grazing_tint[0] = 0.75f; k.grazing_tint[1] = 0.80f; k.grazing_tint[2] = 0.95f;
    k.grazing_strength = 0.4f;
    return k;
}

int pl_add_materials(rt_scene *scene, const hm_head *h, const ap_maps *m, int ids[PL_MAT_COUNT],
                     sp_err *err)
{
    (void)h; /* the eyes' shading is in the appearance maps' eye tile */
    rt_material mt[PL_MAT_COUNT];
    rt_texture *tx[16];
    int nt = 0, bad = 0;
    for (int t = 0; t < 2; t++) {
        rt_material *k = &mt[t == 0 ? PL_MAT_FACE : PL_MAT_HEAD];
        *k = mat_skin();
        k->albedo[0] = k->albedo[1] = k->albedo[2] = 1.0f;
        k->roughness = 1.0f; /* the map holds absolute roughness */
        k->albedo_tex = tx[nt++] = tex_of(&m->albedo[t], &bad, err);
        k->normal_tex = tx[nt++] = tex_of(&m->normal[t], &bad, err);
        k->roughness_tex = tx[nt++] = tex_of(&m->roughness[t], &bad, err);
    }
    mt[PL_MAT_SOCKET] = mat_skin();
    for (int c = 0; c < 3; c++) mt[PL_MAT_SOCKET].albedo[c] = 0.35f * m->skin_mean_albedo[c];
    mt[PL_MAT_MOUTH] = mat_wet();
    mt[PL_MAT_MOUTH].albedo[0] = 0.10f;
    mt[PL_MAT_MOUTH].albedo[1] = 0.012f;
    mt[PL_MAT_MOUTH].albedo[2] = 0.014f;
    mt[PL_MAT_GUMS] = mat_wet();
    mt[PL_MAT_GUMS].albedo[0] = mt[PL_MAT_GUMS].albedo[1] = mt[PL_MAT_GUMS].albedo[2] = 1.0f;
    mt[PL_MAT_GUMS].roughness = 1.0f;
    mt[PL_MAT_GUMS].albedo_tex = tx[nt++] = tex_of(&m->albedo[AP_TILE_MOUTH], &bad, err);
    mt[PL_MAT_GUMS].roughness_tex = tx[nt++] = tex_of(&m->roughness[AP_TILE_MOUTH], &bad, err);
    mt[PL_MAT_TEETH] = mat_teeth();
    mt[PL_MAT_TEETH].albedo[0] = mt[PL_MAT_TEETH].albedo[1] = mt[PL_MAT_TEETH].albedo[2] = 1.0f;
    mt[PL_MAT_TEETH].roughness = 1.0f;
    mt[PL_MAT_TEETH].albedo_tex = tx[nt++] = tex_of(&m->albedo[AP_TILE_TEETH], &bad, err);
    mt[PL_MAT_TEETH].roughness_tex = tx[nt++] = tex_of(&m->roughness[AP_TILE_TEETH], &bad, err);
    memcpy(mt[PL_MAT_TEETH].grazing_tint, m->teeth[8].edge_tint, sizeof mt[PL_MAT_TEETH].grazing_tint);
    mt[PL_MAT_TEETH].grazing_strength = m->teeth[8].translucency;
    mt[PL_MAT_CORNEA] = rt_material_default(RT_MAT_DIELECTRIC);
    mt[PL_MAT_CORNEA].flags |= RT_MATF_AOV_TRANSPARENT;
    mt[PL_MAT_TEAR] = rt_material_default(RT_MAT_DIELECTRIC);
    mt[PL_MAT_TEAR].flags |= RT_MATF_AOV_TRANSPARENT | RT_MATF_THIN;
    rt_texture *eye = tx[nt++] = tex_of(&m->albedo[AP_TILE_EYE], &bad, err);
    for (int e = 0; e < 2; e++) {
        rt_material *em = &mt[e == HM_EYE_RIGHT ? PL_MAT_EYE_R : PL_MAT_EYE_L];
        /* the inner eyeball: Lambert under the cornea, albedo 0.8 x the eye tile (iris, pupil,
         * sclera painted by the appearance maps) */
        *em = rt_material_default(RT_MAT_DIFFUSE);
        em->albedo_tex = eye;
    }
    int rc = bad ? -1 : 0;
    for (int i = 0; i < PL_MAT_COUNT && rc == 0; i++) {
        ids[i] = rt_scene_add_material(scene, &mt[i], err);
        if (ids[i] < 0) rc = -1;
    }
    for (int i = 0; i < nt; i++) rt_texture_free(tx[i]);
    return rc;
}

int pl_part_material(int part, const int ids[PL_MAT_COUNT])
{
    if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH) return ids[PL_MAT_TEETH];
    switch (part) {
    case HM_PART_FACE: return ids[PL_MAT_FACE];
    case HM_PART_HEAD_NECK: return ids[PL_MAT_HEAD];
    case HM_PART_EYE_SOCKET_LEFT: case HM_PART_EYE_SOCKET_RIGHT: return ids[PL_MAT_SOCKET];
    case HM_PART_MOUTH_SOCKET: return ids[PL_MAT_MOUTH];
    case HM_PART_GUMS_TONGUE: return ids[PL_MAT_GUMS];
    case HM_PART_CORNEA_LEFT: case HM_PART_CORNEA_RIGHT: return ids[PL_MAT_CORNEA];
    case HM_PART_EYEBALL_RIGHT: return ids[PL_MAT_EYE_R];
    case HM_PART_EYEBALL_LEFT: return ids[PL_MAT_EYE_L];
    case HM_PART_LACRIMAL_LEFT: case HM_PART_LACRIMAL_RIGHT: return ids[PL_MAT_TEAR];
    default: return -1; /* not rendered (ICT's eyelash strips: lashes are strands) */
    }
}

/* ---- camera ---------------------------------------------------------------------------- */

static void frame_camera(pl_pipeline *p, const smp_sample *s, rt_camera *cam, float cam_pos[3])
{
    const hm_head *h = p->head;
    const rcp_recipe *r = p->r;
    int w = (int)rcp_int(r, "image.width"), hh = (int)rcp_int(r, "image.height");
    sp_v3 c = {0, 0, 0};
    for (int i = 0; i < 468; i++)
        c = sp_v3_add(c, sp_v3_make(h->lm3d[3 * i], h->lm3d[3 * i + 1], h->lm3d[3 * i + 2]));
    c = sp_v3_scale(c, 1.0f / 468.0f);
    sp_v3 top = sp_v3_make(h->lm3d[3 * 10], h->lm3d[3 * 10 + 1], h->lm3d[3 * 10 + 2]);
    sp_v3 chin = sp_v3_make(h->lm3d[3 * 152], h->lm3d[3 * 152 + 1], h->lm3d[3 * 152 + 2]);
    float face_h = sp_v3_len(sp_v3_sub(top, chin));

    float fov = (float)smp_f(s, "camera.fov_deg") * SP_DEG2RAD;
    float fy = 0.5f * (float)hh / tanf(0.5f * fov);
    float d;
    if (!strcmp(rcp_string(r, "camera.framing"), "face_fill"))
        d = face_h * fy / ((float)smp_f(s, "camera.face_fill") * (float)hh);
    else
        d = (float)smp_f(s, "camera.distance_m");

    float yaw = (float)smp_f(s, "camera.yaw_deg") * SP_DEG2RAD;
    float pitch = (float)smp_f(s, "camera.pitch_deg") * SP_DEG2RAD;
    float roll = (float)smp_f(s, "camera.roll_deg") * SP_DEG2RAD;
    sp_v3 dir = sp_v3_make(sinf(yaw) * cosf(pitch), sinf(pitch), cosf(yaw) * cosf(pitch));
    sp_v3 pos = sp_v3_add(c, sp_v3_scale(dir, d));
    sp_v3 zc = sp_v3_scale(dir, -1.0f);
    sp_v3 xc = sp_v3_norm(sp_v3_cross(zc, sp_v3_make(0, 1, 0)));
    sp_v3 yc = sp_v3_cross(zc, xc);
    /* roll: rotate the image axes about the optical axis */
    sp_v3 xr = sp_v3_add(sp_v3_scale(xc, cosf(roll)), sp_v3_scale(yc, sinf(roll)));
    sp_v3 yr = sp_v3_sub(sp_v3_scale(yc, cosf(roll)), sp_v3_scale(xc, sinf(roll)));

    sp_rng jr = smp_stream(s, "camera.principal_point");
    float jit = (float)smp_f(s, "camera.principal_jitter_px");
    float jx = jit * (2.0f * sp_rng_f01(&jr) - 1.0f), jy = jit * (2.0f * sp_rng_f01(&jr) - 1.0f);

    cam->width = w;
    cam->height = hh;
    cam->fx = cam->fy = fy;
    cam->cx = 0.5f * (float)w + jx;
    cam->cy = 0.5f * (float)hh + jy;
    sp_v3 rows[3] = {xr, yr, zc};
    for (int i = 0; i < 3; i++) {
        cam->R[i][0] = rows[i].x;
        cam->R[i][1] = rows[i].y;
        cam->R[i][2] = rows[i].z;
        cam->t[i] = -sp_v3_dot(rows[i], pos);
    }
    cam_pos[0] = pos.x;
    cam_pos[1] = pos.y;
    cam_pos[2] = pos.z;
}

/* ---- hair ---------------------------------------------------------------------------- */

/* Chiang concentrations from the recipe's 0..1 pigment scales: eumelanin 0.2 is blonde
 * (~0.3), 0.5 brown (~2), 0.9 near black (~6.5); pheomelanin 1 is strongly red (~3). */
static float eumelanin_conc(double x) { return (float)(8.0 * x * x); }
static float pheomelanin_conc(double x) { return (float)(3.0 * x); }

static int sample_hair(pl_pipeline *p, const smp_sample *s, float face_px, sp_err *err)
{
    if (!p->hair_ready) {
        if (hr_head_view_make(p->m, p->head, &p->hview, err)) return -1;
        p->hair_ready = 1;
        if (hr_scalp_build(&p->hview.mesh, &p->scalp, err) ||
            hr_face_build(&p->hview.mesh, &p->hview.marks, &p->face, err))
            return -1;
    }
    int style = hr_style_find(smp_choice(s, "hair.style"));
    const char *fname = smp_choice(s, "hair.facial_hair");
    int facial = hr_facial_find(!strcmp(fname, "full_beard") ? "beard" : fname);
    if (style < 0 || facial < 0)
        return sp_err_set(err, "hair: style '%s' or facial hair '%s' unknown to the hair generator",
                          smp_choice(s, "hair.style"), fname);
    hr_params hp;
    hr_params_default(&hp, style);
    hp.facial = facial;
    hp.seed = sp_hash2(s->seed, sp_hash_str("hair"));
    sp_rng code = smp_stream(s, "hair.code");
    for (int k = 0; k < HR_CODE_DIM; k++) hp.code[k] = (float)sp_rng_normal(&code);
    hp.length *= (float)smp_f(s, "hair.length_scale");
    hp.density = clamp01(hp.density * smp_f(s, "hair.density"));
    hp.curl += (float)(0.008 * smp_f(s, "hair.curl"));
    if (smp_f(s, "hair.curl") > 0 && hp.curl_turns_per_m < 30) hp.curl_turns_per_m = 30;
    /* frizz and clumping: the recipe's defaults (0.1, 0.3) mean "as the style was designed" */
    hp.frizz = clamp01(hp.frizz + smp_f(s, "hair.frizz") - 0.1);
    hp.clumping = clamp01(hp.clumping + smp_f(s, "hair.clumping") - 0.3);
    hp.volume *= (float)smp_f(s, "hair.volume");
    hp.gravity *= (float)smp_f(s, "hair.gravity");
    hp.eumelanin = eumelanin_conc(smp_f(s, "hair.eumelanin"));
    hp.pheomelanin = pheomelanin_conc(smp_f(s, "hair.pheomelanin"));
    hp.grey = (float)smp_f(s, "hair.grey");
    hp.brow_density = clamp01(smp_f(s, "hair.eyebrow_density") * 0.5);
    hr_strands_free(&p->strands);
    if (hr_generate(&hp, p->scalp, p->face, &p->hview.mesh, &p->strands, err)) return -1;
    /* The styles grow ~20-30k scalp strands; a real head has ~100k. Widen them (at most 4x)
     * to the coverage of a full head, as `sphear-gen hair render` does. */
    long nh = 0;
    for (int i = 0; i < p->strands.nstrands; i++) nh += p->strands.label[i] == SP_LABEL_HAIR;
    float widen = nh > 0 && nh < 100000 ? fminf(4.f, 100000.f / (float)nh) : 1.f;
    for (int i = 0; i < p->strands.nstrands; i++)
        if (p->strands.label[i] == SP_LABEL_HAIR)
            for (int q = 0; q < p->strands.count[i]; q++) p->strands.radius[p->strands.first[i] + q] *= widen;
    /* Level of detail: strands in proportion to the head's area on screen (a 140-pixel face
     * keeps ~10k scalp strands), each widened so coverage is kept. */
    long budget = (long)(LOD_K * face_px * face_px);
    if (budget < 2000) budget = 2000;
    hr_strands_free(&p->strands_lod);
    return hr_strands_lod(&p->strands, budget, hp.seed, &p->strands_lod, err);
}

int pl_add_strands(rt_scene *scene, const hr_strands *hs, int flat, enum rt_curve_basis basis,
                   sp_err *err)
{
    if (hs->nstrands == 0) return 0;
    enum { MAXBIN = 64 };
    int bin_key[MAXBIN], bin_mat[MAXBIN], nb = 0;
    int32_t *smat = malloc(sizeof(int32_t) * (size_t)hs->nstrands);
    int32_t *spts = malloc(sizeof(int32_t) * (size_t)hs->nstrands);
    uint16_t *slab = malloc(sizeof(uint16_t) * (size_t)hs->nstrands);
    float *pts = malloc(sizeof(float) * 4 * (size_t)hs->npoints);
    int rc = 0;
    if (!smat || !spts || !slab || !pts) rc = sp_err_set(err, "hair: out of memory");
    for (int i = 0; i < hs->nstrands && !rc; i++) {
        float eu = hs->melanin[2 * i], ph = hs->melanin[2 * i + 1];
        int ke = (int)floorf(logf(eu + 0.02f) * 6.f + 0.5f), kp = (int)floorf(ph * 6.f + 0.5f);
        int key = (ke + 64) * 64 + kp, b;
        for (b = 0; b < nb && bin_key[b] != key; b++) {}
        if (b == nb) {
            if (nb == MAXBIN) {
                b = nb - 1;
            } else {
                rt_material m = rt_material_default(RT_MAT_HAIR);
                m.eumelanin = fmaxf(0.f, expf((float)ke / 6.f) - 0.02f);
                m.pheomelanin = (float)kp / 6.f;
                bin_mat[nb] = rt_scene_add_material(scene, &m, err);
                if (bin_mat[nb] < 0) { rc = -1; break; }
                bin_key[nb++] = key;
            }
        }
        smat[i] = bin_mat[b];
        spts[i] = hs->count[i];
        slab[i] = hs->label[i];
    }
    if (!rc) {
        for (long q = 0; q < hs->npoints; q++) {
            memcpy(pts + 4 * q, hs->xyz + 3 * q, sizeof(float) * 3);
            pts[4 * q + 3] = hs->radius[q];
        }
        rt_curves_desc cd = {0};
        cd.num_strands = hs->nstrands;
        cd.strand_points = spts;
        cd.points = pts;
        cd.strand_material = smat;
        cd.strand_label = slab;
        cd.shape = flat ? RT_CURVE_FLAT : RT_CURVE_ROUND;
        cd.basis = basis;
        if (rt_scene_add_curves(scene, &cd, err) < 0) rc = -1;
    }
    free(smat);
    free(spts);
    free(slab);
    free(pts);
    return rc;
}

/* ---- the sample ------------------------------------------------------------------------ */

static int is_hair_label(int l)
{
    return l == SP_LABEL_HAIR || l == SP_LABEL_EYEBROW_HAIR_LEFT || l == SP_LABEL_EYEBROW_HAIR_RIGHT ||
           l == SP_LABEL_EYELASHES || l == SP_LABEL_FACIAL_HAIR;
}

int pl_run(pl_pipeline *p, const smp_sample *s, const pl_result **out, sp_err *err)
{
    pl_result *res = &p->res;
    memset(res, 0, sizeof *res);
    res->sample = s;
    res->head = p->head;
    res->frame = p->frame;
    res->hdri_path = "";

    double t0 = progress_now();
    if (hm_eval(p->m, &s->head, p->head, err)) return -1;
    const hm_head *h = p->head;
    res->seconds_eval = progress_now() - t0;

    ap_params ap;
    if (sample_appearance(s, &ap, err)) return -1;
    t0 = progress_now();
    if (ap_generate(&ap, sp_hash2(s->seed, sp_hash_str("appearance.maps")), p->raster,
                    rt_device_threads(p->dev), &p->maps, err))
        return -1;
    res->seconds_appearance = progress_now() - t0;
    /* teeth: dropped by the appearance model's per-tooth probabilities */
    uint8_t missing[AP_N_TEETH];
    ap_teeth_missing(ap.teeth_missing, sp_hash2(s->seed, sp_hash_str("teeth.missing")), missing);
    for (int k = 0; k < HM_N_TEETH; k++) res->missing_teeth[k] = missing[k];

    frame_camera(p, s, &res->cam, res->cam_pos);

    rt_scene_clear(p->scene);
    int ids[PL_MAT_COUNT];
    if (pl_add_materials(p->scene, h, &p->maps, ids, err)) return -1;
    int nk = 0;
    for (int t = 0; t < h->ntris; t++) {
        int part = h->tri_part[t];
        if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH &&
            res->missing_teeth[part - HM_PART_TOOTH0])
            continue;
        int mat = pl_part_material(part, ids);
        if (mat < 0) continue;
        memcpy(p->tris_kept + 3 * nk, h->tris + 3 * t, 3 * sizeof(uint32_t));
        p->tri_mat[nk] = mat;
        p->label_kept[nk] = p->tri_label16[t];
        nk++;
    }
    rt_mesh_desc md = {0};
    md.num_vertices = h->nverts;
    md.num_triangles = nk;
    md.positions = h->pos;
    md.normals = h->nrm;
    md.uvs = h->uv;
    md.attrib = h->tmpl;
    md.triangles = p->tris_kept;
    md.tri_material = p->tri_mat;
    md.tri_label = p->label_kept;
    if (rt_scene_add_mesh(p->scene, &md, err) < 0) return -1;
    {
        /* the face's height on screen, for the hair level of detail */
        float u0, v0, u1, v1, z;
        rt_camera_project(&res->cam, h->lm3d + 3 * 10, &u0, &v0, &z);
        rt_camera_project(&res->cam, h->lm3d + 3 * 152, &u1, &v1, &z);
        float face_px = hypotf(u1 - u0, v1 - v0);
        if (sample_hair(p, s, face_px, err) || pl_add_strands(p->scene, &p->strands_lod, 1, PL_HAIR_BASIS, err)) return -1;
        res->nstrands = p->strands_lod.nstrands;
    }
    if (rt_scene_commit(p->scene, err)) return -1;
    if (p->scene_bare) {
        rt_scene_clear(p->scene_bare);
        rt_material bm = rt_material_default(RT_MAT_DIFFUSE);
        int bid = rt_scene_add_material(p->scene_bare, &bm, err);
        for (int t = 0; t < nk && bid >= 0; t++) p->tri_mat[t] = bid;
        if (bid < 0 || rt_scene_add_mesh(p->scene_bare, &md, err) < 0 || rt_scene_commit(p->scene_bare, err))
            return -1;
    }

    /* lighting */
    const char *hdri = smp_choice(s, "lighting.hdri");
    const env_slot *es = get_env(p, hdri, err);
    if (!es) return -1;
    res->hdri_path = es->path;
    rt_settings st = rt_settings_default();
    st.spp = (int)rcp_int(p->r, "image.spp");
    st.max_depth = (int)rcp_int(p->r, "image.max_depth");
    st.seed = s->seed;
    st.env_rotation_deg = (float)smp_f(s, "lighting.rotation_deg");
    st.env_exposure_ev = (float)smp_f(s, "lighting.exposure_ev");
    st.clamp_indirect = 8.0f;
    st.progress = p->progress;
    st.progress_user = p->progress_user;
    const char *bg = rcp_string(p->r, "background.mode");
    if (!strcmp(bg, "color")) {
        double c[3];
        rcp_floats(p->r, "background.color", c, 3);
        st.background = RT_BG_COLOR;
        for (int k = 0; k < 3; k++) st.bg_color[k] = (float)c[k]; /* linear, as documented */
    } else if (!strcmp(bg, "hdri_blur")) {
        st.background = RT_BG_TRANSPARENT;
    } else {
        st.background = RT_BG_ENV;
    }
    if (smp_flag(s, "lighting.key_light")) {
        sp_rng kr = smp_stream(s, "lighting.key_dir");
        float az = (sp_rng_f01(&kr) * 2.0f - 1.0f) * 1.2f, el = 0.2f + 0.8f * sp_rng_f01(&kr);
        /* towards the light, around the camera's side of the head */
        sp_v3 cz = sp_v3_make(-res->cam.R[2][0], -res->cam.R[2][1], -res->cam.R[2][2]);
        sp_v3 up = sp_v3_make(0, 1, 0), side = sp_v3_norm(sp_v3_cross(up, cz));
        sp_v3 dir = sp_v3_add(sp_v3_add(sp_v3_scale(cz, cosf(az) * cosf(el)),
                                        sp_v3_scale(side, sinf(az) * cosf(el))),
                              sp_v3_scale(up, sinf(el)));
        float e = (float)smp_f(s, "lighting.key_intensity") * 3.0f;
        st.key_dir[0] = dir.x;
        st.key_dir[1] = dir.y;
        st.key_dir[2] = dir.z;
        st.key_irradiance[0] = st.key_irradiance[1] = st.key_irradiance[2] = e;
    }

    t0 = progress_now();
    if (rt_render(p->scene, &res->cam, es->env, &st, p->frame, err)) return -1;
    if (st.background == RT_BG_TRANSPARENT)
        composite_blur(p->frame, &res->cam, es->blur, st.env_rotation_deg, st.env_exposure_ev);
    if (p->scene_bare) {
        /* labels and template coordinates of the head surface behind the hair: the exact
         * planes come from the pixel-centre ray, so one sample and one bounce suffice */
        rt_settings bs = st;
        bs.spp = 1;
        bs.max_depth = 1;
        bs.progress = NULL;
        bs.key_irradiance[0] = bs.key_irradiance[1] = bs.key_irradiance[2] = 0;
        if (rt_render(p->scene_bare, &res->cam, es->env, &bs, p->frame_bare, err)) return -1;
        res->frame_bare = p->frame_bare;
    }
    res->seconds_render = progress_now() - t0;

    /* landmarks: projection and visibility */
    float bx0 = 1e30f, by0 = 1e30f, bx1 = -1e30f, by1 = -1e30f;
    for (int i = 0; i < HM_N_LANDMARKS; i++) {
        const float *pw = h->lm3d + 3 * i;
        float *pc = res->lm3d_cam + 3 * i;
        for (int r = 0; r < 3; r++)
            pc[r] = res->cam.R[r][0] * pw[0] + res->cam.R[r][1] * pw[1] + res->cam.R[r][2] * pw[2] +
                    res->cam.t[r];
        float u = 0, v = 0, z = 0;
        rt_camera_project(&res->cam, pw, &u, &v, &z);
        res->lm2d[2 * i] = u;
        res->lm2d[2 * i + 1] = v;
        uint16_t occ = 0;
        enum rt_vis vis = rt_visibility(p->scene, &res->cam, pw, 1e-3f, &occ);
        res->vis[i] = vis == RT_VISIBLE ? PL_VIS_VISIBLE
                      : vis == RT_OUTSIDE_FRAME ? PL_VIS_OUTSIDE
                      : is_hair_label(occ) ? PL_VIS_HAIR : PL_VIS_SELF;
        if (i < 468) {
            if (u < bx0) bx0 = u;
            if (u > bx1) bx1 = u;
            if (v < by0) by0 = v;
            if (v > by1) by1 = v;
        }
    }
    res->face_box[0] = bx0;
    res->face_box[1] = by0;
    res->face_box[2] = bx1;
    res->face_box[3] = by1;
    *out = res;
    return 0;
}

void pl_display(const pl_pipeline *p, const rt_frame *f, int with_alpha, uint8_t *out)
{
    col_display_apply(p->display, f->rgb, with_alpha ? f->alpha : NULL, f->width * f->height, out);
}
