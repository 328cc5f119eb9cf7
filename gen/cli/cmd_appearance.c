/* cmd_appearance: `sphear-gen appearance sheet|maps` - look at what model/ap makes.
 *
 *   sheet -o sheet.png   a contact sheet of generated face albedo maps: one row per
 *                        Fitzpatrick type (I..VI), columns ages 20/40/60/80 (with freckles on
 *                        I-II, stubble on the 60-year-olds, moles), then an iris and a teeth
 *                        tile; below, the seven iris colours and six teeth conditions
 *                        (healthy, yellowed, stained, eroded, cavities, missing teeth).
 *   maps -o DIR          every map of one sample as EXR (linear) and PNG (sRGB preview).
 *
 * The surface is the real head model when one loads (--model, $SPHEAR_MODEL, or the data
 * root's assets/sphear-head.safetensors: sp_model_path), else ap_surface_synthetic (the same
 * tile layout on a parametric face), and the command says which it used. With the model the
 * sheet renders the head with each sample's maps (the scene gen/scene builds for the dataset,
 * lit by --hdri, default Blender's studio world normalised to a mean luminance of 1, or a grey
 * environment where that is not installed); with the synthetic surface or --maps-only it shows
 * the maps themselves in UV layout. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ap.h"
#include "cmd.h"
#include "hm.h"
#include "img.h"
#include "rt.h"
#include "sc_camera.h"
#include "sc_env.h"
#include "sc_hair.h"
#include "sc_head.h"
#include "sc_surface.h"
#include "sp_file.h"
#include "sp_paths.h"

static double progress_now_ap(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct ap_src {
    hm_model *model;
    hm_head *head;
    void *synth;
    ap_surface surf;
    int real;
} ap_src;

static int ap_src_open(ap_src *s, const char *model_path, sp_err *err)
{
    memset(s, 0, sizeof *s);
    char path[4096];
    const char *source = NULL;
    sp_err e1 = {{0}, SP_ERR_RUNTIME};
    int found = sp_model_path(model_path, path, sizeof path, &source, &e1) == 0 && sp_path_exists(path);
    if (found) {
        sp_err e2 = {{0}, SP_ERR_RUNTIME};
        if (hm_model_load(path, &s->model, &e2) == 0) {
            s->head = hm_head_new(s->model);
            hm_params hp;
            hm_params_neutral(&hp);
            if (s->head && hm_eval(s->model, &hp, s->head, &e2) == 0) {
                sc_ap_surface(s->head, &s->surf);
                s->real = 1;
                fprintf(stderr, "appearance: surface from model %s\n", path);
                return 0;
            }
        }
        /* a model file that is there but does not load is an error, never a silent fallback */
        if (s->head) hm_head_free(s->head);
        if (s->model) hm_model_free(s->model);
        s->head = NULL;
        s->model = NULL;
        if (err) *err = e2;
        sp_err_prefix(err, "model %s (%s)", path, source ? source : "default");
        return sp_err_mark_input(err);
    } else if (model_path && *model_path) {
        return sp_err_input(err, "%s: no such model file", model_path);
    } else {
        fprintf(stderr, "appearance: no model file (%s); using the synthetic surface\n", e1.msg[0] ? e1.msg : path);
    }
    return ap_surface_synthetic(&s->surf, &s->synth, err);
}

static void ap_src_close(ap_src *s)
{
    if (s->head) hm_head_free(s->head);
    if (s->model) hm_model_free(s->model);
    ap_surface_synthetic_free(s->synth);
}

/* Box-filtered, v-flipped (so the image shows v up) copy of an ap_image into an RGB canvas. */
static void blit(float *canvas, int cw, int ch, int x0, int y0, int size, const ap_image *im)
{
    for (int j = 0; j < size; j++)
        for (int i = 0; i < size; i++) {
            int sx0 = i * im->w / size, sx1 = (i + 1) * im->w / size;
            int sy0 = (size - 1 - j) * im->h / size, sy1 = (size - j) * im->h / size;
            if (sx1 <= sx0) sx1 = sx0 + 1;
            if (sy1 <= sy0) sy1 = sy0 + 1;
            double acc[3] = {0, 0, 0};
            int n = 0;
            for (int y = sy0; y < sy1; y++)
                for (int x = sx0; x < sx1; x++, n++)
                    for (int c = 0; c < 3; c++)
                        acc[c] += im->data[((size_t)y * (size_t)im->w + (size_t)x) * (size_t)im->channels + (size_t)(im->channels >= 3 ? c : 0)];
            int X = x0 + i, Y = y0 + j;
            if (X < 0 || Y < 0 || X >= cw || Y >= ch) continue;
            for (int c = 0; c < 3; c++) canvas[3 * ((size_t)Y * (size_t)cw + (size_t)X) + (size_t)c] = (float)(acc[c] / n);
        }
}

