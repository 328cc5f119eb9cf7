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
#include "sc_env.h"

int pl_stage_render(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    pl_result *res = &p->res;
    const smp_lighting *l = &s->lighting;
    if (!l->hdri_path[0])
        return sp_err_input(err, "lighting.hdri: '%s' is no file in lighting.search_path (see sphear-gen check)", l->hdri);
    const sc_env *es = sc_env_cache_get(p->envs, l->hdri_path, err);
    if (!es) return -1;
    res->hdri_path = sc_env_path(es);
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
        st.noise_threshold = 0;
    }

    double t0 = progress_now();
    if (rt_render(p->scene, &res->cam, sc_env_rt(es), &st, p->frame, err)) return -1;
    if (s->image.denoise && res->has_rgb && rt_denoise(p->frame, NULL, p->dev, err)) return -1;
    if (st.background == RT_BG_TRANSPARENT && res->has_rgb)
        sc_env_composite_blur(es, p->frame, &res->cam, st.env_rotation_deg, st.env_exposure_ev);
    if (p->scene_bare) {
        /* labels and template coordinates of the head surface behind the hair: the exact
         * planes come from the pixel-centre ray, so one sample and one bounce suffice */
        rt_settings bs = st;
        bs.spp = 1;
        bs.max_depth = 1;
        bs.progress = NULL;
        bs.key_irradiance[0] = bs.key_irradiance[1] = bs.key_irradiance[2] = 0;
        if (rt_render(p->scene_bare, &res->cam, sc_env_rt(es), &bs, p->frame_bare, err)) return -1;
        res->frame_bare = p->frame_bare;
    }
    res->seconds_render = progress_now() - t0;
    return 0;
}
