/* pipeline_scene: the build-scene stage (see pipeline_stages.h), through gen/scene (the one way
 * from a head to a scene, shared with `sphear-gen appearance`, `hair` and the benches).
 *
 * The camera is framed from the posed landmarks (sc_camera): it orbits the face centre at the
 * sample's camera yaw/pitch and looks at it, rolled about its axis, at the distance where the
 * face (forehead point 10 to chin point 152) spans camera.face_fill of the image height (or at
 * camera.distance_m). The hair's level of detail follows the face's size on screen
 * (sc_hair_lod). The head (materials from the sample's appearance maps, the part filter, the
 * sample's missing teeth) and the strands go in through one sc_builder, reused per sample. */
#include "pipeline_stages.h"

#include "sc_camera.h"
#include "sc_hair.h"

static void frame_camera(const pl_pipeline *p, const smp_sample *s, rt_camera *cam, float cam_pos[3])
{
    const smp_camera *sc = &s->camera;
    sc_orbit o;
    float face_h;
    sc_face_frame(p->head, o.target, &face_h);
    o.yaw_deg = (float)sc->yaw_deg;
    o.pitch_deg = (float)sc->pitch_deg;
    o.roll_deg = (float)sc->roll_deg;
    o.fov_deg = (float)sc->fov_deg;
    float fy = sc_camera_focal(s->image.height, o.fov_deg);
    o.dist = sc->framing == SMP_FRAMING_FACE_FILL
                 ? sc_face_fill_distance(face_h, fy, (float)sc->face_fill, s->image.height)
                 : (float)sc->distance_m;
    o.principal[0] = sc->principal_offset_px[0];
    o.principal[1] = sc->principal_offset_px[1];
    sc_camera_orbit(cam, s->image.width, s->image.height, &o, cam_pos);
}

int pl_stage_scene(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    pl_result *res = &p->res;
    frame_camera(p, s, &res->cam, res->cam_pos);
    hr_strands_free(&p->strands_lod);
    if (sc_hair_lod(&p->strands, sc_face_pixels(&res->cam, p->head), s->hair.p.seed, &p->strands_lod, err))
        return -1;
    res->nstrands = p->strands_lod.nstrands;
    uint8_t missing[HM_N_TEETH];
    for (int k = 0; k < HM_N_TEETH; k++) missing[k] = (uint8_t)res->missing_teeth[k];
    sc_head_desc d = {p->head, &p->maps, missing, &p->strands_lod, 1, SC_HAIR_BASIS};
    rt_scene_clear(p->scene);
    if (sc_builder_add(p->builder, p->scene, &d, err) || rt_scene_commit(p->scene, err)) return -1;
    if (!p->scene_bare) return 0;
    /* the same head without strands, one diffuse material (labels and template coordinates) */
    rt_scene_clear(p->scene_bare);
    rt_material bm = rt_material_default(RT_MAT_DIFFUSE);
    int bid = rt_scene_add_material(p->scene_bare, &bm, err);
    if (bid < 0 || sc_builder_add_again(p->builder, p->scene_bare, bid, err) || rt_scene_commit(p->scene_bare, err))
        return -1;
    return 0;
}