static int write_srgb_png(const char *path, int w, int h, const float *rgb, sp_err *err)
{
    col_display *d = col_display_new("srgb", err);
    if (!d) return -1;
    uint8_t *px = malloc((size_t)w * (size_t)h * 3);
    if (!px) { col_display_free(d); return sp_err_set(err, "out of memory"); }
    col_display_apply(d, rgb, NULL, w * h, px);
    int rc = img_write_u8(path, w, h, 3, px, 0, err);
    free(px);
    col_display_free(d);
    return rc;
}

static int gen_one(const ap_params *p, uint64_t seed, const ap_raster *r, ap_maps *m, sp_err *err)
{
    memset(m, 0, sizeof *m);
    if (ap_generate(p, seed, r, 2, m, err)) { ap_maps_free(m); return -1; }
    return 0;
}

/* ---- rendering the maps on the head ----------------------------------------------------- */

typedef struct ap_view {
    float target[3]; /* looked-at point (world) */
    float dist;      /* metres */
    float fov_deg;
} ap_view;

/* Renders the head (already evaluated) with the maps, from the front, into a size x size
 * linear RGB image: the scene is what the dataset builds for the same head and maps
 * (gen/scene), in a scene of its own per cell. */
static int render_head(rt_device *dev, const hm_head *h, const ap_maps *m, const rt_env *env, const ap_view *v,
                       int size, int spp, float *rgb_out, sp_err *err)
{
    rt_scene *sc = rt_scene_new(dev, NULL, err);
    if (!sc) return -1;
    int rc = -1;
    rt_frame *fr = rt_frame_new(size, size, err);
    if (!fr) goto done;
    uint8_t missing[HM_N_TEETH];
    sc_teeth_missing_of_maps(m, missing);
    sc_head_desc hd = {h, m, missing, NULL, 0, SC_HAIR_BASIS};
    if (sc_add_head(sc, &hd, err) || rt_scene_commit(sc, err)) goto done;
    rt_camera cam;
    sc_orbit front = {{v->target[0], v->target[1], v->target[2]}, 0.f, 0.f, 0.f, v->dist, v->fov_deg, {0.f, 0.f}};
    sc_camera_orbit(&cam, size, size, &front, NULL);
    rt_settings st = rt_settings_default();
    st.spp = spp;
    st.seed = 1;
    st.background = RT_BG_COLOR;
    st.bg_color[0] = st.bg_color[1] = st.bg_color[2] = 0.05f;
    st.clamp_indirect = 8.0f;
    if (rt_render(sc, &cam, env, &st, fr, err)) goto done;
    memcpy(rgb_out, fr->rgb, sizeof(float) * 3 * (size_t)size * (size_t)size);
    rc = 0;
done:
    rt_frame_free(fr);
    rt_scene_free(sc);
    return rc;
}

/* The sheet's light: the named HDRI (default Blender's studio world) normalised to a mean
 * luminance of 1 so albedo reads true; a uniform grey when the default is not installed. A
 * named HDRI that is missing or invalid is an error. */
static sc_env *load_env(const char *hdri, sp_err *err)
{
    char path[4096];
    if (sc_hdri_path(hdri ? hdri : "studio", NULL, 0, path, sizeof path, err) || !sp_path_exists(path)) {
        if (hdri) {
            if (err->msg[0] == 0) sp_err_input(err, "HDRI %s not found", path);
            return NULL;
        }
        return sc_env_constant(0.8f, 0.8f, 0.8f, err);
    }
    return sc_env_load(path, SC_ENV_NORMALISE, err);
}

static void blit_rgb(float *canvas, int cw, int x0, int y0, int size, const float *rgb)
{
    for (int j = 0; j < size; j++)
        memcpy(&canvas[3 * ((size_t)(y0 + j) * (size_t)cw + (size_t)x0)], &rgb[3 * (size_t)j * (size_t)size],
               sizeof(float) * 3 * (size_t)size);
}

