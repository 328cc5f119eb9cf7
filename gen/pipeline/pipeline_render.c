/* pipeline_render: the render stage (see pipeline_stages.h): the sample's environment (each
 * HDRI file decoded once per pipeline by the sc_env cache, with a blurred copy for background
 * hdri_blur), the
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
#include "rt_denoise.h"
#include "rt_sky.h"
#include "sc_background.h"
#include "sc_env.h"

/* background.mode image / texture behind the transparent frame (sc_background). */
static int composite_backdrop(pl_pipeline *p, const smp_background *bg, sp_err *err)
{
    int w = p->frame->width, h = p->frame->height;
    if (!p->bg && !(p->bg = malloc(sizeof *p->bg * 3 * (size_t)w * (size_t)h)))
        return sp_err_set(err, "out of memory (background)");
    if (bg->mode == SMP_BG_IMAGE) {
        if (!bg->image[0])
            return sp_err_input(err, "background.images: no image to draw from (see sphear-gen check)");
        if (!p->bgs && !(p->bgs = sc_bg_cache_new())) return sp_err_set(err, "out of memory (background)");
        const sc_bg_image *im = sc_bg_cache_get(p->bgs, bg->image, err);
        if (!im) return -1;
        sc_bg_fill_image(im, bg->zoom, bg->crop_pos, p->bg, w, h);
    } else {
        sc_bg_texture t = {bg->texture, {0}, {0}, (float)bg->scale, (float)bg->angle_deg, bg->texture_seed};
        for (int k = 0; k < 3; k++) {
            t.color[k] = (float)bg->color[k];
            t.color2[k] = (float)bg->color2[k];
        }
        sc_bg_fill_texture(&t, p->bg, w, h);
    }
    sc_bg_composite(p->frame, p->bg);
    return 0;
}

/* The environment of lighting.source "sky" (the Preetham sky and ground, 512 x 256, the sun is a
 * light in the scene) or "studio" (a dim room: constant 0.02). Caller frees. */
static rt_env *source_env(const smp_sample *s, sp_err *err)
{
    if (s->lighting.source == SMP_LIGHT_STUDIO) return rt_env_new_constant(0.02f, 0.02f, 0.02f, err);
    enum { SW = 512, SH = 256 };
    float *img = malloc(sizeof(float) * 3 * SW * SH);
    if (!img) { sp_err_set(err, "lighting.source sky: out of memory"); return NULL; }
    rt_sky_params sp;
    pl_sky_params(s, &sp);
    rt_env *e = rt_sky_image(&sp, SW, SH, img, err) ? NULL : rt_env_new_image(img, SW, SH, err);
    free(img);
    return e;
}

int pl_stage_render(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    pl_result *res = &p->res;
    const smp_lighting *l = &s->lighting;
    rt_env *own = NULL; /* lighting.source sky / studio: this sample's own environment */
    const sc_env *es = NULL;
    if (l->source != SMP_LIGHT_HDRI) {
        if (!(own = source_env(s, err))) return -1;
        res->hdri_path = "";
    } else {
        if (!l->hdri_path[0])
            return sp_err_input(err, "lighting.hdri: '%s' is no file in lighting.search_path (see sphear-gen check)", l->hdri);
        sc_env_cache_set_budget(p->envs, l->cache_mb > 0 ? (size_t)(l->cache_mb * 1048576.0) : SC_ENV_CACHE_DEFAULT_BYTES);
        es = sc_env_cache_get(p->envs, l->hdri_path, err);
        if (!es) return -1;
        res->hdri_path = sc_env_path(es);
    }
    const rt_env *env = own ? own : sc_env_rt(es);
    rt_settings st = rt_settings_default();
    st.spp = s->image.spp;
    st.max_depth = s->image.max_depth;
    st.seed = s->seed;
    st.env_rotation_deg = (float)l->rotation_deg;
    st.env_exposure_ev = (float)l->exposure_ev;
    st.clamp_indirect = 8.0f;
    st.noise_threshold = (float)s->image.noise_threshold;
    st.progress = p->progress;
    st.progress_user = p->progress_user;
    const smp_background *bg = &s->background;
    /* hdri_blur needs an HDRI's blurred copy: sky and studio show their environment unblurred */
    int blur = bg->mode == SMP_BG_HDRI_BLUR && es;
    if (bg->mode == SMP_BG_COLOR) {
        st.background = RT_BG_COLOR;
        for (int k = 0; k < 3; k++) st.bg_color[k] = (float)bg->color[k]; /* linear, as documented */
    } else if (blur || bg->mode == SMP_BG_IMAGE || bg->mode == SMP_BG_TEXTURE) {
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
        st.noise_threshold = 0;
    }

    double t0 = progress_now();
    int rc = rt_render(p->scene, &res->cam, env, &st, p->frame, err);
    /* the RGB only (labels, depth, masks untouched), before the backdrop goes behind it */
    if (!rc && s->image.denoise && res->has_rgb) rc = rt_denoise(p->frame, NULL, p->dev, err);
    if (!rc && st.background == RT_BG_TRANSPARENT && res->has_rgb) {
        if (blur)
            sc_env_composite_blur(es, p->frame, &res->cam, st.env_rotation_deg, st.env_exposure_ev);
        else
            rc = composite_backdrop(p, bg, err);
    }
    if (!rc && p->scene_bare) {
        /* labels and template coordinates of the head surface behind the hair: the exact
         * planes come from the pixel-centre ray, so one sample and one bounce suffice */
        rt_settings bs = st;
        bs.spp = 1;
        bs.max_depth = 1;
        bs.progress = NULL;
        bs.key_irradiance[0] = bs.key_irradiance[1] = bs.key_irradiance[2] = 0;
        rc = rt_render(p->scene_bare, &res->cam, env, &bs, p->frame_bare, err);
        if (!rc) res->frame_bare = p->frame_bare;
    }
    rt_env_free(own);
    if (rc) return -1;
    res->seconds_render = progress_now() - t0;
    return 0;
}
