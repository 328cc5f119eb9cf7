/* pipeline_landmarks: the landmarks stage (see pipeline_stages.h): the posed head's 478
 * landmarks projected with the sample's camera (pixels and camera space), their visibility
 * against the rendered scene (0 visible, 1 hidden by the head, 2 by hair, 3 outside the image),
 * and the face box of the 468 face points. */
#include "pipeline_stages.h"

#include "sp_labels.h"

static int is_hair_label(int l)
{
    return l == SP_LABEL_HAIR || l == SP_LABEL_EYEBROW_HAIR_LEFT || l == SP_LABEL_EYEBROW_HAIR_RIGHT ||
           l == SP_LABEL_EYELASHES || l == SP_LABEL_FACIAL_HAIR;
}

void pl_stage_landmarks(pl_pipeline *p)
{
    pl_result *res = &p->res;
    const hm_head *h = p->head;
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
}
