/* pipeline: one sample from parameters to rendered frame and projected landmarks; see
 * pipeline.h. This file holds the pipeline's lifetime and the order of the stages
 * (pipeline_stages.h); each stage is its own file.
 *
 * Per sample the scene is cleared and refilled: the head is one triangle mesh whose triangles
 * carry a material per part and the model's segmentation label, minus dropped teeth; hair
 * strands are curve sets. Rebuilding a 50k-triangle BVH costs milliseconds, less than keeping
 * per-topology variants alive (missing teeth change the triangle set). */
#include "pipeline_stages.h"

#include <stdlib.h>
#include <string.h>

#include "progress.h"
#include "sc_background.h"
#include "sc_surface.h"

void pl_set_progress(pl_pipeline *p, void (*fn)(void *user, int tiles_done, int tiles_total),
                     void *user)
{
    p->progress = fn;
    p->progress_user = user;
}

void pl_free(pl_pipeline *p)
{
    if (!p) return;
    sc_env_cache_free(p->envs);
    sc_bg_cache_free(p->bgs);
    free(p->bg);
    sc_builder_free(p->builder);
    col_display_free(p->display);
    rt_frame_free(p->frame);
    rt_scene_free(p->scene);
    rt_device_free(p->dev);
    hm_head_free(p->head);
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

int pl_raster_ensure(pl_pipeline *p, int res, sp_err *err)
{
    if (p->raster && p->raster_res == res) return 0;
    ap_raster_free(p->raster);
    p->raster = NULL;
    ap_surface surf;
    sc_ap_surface(p->head0, &surf);
    if (ap_surface_raster(&surf, res, &p->raster, err)) return -1;
    p->raster_res = res;
    return 0;
}

pl_pipeline *pl_new(const rcp_recipe *r, const hm_model *m, int threads, sp_err *err)
{
    smp_image im;
    smp_outputs o;
    smp_settings(r, &im, &o);
    return pl_new_settings(&im, &o, m, threads, err);
}

/* Skin map resolution (texels per side of the face tile) a recipe's samples use (see
 * gen/recipe/sample.c): at 256x256 images a face spans ~150 pixels, so 512 texels keep ~3
 * texels per pixel for the pores without costing more than a few percent of the render. The
 * raster is built for it up front; a sample asking for another is served by a rebuild. */
#define PL_SKIN_RES 512

pl_pipeline *pl_new_settings(const smp_image *image, const smp_outputs *outputs, const hm_model *m,
                             int threads, sp_err *err)
{
    pl_pipeline *p = calloc(1, sizeof *p);
    if (!p) { sp_err_set(err, "out of memory"); return NULL; }
    p->image = *image;
    p->outputs = *outputs;
    p->m = m;
    p->head = hm_head_new(m);
    if (!p->head) { sp_err_set(err, "out of memory (head)"); goto fail; }
    p->dev = rt_device_new(threads, err);
    if (!p->dev) goto fail;
    rt_scene_opts so = {RT_BUILD_MEDIUM, 0, 0}; /* compact off: ~5 % less CPU per landmarks sample */
    p->scene = rt_scene_new(p->dev, &so, err);
    if (!p->scene) goto fail;
    int w = image->width, h = image->height;
    p->frame = rt_frame_new(w, h, err);
    if (!p->frame) goto fail;
    p->display = col_display_new(image->view, err);
    if (!p->display) goto fail;
    if (outputs->mask_behind_hair) {
        rt_scene_opts bo = {RT_BUILD_FAST, 1, 0};
        p->scene_bare = rt_scene_new(p->dev, &bo, err);
        if (!p->scene_bare) goto fail;
        p->frame_bare = rt_frame_new(w, h, err);
        if (!p->frame_bare) goto fail;
    }
    p->envs = sc_env_cache_new(PL_MAX_ENVS, SC_ENV_BLUR);
    p->builder = sc_builder_new();
    if (!p->envs || !p->builder) {
        sp_err_set(err, "out of memory");
        goto fail;
    }
    hm_params n0;
    hm_params_neutral(&n0);
    p->head0 = hm_head_new(m);
    if (!p->head0) { sp_err_set(err, "out of memory (head)"); goto fail; }
    if (hm_eval(m, &n0, p->head0, err) || pl_raster_ensure(p, PL_SKIN_RES, err)) goto fail;
    return p;
fail:
    pl_free(p);
    return NULL;
}

int pl_prepare(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    pl_result *res = &p->res;
    memset(res, 0, sizeof *res);
    res->sample = s;
    res->head = p->head;
    res->frame = p->frame;
    res->maps = &p->maps;
    res->hdri_path = "";
    if (s->image.width != p->image.width || s->image.height != p->image.height ||
        strcmp(s->image.view, p->image.view))
        return sp_err_set(err, "sample %dx%d (%s) given to a pipeline made for %dx%d (%s)",
                          s->image.width, s->image.height, s->image.view, p->image.width,
                          p->image.height, p->image.view);
    return pl_stage_evaluate(p, s, err) || pl_stage_scene(p, s, err) ? -1 : 0;
}

int pl_run(pl_pipeline *p, const smp_sample *s, const pl_result **out, sp_err *err)
{
    pl_result *res = &p->res;
    if (pl_prepare(p, s, err)) return -1;
    pl_stage_lens(p, s);
    if (pl_stage_render(p, s, err) || pl_stage_sensor(p, s, err)) return -1;
    pl_stage_landmarks(p);
    *out = res;
    return 0;
}

void pl_display(const pl_pipeline *p, const rt_frame *f, int with_alpha, uint8_t *out)
{
    col_display_apply(p->display, f->rgb, with_alpha ? f->alpha : NULL, f->width * f->height, out);
}
