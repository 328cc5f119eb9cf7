/* hr_hm: the hair library on the head model's evaluated head (model/head/hm.h).
 *
 * hr_* code sees heads only through hr_mesh; this fills one from an hm_head: positions and
 * template in metres, the rigid pose (head_R, head_t), outer skin = parts face and head/neck
 * (ears by label when the model labels them, else by the template's ear box), and the face
 * marks: lid margins from hm's lid-margin polylines, brows from the HM_REGION_BROW_* triangles
 * (5 points from the inner to the outer end, averaged over bins in x of the region). Where the
 * model has no lid polylines or brow regions, ICT's Multi-PIE landmark vertices stand in
 * (brows 17-26, eye contours 36-47; ICT's brow points sit ~4 mm above MediaPipe's). */
#ifndef HR_HM_H
#define HR_HM_H

#include "hm.h"
#include "hr_gen.h"
#include "hr_scalp.h"

typedef struct hr_head_view {
    hr_mesh mesh;            /* points into the head's arrays: valid while the head lives */
    hr_face_marks marks;     /* template polylines (metres) */
    unsigned char *tri_outer; /* owned */
    float *mark_storage;     /* owned */
} hr_head_view;

/* Fills v for head h. The view follows later hm_eval calls on the same head (it points to the
 * head's buffers). Caller frees with hr_head_view_free. */
int hr_head_view_make(const hm_model *model, const hm_head *h, hr_head_view *v, sp_err *err);
void hr_head_view_free(hr_head_view *v);

#endif
