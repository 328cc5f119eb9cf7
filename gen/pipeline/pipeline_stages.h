/* pipeline_stages: the pipeline's state and its four stages (private to gen/pipeline/).
 *
 *   evaluate (pipeline_eval.c):      sample -> posed head, appearance maps, hair strands
 *   build scene (pipeline_scene.c):  camera framing, head mesh + materials, strands (level of
 *                                    detail), the strand-free copy for mask_behind_hair
 *   render (pipeline_render.c):      environment (loaded once per file), settings, rt_render,
 *                                    the blurred backdrop
 *   landmarks (pipeline_landmarks.c): projection, visibility, face box
 *
 * Each stage reads the typed sample (gen/recipe/sample.h) field by field and writes into the
 * pipeline's reused buffers and pl_result; pl_run (pipeline.c) calls them in this order. */
#ifndef PL_PIPELINE_STAGES_H
#define PL_PIPELINE_STAGES_H

#include "img.h"
#include "hr_hm.h"
#include "pipeline.h"

#define PL_MAX_ENVS 16
#define PL_BLUR_W 128
#define PL_BLUR_H 64

typedef struct pl_env_slot {
    char path[1024];
    rt_env *env;
    float *blur; /* [3*PL_BLUR_W*PL_BLUR_H] blurred lat-long copy for background hdri_blur */
} pl_env_slot;

struct pl_pipeline {
    smp_image image;
    smp_outputs outputs;
    const hm_model *m;
    hm_head *head;
    rt_device *dev;
    rt_scene *scene;
    rt_frame *frame;
    col_display *display;
    pl_env_slot envs[PL_MAX_ENVS];
    int nenvs;
    uint16_t *tri_label16;   /* [ntris] the model's labels, widened once */
    int32_t *tri_mat;        /* [ntris] per-sample material per triangle */
    uint32_t *tris_kept;     /* [3*ntris] triangles after dropping teeth */
    uint16_t *label_kept;
    int nkept;
    rt_mesh_desc mesh;       /* the head as added to the scene (pointing into the above) */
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

/* Stages: 0, or -1 with err filled. */
int pl_stage_evaluate(pl_pipeline *p, const smp_sample *s, sp_err *err);
int pl_stage_scene(pl_pipeline *p, const smp_sample *s, sp_err *err);
int pl_stage_render(pl_pipeline *p, const smp_sample *s, sp_err *err);
void pl_stage_landmarks(pl_pipeline *p);

/* The appearance raster at resolution res (rebuilt only when res changes). */
int pl_raster_ensure(pl_pipeline *p, int res, sp_err *err);
/* Frees the loaded environments (pipeline_render.c). */
void pl_envs_free(pl_pipeline *p);

#endif
