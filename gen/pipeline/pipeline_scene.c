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

#include <math.h>
#include <string.h>

#include "rt_sky.h"
#include "sp_math.h"
#include "sc_camera.h"
#include "sc_hair.h"
#include "sc_studio.h"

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

/* Sky radiance unit: Preetham's kcd/m^2 x 1/25, so a sun at 30 degrees gives an irradiance
 * of ~3 (the key light's) and the sky ~1 on a horizontal surface, the HDRIs' range. */
#define PL_SKY_SCALE 0.04f

void pl_sky_params(const smp_sample *s, rt_sky_params *o)
{
    const smp_lighting *l = &s->lighting;
    o->sun_elevation_deg = l->sky_sun_elevation_deg;
    o->sun_azimuth_deg = l->sky_sun_azimuth_deg;
    o->turbidity = l->sky_turbidity;
    o->ground_albedo = l->sky_ground_albedo;
    o->scale = PL_SKY_SCALE;
}

/* lighting.source "sky": the sun disc (turned with the environment, scaled by its exposure);
 * "studio": the area lights and the backdrop (sc_studio). "hdri" adds nothing. */
static int add_light_sources(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    const smp_lighting *l = &s->lighting;
    float ev = exp2f((float)l->exposure_ev);
    if (l->source == SMP_LIGHT_SKY) {
        rt_sky_params sp;
        pl_sky_params(s, &sp);
        float E[3], d[3];
        rt_sky_sun_irradiance(&sp, E);
        if (!(E[0] + E[1] + E[2] > 0)) return 0;
        rt_sky_sun_dir(&sp, d);
        sp_v3 w = sp_m3_apply(sp_m3_rot_y((float)l->rotation_deg * SP_DEG2RAD), sp_v3_make(d[0], d[1], d[2]));
        rt_light_desc sun;
        memset(&sun, 0, sizeof sun);
        sun.type = RT_LIGHT_DISTANT;
        sun.direction[0] = w.x; sun.direction[1] = w.y; sun.direction[2] = w.z;
        sun.half_angle_deg = RT_SKY_SUN_HALF_ANGLE_DEG;
        for (int k = 0; k < 3; k++) sun.radiance[k] = rt_light_distant_radiance(E[k] * ev, sun.half_angle_deg);
        return rt_scene_add_light(p->scene, &sun, err) < 0 ? -1 : 0;
    }
    if (l->source != SMP_LIGHT_STUDIO) return 0;
    sc_studio st;
    memset(&st, 0, sizeof st);
    st.count = l->area_count;
    for (int k = 0; k < st.count && k < SC_STUDIO_MAX; k++) {
        sc_area *a = &st.light[k];
        a->sphere = l->area_sphere[k] != 0.0f;
        a->size_m = l->area_size_m[k];
        a->distance_m = l->area_distance_m[k];
        a->elevation_deg = l->area_elevation_deg[k];
        a->azimuth_deg = l->area_azimuth_deg[k];
        a->kelvin = l->area_kelvin[k];
        a->intensity = l->area_intensity[k] * ev;
    }
    memcpy(st.backdrop_color, l->area_backdrop_color, sizeof st.backdrop_color);
    float c[3], fh;
    sc_face_frame(p->head, c, &fh);
    return sc_studio_add(p->scene, &st, c, p->res.cam_pos, err);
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
    if (sc_builder_add(p->builder, p->scene, &d, err) || add_light_sources(p, s, err) ||
        rt_scene_commit(p->scene, err))
        return -1;
    if (!p->scene_bare) return 0;
    /* the same head without strands, one diffuse material (labels and template coordinates) */
    rt_scene_clear(p->scene_bare);
    rt_material bm = rt_material_default(RT_MAT_DIFFUSE);
    int bid = rt_scene_add_material(p->scene_bare, &bm, err);
    if (bid < 0 || sc_builder_add_again(p->builder, p->scene_bare, bid, err) || rt_scene_commit(p->scene_bare, err))
        return -1;
    return 0;
}