/* The rendered contact sheet: needs the real model. */
static int cmd_render_sheet(const char *out, int res, uint64_t seed, ap_src *src, int spp, const char *hdri)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    const int S = 192, W = S * 7, H = S * 8;
    ap_raster *r = NULL;
    rt_device *dev = NULL;
    sc_env *env = NULL;
    ap_maps m;
    memset(&m, 0, sizeof m); /* before the first goto done: it is freed there */
    float *canvas = calloc((size_t)W * (size_t)H * 3, sizeof(float)), *cell = malloc(sizeof(float) * 3 * (size_t)S * (size_t)S);
    int rc = CMD_EXIT_FAIL;
    double t_gen = 0, t_ren = 0;
    int ngen = 0;
    if (!canvas || !cell) goto done;
    for (size_t k = 0; k < (size_t)W * (size_t)H * 3; k++) canvas[k] = 0.05f;
    if (ap_surface_raster(&src->surf, res, &r, &err)) goto done;
    if (!(dev = rt_device_new(0, &err))) goto done;
    if (!(env = load_env(hdri, &err))) {
        rc = err.kind == SP_ERR_INPUT ? CMD_EXIT_INPUT : CMD_EXIT_FAIL;
        goto done;
    }
    hm_params hp;
    hm_params_neutral(&hp);
    hm_head *h = src->head;
    float ec[3], face[3];
    for (int c = 0; c < 3; c++) ec[c] = 0.5f * (h->eye_centre[0][c] + h->eye_centre[1][c]);
    ap_view vface = {{ec[0], ec[1] - 0.03f, ec[2]}, 0.62f, 20.0f};
    ap_view veye = {{h->eye_centre[HM_EYE_RIGHT][0], h->eye_centre[HM_EYE_RIGHT][1], h->eye_centre[HM_EYE_RIGHT][2]}, 0.25f, 9.0f};
    memcpy(face, vface.target, sizeof face);
    static const float ages[4] = {20, 40, 60, 80};
    for (int type = 1; type <= 6; type++)
        for (int a = 0; a < 5; a++) {
            ap_params p;
            p.resolution = res;
            sp_rng rng = sp_rng_make(seed, (uint64_t)(type * 16 + (a < 4 ? a : 0)));
            if (ap_params_sample(type, &rng, &p, &err)) goto done;
            p.age = ages[a < 4 ? a : 0];
            p.freckles = type <= 2 && a < 2 ? 0.8f : 0.0f;
            p.stubble = a == 2 ? 0.8f : 0.0f;
            double t0 = progress_now_ap();
            if (ap_generate(&p, seed + (uint64_t)(type * 16 + a), r, 2, &m, &err)) goto done;
            t_gen += progress_now_ap() - t0;
            ngen++;
            t0 = progress_now_ap();
            if (render_head(dev, h, &m, sc_env_rt(env), a < 4 ? &vface : &veye, S, spp, cell, &err)) goto done;
            t_ren += progress_now_ap() - t0;
            blit_rgb(canvas, W, a * S, (type - 1) * S, S, cell);
            if (a == 4) {
                blit(canvas, W, H, 5 * S, (type - 1) * S, S, &m.albedo[AP_TILE_FACE]);
                blit(canvas, W, H, 6 * S, (type - 1) * S, S, &m.albedo[AP_TILE_EYE]);
            }
        }
    /* iris colours: close-ups of the right eye */
    for (int c = 0; c < AP_IRIS_COUNT; c++) {
        ap_params p;
        ap_params_default(&p);
        p.resolution = res;
        p.iris = c;
        if (ap_generate(&p, seed + 200u + (uint64_t)c, r, 2, &m, &err)) goto done;
        if (render_head(dev, h, &m, sc_env_rt(env), &veye, S, spp, cell, &err)) goto done;
        blit_rgb(canvas, W, c * S, 6 * S, S, cell);
    }
    /* teeth conditions: open mouth */
    {
        float wts[HM_N_EXPRESSION];
        hm_params hq = hp;
        if (hm_expression_preset("laugh", 1.0f, wts, &err) == 0) memcpy(hq.expression, wts, sizeof wts);
        hm_head *hh = hm_head_new(src->model);
        if (!hh || hm_eval(src->model, &hq, hh, &err)) { if (hh) hm_head_free(hh); goto done; }
        float mouth[3] = {0, 0, 0};
        for (int t = 0; t < HM_N_TEETH; t++) {
            const float *q = &hh->pos[3 * hh->tris[3 * hh->tooth_first[t]]];
            for (int c = 0; c < 3; c++) mouth[c] += q[c] / HM_N_TEETH;
        }
        ap_view vm = {{mouth[0], mouth[1], mouth[2]}, 0.30f, 14.0f};
        for (int t = 0; t < 6; t++) {
            ap_params p;
            ap_params_default(&p);
            p.resolution = res;
            if (t == 1) { p.teeth_yellowing = 0.9f; p.teeth_shade = 0.7f; }
            if (t == 2) p.teeth_staining = 0.9f;
            if (t == 3) p.teeth_erosion = 1.0f;
            if (t == 4) p.teeth_cavities = 0.6f;
            if (t == 5) p.teeth_missing = 0.25f;
            if (ap_generate(&p, seed + 100u + (uint64_t)t, r, 2, &m, &err) ||
                render_head(dev, hh, &m, sc_env_rt(env), &vm, S, spp, cell, &err)) { hm_head_free(hh); goto done; }
            blit_rgb(canvas, W, t * S, 7 * S, S, cell);
        }
        hm_head_free(hh);
    }
    if (write_srgb_png(out, W, H, canvas, &err)) goto done;
    printf("wrote %s (%dx%d, rendered at %d spp; maps %.0f ms, renders %.0f ms per cell on average)\n"
           "rows 1-6: Fitzpatrick I-VI; columns: age 20, 40, 60 (stubble), 80, right eye, face albedo map, eye map\n"
           "row 7: iris brown, dark_brown, hazel, amber, green, blue, grey\n"
           "row 8: teeth healthy, yellowed, stained, eroded, cavities, missing\n",
           out, W, H, spp, 1e3 * t_gen / (ngen ? ngen : 1), 1e3 * t_ren / (ngen ? ngen : 1));
    rc = CMD_EXIT_OK;
