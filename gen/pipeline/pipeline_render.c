/* pipeline_render: the render stage (see pipeline_stages.h): the sample's environment (each
 * HDRI file decoded once per pipeline, with a blurred copy for background hdri_blur), the
 * render settings from the sample's image, lighting and background, and the renders: the main
 * frame, the blurred backdrop composited behind it, and the strand-free frame for
 * mask_behind_hair.
 *
 * outputs.rgb = false without outputs.masks needs no path-traced colour: labels, depth and
 * template coordinates come from the pixel-centre ray (rt.h), so one sample of one bounce is
 * rendered (alpha, albedo and normals, which the masks EXR would hold, are coverage means over
 * every sample, so with masks the full render runs). */
#include "pipeline_stages.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "progress.h"
#include "sp_math.h"

#define BLUR_W PL_BLUR_W
#define BLUR_H PL_BLUR_H

void pl_envs_free(pl_pipeline *p)
{
    for (int i = 0; i < p->nenvs; i++) {
        rt_env_free(p->envs[i].env);
        free(p->envs[i].blur);
    }
    p->nenvs = 0;
}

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

static const pl_env_slot *get_env(pl_pipeline *p, const char *path, sp_err *err)
{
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
    pl_env_slot *sl = &p->envs[p->nenvs++];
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

int pl_stage_render(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    pl_result *res = &p->res;
    const smp_lighting *l = &s->lighting;
    if (!l->hdri_path[0])
        return sp_err_input(err, "lighting.hdri: '%s' is no file in lighting.search_path (see sphear-gen check)", l->hdri);
    const pl_env_slot *es = get_env(p, l->hdri_path, err);
    if (!es) return -1;
    res->hdri_path = es->path;
    rt_settings st = rt_settings_default();
    st.spp = s->image.spp;
    st.max_depth = s->image.max_depth;
    st.seed = s->seed;
    st.env_rotation_deg = (float)l->rotation_deg;
    st.env_exposure_ev = (float)l->exposure_ev;
    st.clamp_indirect = 8.0f;
    st.progress = p->progress;
    st.progress_user = p->progress_user;
    const smp_background *bg = &s->background;
    if (bg->mode == SMP_BG_COLOR) {
        st.background = RT_BG_COLOR;
        for (int k = 0; k < 3; k++) st.bg_color[k] = (float)bg->color[k]; /* linear, as documented */
    } else if (bg->mode == SMP_BG_HDRI_BLUR) {
        st.background = RT_BG_TRANSPARENT;
    } else {
        st.background = RT_BG_ENV;
    }
    if (l->key_light) {
        memcpy(st.key_dir, l->key_dir, sizeof st.key_dir);
        st.key_irradiance[0] = st.key_irradiance[1] = st.key_irradiance[2] = l->key_irradiance;
    }
    res->has_rgb = s->outputs.rgb || s->outputs.masks;
    if (!res->has_rgb) {
        st.spp = 1;
        st.max_depth = 1;
    }

    double t0 = progress_now();
    if (rt_render(p->scene, &res->cam, es->env, &st, p->frame, err)) return -1;
    if (st.background == RT_BG_TRANSPARENT && res->has_rgb)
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
    return 0;
}
