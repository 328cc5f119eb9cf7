/* pipeline_eval: the evaluate stage (see pipeline_stages.h): the posed head from the sample's
 * head parameters, the appearance maps from its ap_params (whose missing teeth are the
 * sample's one draw, so maps, geometry and annotation agree), and the hair strands from its
 * hr_params, widened to a full head's coverage. Level of detail needs the camera and happens
 * in the scene stage. */
#include "pipeline_stages.h"

#include "progress.h"
#include "sc_hair.h"

static int eval_hair(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    if (!p->hair_ready) {
        if (hr_head_view_make(p->m, p->head, &p->hview, err)) return -1;
        p->hair_ready = 1;
        if (hr_scalp_build(&p->hview.mesh, &p->scalp, err) ||
            hr_face_build(&p->hview.mesh, &p->hview.marks, &p->face, err))
            return -1;
    }
    hr_strands_free(&p->strands);
    if (hr_generate(&s->hair.p, p->scalp, p->face, &p->hview.mesh, &p->strands, err)) return -1;
    sc_hair_widen(&p->strands); /* to a full head's coverage, as `sphear-gen hair render` does */
    return 0;
}

int pl_stage_evaluate(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    pl_result *res = &p->res;
    double t0 = progress_now();
    if (hm_eval(p->m, &s->head, p->head, err)) return -1;
    res->seconds_eval = progress_now() - t0;

    const ap_params *ap = &s->appearance.ap;
    t0 = progress_now();
    if (pl_raster_ensure(p, ap->resolution, err) ||
        ap_generate(ap, s->appearance.maps_seed, p->raster, rt_device_threads(p->dev), &p->maps, err))
        return -1;
    res->seconds_appearance = progress_now() - t0;
    for (int k = 0; k < HM_N_TEETH; k++) res->missing_teeth[k] = p->maps.teeth[k].missing;
    return eval_hair(p, s, err);
}
