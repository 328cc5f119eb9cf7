/* pipeline: one sample through the whole pipeline, in memory.
 *
 *   smp_sample --evaluate--> hm_head, ap_maps, hr_strands --build scene--> rt_scene, camera
 *              --render--> rt_frame --landmarks--> projection + visibility
 *
 * The pipeline reads the typed sample (gen/recipe/sample.h) field by field: no recipe key is
 * looked up here. The stages live in pipeline_eval.c, pipeline_scene.c, pipeline_render.c and
 * pipeline_landmarks.c (pipeline_stages.h).
 *
 * A pipeline holds everything that lives across samples of a run: the model, one head, the Embree
 * device and scene (cleared and refilled per sample), the loaded HDRIs (cached by path: a run
 * uses a handful), the display transform and the frame buffers. Memory is therefore flat over
 * a run: nothing grows per sample.
 *
 * Conventions of the outputs (written into every annotation; see docs/dataset.md):
 * - world = the head model's frame (metres; +y up, +z out of the face, +x subject's left);
 * - camera = OpenCV (x right, y down, z forward), x_c = R x_w + t, pixel centres at +0.5;
 * - visibility: 0 visible, 1 hidden by the head itself, 2 hidden by hair (scalp hair, brows,
 *   lashes, facial hair), 3 outside the image or behind the camera. */
#ifndef PL_PIPELINE_H
#define PL_PIPELINE_H

#include <stdint.h>

#include "ap.h"
#include "hm.h"
#include "hr_gen.h"
#include "recipe.h"
#include "rt.h"
#include "sample.h"

enum { PL_VIS_VISIBLE = 0, PL_VIS_SELF = 1, PL_VIS_HAIR = 2, PL_VIS_OUTSIDE = 3 };

typedef struct pl_result {
    const smp_sample *sample;
    const hm_head *head;       /* posed head (world frame) */
    rt_camera cam;
    rt_frame *frame;           /* rgb (linear), alpha, depth (m), normal (world), tmpl, label */
    float lm2d[2 * HM_N_LANDMARKS];   /* pixels, continuous (pixel centre = +0.5) */
    float lm3d_cam[3 * HM_N_LANDMARKS]; /* camera space, metres */
    uint8_t vis[HM_N_LANDMARKS];
    float face_box[4];         /* x0, y0, x1, y1 of the 468 face points, pixels */
    float cam_pos[3];          /* camera centre, world */
    int missing_teeth[HM_N_TEETH]; /* 1 = this tooth was dropped (the sample's draw) */
    const ap_maps *maps;       /* the appearance maps this sample was rendered with */
    int has_rgb;               /* 0: the frame's rgb was not path traced (outputs.rgb = false
                                  without masks: labels, depth and template coordinates only) */
    const rt_frame *frame_bare; /* outputs.mask_behind_hair: the head without strands (tmpl,
                                   label, depth); NULL otherwise */
    int nstrands;              /* hair strands rendered (after level of detail) */
    double seconds_eval, seconds_appearance, seconds_render;
    const char *hdri_path;     /* resolved HDRI, or "" for a constant environment */
} pl_result;

typedef struct pl_pipeline pl_pipeline;

/* threads <= 0: all cores. The model must outlive the pipeline. The pipeline renders samples
 * whose image settings (size, view) equal these. Caller frees with pl_free. NULL with err filled
 * on failure. pl_new takes the settings of a recipe (smp_settings). */
pl_pipeline *pl_new(const rcp_recipe *r, const hm_model *m, int threads, sp_err *err);
pl_pipeline *pl_new_settings(const smp_image *image, const smp_outputs *outputs, const hm_model *m,
                             int threads, sp_err *err);
void pl_free(pl_pipeline *p);

/* Progress within a sample: fn is called from the render threads after each finished tile of
 * the main render (see rt_settings.progress); NULL turns it off. Outputs do not change. */
void pl_set_progress(pl_pipeline *p, void (*fn)(void *user, int tiles_done, int tiles_total),
                     void *user);

/* Runs sample s; *out points into the pipeline and stays valid until the next pl_run.
 * Errors (an unreadable HDRI, a render failure, a sample whose image size differs from the
 * pipeline's) fill err. */
int pl_run(pl_pipeline *p, const smp_sample *s, const pl_result **out, sp_err *err);

/* Writes sample s's scene as plain files into dir (created if missing) for other renderers:
 * scene.json (camera, lighting, render settings; format "sphear-gen scene 1"), head.obj/.mtl,
 * materials.json, textures/ (EXR), strands.bin (pipeline_export.c and docs/render.md say what
 * each holds). Runs the evaluate and build-scene stages only (no path tracing); afterwards the
 * pipeline's result is not a rendered one (call pl_run again for that). Errors (a failed write,
 * a sample of another image size) fill err. */
int pl_export_scene(pl_pipeline *p, const smp_sample *s, const char *dir, sp_err *err);

/* Display-transforms the frame's rgb into 8-bit RGB (3*w*h) or RGBA (with alpha). */
void pl_display(const pl_pipeline *p, const rt_frame *f, int with_alpha, uint8_t *out);

#endif