done:
    if (rc != CMD_EXIT_OK) fprintf(stderr, "sphear-gen appearance: %s\n", err.msg);
    ap_maps_free(&m);
    free(canvas);
    free(cell);
    sc_env_free(env);
    rt_device_free(dev);
    ap_raster_free(r);
    return rc;
}

static int cmd_sheet(const char *out, int res, uint64_t seed, const char *model, int maps_only, int spp,
                     const char *hdri)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    ap_src src;
    if (ap_src_open(&src, model, &err)) { fprintf(stderr, "sphear-gen appearance: %s\n", err.msg); return CMD_EXIT_INPUT; }
    if (src.real && !maps_only) {
        int rc = cmd_render_sheet(out, res, seed, &src, spp, hdri);
        ap_src_close(&src);
        return rc;
    }
    ap_raster *r = NULL;
    if (ap_surface_raster(&src.surf, res, &r, &err)) {
        fprintf(stderr, "sphear-gen appearance: %s\n", err.msg);
        ap_src_close(&src);
        return CMD_EXIT_FAIL;
    }
    const int S = 160, cols = 7, W = S * cols, H = S * 8;
    float *canvas = calloc((size_t)W * (size_t)H * 3, sizeof(float));
    if (!canvas) { ap_raster_free(r); ap_src_close(&src); return CMD_EXIT_FAIL; }
    for (size_t k = 0; k < (size_t)W * (size_t)H * 3; k++) canvas[k] = 0.18f;
    static const float ages[4] = {20, 40, 60, 80};
    int rc = CMD_EXIT_OK;
    double tsum = 0;
    int ngen = 0;
    for (int type = 1; type <= 6 && rc == CMD_EXIT_OK; type++) {
        for (int a = 0; a < 4; a++) {
            ap_params p;
            p.resolution = res;
            sp_rng rng = sp_rng_make(seed, (uint64_t)(type * 16 + a));
            if (ap_params_sample(type, &rng, &p, &err)) { rc = CMD_EXIT_FAIL; break; }
            p.age = ages[a];
            p.freckles = type <= 2 && a < 2 ? 0.8f : 0.0f;
            p.stubble = a == 2 ? 0.8f : 0.0f;
            p.moles = 0.4f;
            ap_maps m;
            if (gen_one(&p, seed + (uint64_t)(type * 16 + a), r, &m, &err)) { rc = CMD_EXIT_FAIL; break; }
            tsum += m.seconds;
            ngen++;
            blit(canvas, W, H, a * S, (type - 1) * S, S, &m.albedo[AP_TILE_FACE]);
            if (a == 0) {
                blit(canvas, W, H, 4 * S, (type - 1) * S, S, &m.albedo[AP_TILE_EYE]);
                blit(canvas, W, H, 5 * S, (type - 1) * S, S, &m.albedo[AP_TILE_TEETH]);
                blit(canvas, W, H, 6 * S, (type - 1) * S, S, &m.albedo[AP_TILE_HEAD]);
                printf("type %d: melanin %.3f eumelanin %.2f blood %.3f -> albedo %.3f %.3f %.3f, ITA %.1f deg, iris %s\n",
                       type, p.melanin, p.eumelanin, p.blood, m.skin_mean_albedo[0], m.skin_mean_albedo[1],
                       m.skin_mean_albedo[2], m.skin_ita_deg, ap_iris_name(p.iris));
            }
            ap_maps_free(&m);
        }
    }
    for (int c = 0; c < AP_IRIS_COUNT && rc == CMD_EXIT_OK; c++) {
        ap_params p;
        ap_params_default(&p);
        p.iris = c;
        ap_image im;
        if (ap_iris_image(&p, seed + (uint64_t)c, S, &im, &err)) { rc = CMD_EXIT_FAIL; break; }
        blit(canvas, W, H, c * S, 6 * S, S, &im);
        free(im.data);
    }
    for (int t = 0; t < 6 && rc == CMD_EXIT_OK; t++) {
        ap_params p;
        ap_params_default(&p);
        p.resolution = res;
        if (t == 1) { p.teeth_yellowing = 0.9f; p.teeth_shade = 0.7f; }
        if (t == 2) p.teeth_staining = 0.9f;
        if (t == 3) p.teeth_erosion = 1.0f;
        if (t == 4) p.teeth_cavities = 0.6f;
        if (t == 5) p.teeth_missing = 0.25f;
        ap_maps m;
        if (gen_one(&p, seed + 100u + (uint64_t)t, r, &m, &err)) { rc = CMD_EXIT_FAIL; break; }
        blit(canvas, W, H, t * S, 7 * S, S, &m.albedo[AP_TILE_TEETH]);
        int nm = 0;
        for (int k = 0; k < AP_N_TEETH; k++) nm += m.teeth[k].missing;
        if (t == 5) printf("teeth: %d of 32 missing at teeth_missing = 0.25\n", nm);
        ap_maps_free(&m);
    }
    if (rc == CMD_EXIT_OK) {
        if (write_srgb_png(out, W, H, canvas, &err)) rc = CMD_EXIT_FAIL;
        else
            printf("wrote %s (%dx%d; %s surface; maps at %d: %.1f ms per sample on average)\n"
                   "rows 1-6: Fitzpatrick I-VI; columns: face albedo at age 20, 40, 60 (stubble), 80; eye; teeth; back of head\n"
                   "row 7: iris brown, dark_brown, hazel, amber, green, blue, grey\n"
                   "row 8: teeth healthy, yellowed, stained, eroded, cavities, missing (map only: missing teeth\n"
                   "       are dropped as geometry, see ap_tooth.missing)\n",
                   out, W, H, src.real ? "model" : "synthetic", res, 1e3 * tsum / (ngen ? ngen : 1));
    }
    if (rc != CMD_EXIT_OK) fprintf(stderr, "sphear-gen appearance: %s\n", err.msg);
    free(canvas);
    ap_raster_free(r);
    ap_src_close(&src);
    return rc;
}

