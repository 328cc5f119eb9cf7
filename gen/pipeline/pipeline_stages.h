/* pipeline_stages: the pipeline's state and its four stages (private to gen/pipeline/).
 *
 *   evaluate (pipeline_eval.c):      sample -> posed head, appearance maps, hair strands
 *   build scene (pipeline_scene.c):  camera framing, head mesh + materials, strands (level of
 *                                    detail), the strand-free copy for mask_behind_hair, all
 *                                    through gen/scene (sc_)
 *   render (pipeline_render.c):      environment (sc_env cache), settings, rt_render, the
 *                                    blurred backdrop
 *   landmarks (pipeline_landmarks.c): projection, visibility, face box
 *
 * Each stage reads the typed sample (gen/recipe/sample.h) field by field and writes into the
 * pipeline's reused buffers and pl_result; pl_run (pipeline.c) calls them in this order. */
#ifndef PL_PIPELINE_STAGES_H
#define PL_PIPELINE_STAGES_H

#include "img.h"
#include "hr_hm.h"
#include "pipeline.h"
#include "sc_env.h"
#include "sc_head.h"

#define PL_MAX_ENVS 16 /* HDRIs kept loaded: a run uses a handful */

struct pl_pipeline {
    smp_image image;
    smp_outputs outputs;
    const hm_model *m;
    hm_head *head;
    rt_device *dev;
    rt_scene *scene;
    rt_frame *frame;
    col_display *display;
    sc_env_cache *envs;      /* by path, with blurred copies */
    struct sc_bg_cache *bgs; /* background.mode image: the last photo decoded (made on first use) */
    float *bg;               /* [3*w*h] backdrop of mode image / texture (made on first use) */
    sc_builder *builder;     /* the head's triangle buffers, reused per sample */
    /* hair: the head view, scalp and face roots are built once per model (on the first
     * evaluated head; the view follows later evaluations of the same head) */
    hr_head_view hview;
    hr_scalp *scalp;
    hr_face *face;
    int hair_ready;
    hr_strands strands, strands_lod;
    /* appearance: the model's UV tiles rasterised once (from the neutral head, so anchors are
     * in template coordinates) at raster_res; maps regenerated per sample into reused buffers */
    hm_head *head0;
    ap_raster *raster;
    int raster_res;
    ap_maps maps;
    /* mask_behind_hair: the same head without strands, labels only */
    rt_scene *scene_bare;
    rt_frame *frame_bare;
    void (*progress)(void *user, int tiles_done, int tiles_total);
    void *progress_user;
    pl_result res;
};

/* What every use of the pipeline starts with: resets the result to the sample, checks that the
 * sample fits the pipeline (size, view), then evaluates and builds the scene. 0, or -1 with err. */
int pl_prepare(pl_pipeline *p, const smp_sample *s, sp_err *err);

/* Stages: 0, or -1 with err filled. */
int pl_stage_evaluate(pl_pipeline *p, const smp_sample *s, sp_err *err);
int pl_stage_scene(pl_pipeline *p, const smp_sample *s, sp_err *err);
int pl_stage_render(pl_pipeline *p, const smp_sample *s, sp_err *err);
/* lighting.source = "sky": the sample's sky (pipeline_scene.c; the sun light goes into the
 * scene there, the sky image is the render stage's environment). */
struct rt_sky_params;
void pl_sky_params(const smp_sample *s, struct rt_sky_params *out);
void pl_stage_landmarks(pl_pipeline *p);
/* pipeline_sensor.c: the thin lens and shutter on res.cam (after the scene, before render);
 * the sensor's steps on the rendered RGB (after render, before writing). */
void pl_stage_lens(pl_pipeline *p, const smp_sample *s);
int pl_stage_sensor(pl_pipeline *p, const smp_sample *s, sp_err *err);

/* The appearance raster at resolution res (rebuilt only when res changes). */
int pl_raster_ensure(pl_pipeline *p, int res, sp_err *err);

#endif