static int write_map(const char *dir, const char *name, const ap_image *im, int srgb_preview, sp_err *err)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.exr", dir, name);
    if (img_write_float(path, im->w, im->h, im->channels, im->data, 1, err)) return -1;
    if (!srgb_preview) return 0;
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    return write_srgb_png(path, im->w, im->h, im->data, err);
}

static int cmd_maps(const char *dir, int res, uint64_t seed, int type, const char *model)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    if (sp_mkdirs(dir, &err)) { fprintf(stderr, "sphear-gen appearance: %s\n", err.msg); return CMD_EXIT_FAIL; }
    ap_src src;
    if (ap_src_open(&src, model, &err)) { fprintf(stderr, "sphear-gen appearance: %s\n", err.msg); return CMD_EXIT_INPUT; }
    ap_raster *r = NULL;
    ap_maps m;
    memset(&m, 0, sizeof m);
    int rc = CMD_EXIT_FAIL;
    ap_params p;
    p.resolution = res;
    sp_rng rng = sp_rng_make(seed, 1);
    if (ap_params_sample(type, &rng, &p, &err) == 0 && ap_surface_raster(&src.surf, res, &r, &err) == 0 &&
        ap_generate(&p, seed, r, 2, &m, &err) == 0) {
        static const char *const tiles[AP_N_TILES] = {"face", "head", "mouth", "teeth", "eye"};
        rc = CMD_EXIT_OK;
        char name[64];
        for (int t = 0; t < AP_N_TILES && rc == CMD_EXIT_OK; t++) {
            snprintf(name, sizeof name, "%s_albedo", tiles[t]);
            if (write_map(dir, name, &m.albedo[t], 1, &err)) rc = CMD_EXIT_FAIL;
            snprintf(name, sizeof name, "%s_normal", tiles[t]);
            if (rc == CMD_EXIT_OK && write_map(dir, name, &m.normal[t], 0, &err)) rc = CMD_EXIT_FAIL;
            snprintf(name, sizeof name, "%s_roughness", tiles[t]);
            if (rc == CMD_EXIT_OK && write_map(dir, name, &m.roughness[t], 0, &err)) rc = CMD_EXIT_FAIL;
        }
        if (rc == CMD_EXIT_OK)
            printf("wrote maps of a Fitzpatrick %d sample (seed %llu) to %s in %.1f ms\n", type,
                   (unsigned long long)seed, dir, 1e3 * m.seconds);
    }
    if (rc != CMD_EXIT_OK) fprintf(stderr, "sphear-gen appearance: %s\n", err.msg);
    ap_maps_free(&m);
    ap_raster_free(r);
    ap_src_close(&src);
    return rc;
}

static const char usage_ap[] =
    "usage: sphear-gen appearance sheet -o SHEET.png [--res N] [--seed S] [--model FILE] [--maps-only] [--spp N]\n"
    "              [--hdri NAME|PATH]\n"
    "       sphear-gen appearance maps -o DIR [--type 1..6] [--res N] [--seed S] [--model FILE]\n";

int cmd_appearance(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(usage_ap, argc < 2 ? stderr : stdout);
        return argc < 2 ? CMD_EXIT_USAGE : CMD_EXIT_OK;
    }
    const char *sub = argv[1], *out = NULL, *model = NULL, *hdri = NULL;
    int res = 512, type = 3, maps_only = 0, spp = 32;
    unsigned long long seed = 1;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        char *end = NULL;
        if (!strcmp(a, "-o") && v) { out = v; i++; }
        else if (!strcmp(a, "--maps-only")) maps_only = 1;
        else if (!strcmp(a, "--spp") && v) {
            long x = strtol(v, &end, 10);
            if (*end || x < 1 || x > 4096) { fprintf(stderr, "sphear-gen appearance: --spp %s: expected 1..4096\n", v); return CMD_EXIT_USAGE; }
            spp = (int)x;
            i++;
        }
        else if (!strcmp(a, "--model") && v) { model = v; i++; }
        else if (!strcmp(a, "--hdri") && v) { hdri = v; i++; }
        else if (!strcmp(a, "--res") && v) {
            long x = strtol(v, &end, 10);
            if (*end || x < 64 || x > 4096) { fprintf(stderr, "sphear-gen appearance: --res %s: expected 64..4096\n", v); return CMD_EXIT_USAGE; }
            res = (int)x;
            i++;
        } else if (!strcmp(a, "--type") && v) {
            long x = strtol(v, &end, 10);
            if (*end || x < 1 || x > 6) { fprintf(stderr, "sphear-gen appearance: --type %s: expected 1..6\n", v); return CMD_EXIT_USAGE; }
            type = (int)x;
            i++;
        } else if (!strcmp(a, "--seed") && v) {
            seed = strtoull(v, &end, 10);
            if (*end) { fprintf(stderr, "sphear-gen appearance: --seed %s: expected an integer\n", v); return CMD_EXIT_USAGE; }
            i++;
        } else {
            fprintf(stderr, "sphear-gen appearance: unknown or incomplete option '%s'\n%s", a, usage_ap);
            return CMD_EXIT_USAGE;
        }
    }
    if (!out) { fprintf(stderr, "sphear-gen appearance %s: -o is required\n%s", sub, usage_ap); return CMD_EXIT_USAGE; }
    if (!strcmp(sub, "sheet")) return cmd_sheet(out, res, seed, model, maps_only, spp, hdri);
    if (!strcmp(sub, "maps")) return cmd_maps(out, res, seed, type, model);
    fprintf(stderr, "sphear-gen appearance: unknown subcommand '%s'\n%s", sub, usage_ap);
    return CMD_EXIT_USAGE;
}
