/* pipeline_scene: the build-scene stage (see pipeline_stages.h), and the head's materials and
 * strands as scene pieces (pl_add_materials, pl_add_strands, also used by `sphear-gen
 * appearance` and `hair`).
 *
 * The camera is framed from the posed landmarks: it orbits the face centre at the sample's
 * camera yaw/pitch and looks at it, rolled about its axis, at the distance where the face
 * (forehead point 10 to chin point 152) spans camera.face_fill of the image height (or at
 * camera.distance_m). The hair's level of detail follows the face's size on screen. */
#include "pipeline_stages.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sp_math.h"

#define LOD_K 0.5f
#define PL_HAIR_BASIS RT_CURVE_LINEAR

/* ---- materials ------------------------------------------------------------------------- */

static rt_texture *tex_of(const ap_image *im)
{
    return im->data ? rt_texture_new(im->w, im->h, im->channels, im->data, RT_WRAP_REPEAT, 0) : NULL;
}

int pl_add_materials(rt_scene *scene, const hm_head *h, const ap_maps *m, int ids[PL_MAT_COUNT],
                     sp_err *err)
{
    rt_material mt[PL_MAT_COUNT];
    rt_texture *tx[16];
    int nt = 0;
    for (int t = 0; t < 2; t++) {
        rt_material *k = &mt[t == 0 ? PL_MAT_FACE : PL_MAT_HEAD];
        *k = rt_material_default(RT_MAT_SKIN);
        k->albedo[0] = k->albedo[1] = k->albedo[2] = 1.0f;
        k->roughness = 1.0f; /* the map holds absolute roughness */
        k->albedo_tex = tx[nt++] = tex_of(&m->albedo[t]);
        k->normal_tex = tx[nt++] = tex_of(&m->normal[t]);
        k->roughness_tex = tx[nt++] = tex_of(&m->roughness[t]);
    }
    mt[PL_MAT_SOCKET] = rt_material_default(RT_MAT_SKIN);
    for (int c = 0; c < 3; c++) mt[PL_MAT_SOCKET].albedo[c] = 0.35f * m->skin_mean_albedo[c];
    mt[PL_MAT_MOUTH] = rt_material_default(RT_MAT_WET);
    mt[PL_MAT_MOUTH].albedo[0] = 0.10f;
    mt[PL_MAT_MOUTH].albedo[1] = 0.012f;
    mt[PL_MAT_MOUTH].albedo[2] = 0.014f;
    mt[PL_MAT_GUMS] = rt_material_default(RT_MAT_WET);
    mt[PL_MAT_GUMS].albedo[0] = mt[PL_MAT_GUMS].albedo[1] = mt[PL_MAT_GUMS].albedo[2] = 1.0f;
    mt[PL_MAT_GUMS].roughness = 1.0f;
    mt[PL_MAT_GUMS].albedo_tex = tx[nt++] = tex_of(&m->albedo[AP_TILE_MOUTH]);
    mt[PL_MAT_GUMS].roughness_tex = tx[nt++] = tex_of(&m->roughness[AP_TILE_MOUTH]);
    mt[PL_MAT_TEETH] = rt_material_default(RT_MAT_TEETH);
    mt[PL_MAT_TEETH].albedo[0] = mt[PL_MAT_TEETH].albedo[1] = mt[PL_MAT_TEETH].albedo[2] = 1.0f;
    mt[PL_MAT_TEETH].roughness = 1.0f;
    mt[PL_MAT_TEETH].albedo_tex = tx[nt++] = tex_of(&m->albedo[AP_TILE_TEETH]);
    mt[PL_MAT_TEETH].roughness_tex = tx[nt++] = tex_of(&m->roughness[AP_TILE_TEETH]);
    memcpy(mt[PL_MAT_TEETH].tint, m->teeth[8].edge_tint, sizeof mt[PL_MAT_TEETH].tint);
    mt[PL_MAT_TEETH].tint_strength = m->teeth[8].translucency;
    mt[PL_MAT_CORNEA] = rt_material_default(RT_MAT_DIELECTRIC);
    mt[PL_MAT_CORNEA].flags |= RT_MATF_AOV_TRANSPARENT;
    mt[PL_MAT_TEAR] = rt_material_default(RT_MAT_DIELECTRIC);
    mt[PL_MAT_TEAR].flags |= RT_MATF_AOV_TRANSPARENT | RT_MATF_THIN;
    rt_texture *eye = tx[nt++] = tex_of(&m->albedo[AP_TILE_EYE]);
    for (int e = 0; e < 2; e++) {
        rt_material *em = &mt[e == HM_EYE_RIGHT ? PL_MAT_EYE_R : PL_MAT_EYE_L];
        *em = rt_material_default(RT_MAT_EYE);
        memcpy(em->eye_center, h->eye_centre[e], sizeof em->eye_center);
        memcpy(em->eye_axis, h->gaze_dir[e], sizeof em->eye_axis);
        em->iris_angle = m->iris_angle;
        em->pupil_angle = m->pupil_angle;
        memcpy(em->iris_color, m->iris_color, sizeof em->iris_color);
        memcpy(em->sclera_color, m->sclera_color, sizeof em->sclera_color);
        em->albedo_tex = eye;
    }
    int rc = 0;
    for (int i = 0; i < PL_MAT_COUNT && rc == 0; i++) {
        ids[i] = rt_scene_add_material(scene, &mt[i], err);
        if (ids[i] < 0) rc = -1;
    }
    for (int i = 0; i < nt; i++) rt_texture_free(tx[i]);
    return rc;
}

int pl_part_material(int part, const int ids[PL_MAT_COUNT])
{
    if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH) return ids[PL_MAT_TEETH];
    switch (part) {
    case HM_PART_FACE: return ids[PL_MAT_FACE];
    case HM_PART_HEAD_NECK: return ids[PL_MAT_HEAD];
    case HM_PART_EYE_SOCKET_LEFT: case HM_PART_EYE_SOCKET_RIGHT: return ids[PL_MAT_SOCKET];
    case HM_PART_MOUTH_SOCKET: return ids[PL_MAT_MOUTH];
    case HM_PART_GUMS_TONGUE: return ids[PL_MAT_GUMS];
    case HM_PART_CORNEA_LEFT: case HM_PART_CORNEA_RIGHT: return ids[PL_MAT_CORNEA];
    case HM_PART_EYEBALL_RIGHT: return ids[PL_MAT_EYE_R];
    case HM_PART_EYEBALL_LEFT: return ids[PL_MAT_EYE_L];
    case HM_PART_LACRIMAL_LEFT: case HM_PART_LACRIMAL_RIGHT: return ids[PL_MAT_TEAR];
    default: return -1; /* not rendered (ICT's eyelash strips: lashes are strands) */
    }
}

/* ---- camera ---------------------------------------------------------------------------- */

static void frame_camera(const pl_pipeline *p, const smp_sample *s, rt_camera *cam, float cam_pos[3])
{
    const hm_head *h = p->head;
    const smp_camera *sc = &s->camera;
    int w = s->image.width, hh = s->image.height;
    sp_v3 c = {0, 0, 0};
    for (int i = 0; i < 468; i++)
        c = sp_v3_add(c, sp_v3_make(h->lm3d[3 * i], h->lm3d[3 * i + 1], h->lm3d[3 * i + 2]));
    c = sp_v3_scale(c, 1.0f / 468.0f);
    sp_v3 top = sp_v3_make(h->lm3d[3 * 10], h->lm3d[3 * 10 + 1], h->lm3d[3 * 10 + 2]);
    sp_v3 chin = sp_v3_make(h->lm3d[3 * 152], h->lm3d[3 * 152 + 1], h->lm3d[3 * 152 + 2]);
    float face_h = sp_v3_len(sp_v3_sub(top, chin));

    float fov = (float)sc->fov_deg * SP_DEG2RAD;
    float fy = 0.5f * (float)hh / tanf(0.5f * fov);
    float d;
    if (sc->framing == SMP_FRAMING_FACE_FILL)
        d = face_h * fy / ((float)sc->face_fill * (float)hh);
    else
        d = (float)sc->distance_m;

    float yaw = (float)sc->yaw_deg * SP_DEG2RAD;
    float pitch = (float)sc->pitch_deg * SP_DEG2RAD;
    float roll = (float)sc->roll_deg * SP_DEG2RAD;
    sp_v3 dir = sp_v3_make(sinf(yaw) * cosf(pitch), sinf(pitch), cosf(yaw) * cosf(pitch));
    sp_v3 pos = sp_v3_add(c, sp_v3_scale(dir, d));
    sp_v3 zc = sp_v3_scale(dir, -1.0f);
    sp_v3 xc = sp_v3_norm(sp_v3_cross(zc, sp_v3_make(0, 1, 0)));
    sp_v3 yc = sp_v3_cross(zc, xc);
    /* roll: rotate the image axes about the optical axis */
    sp_v3 xr = sp_v3_add(sp_v3_scale(xc, cosf(roll)), sp_v3_scale(yc, sinf(roll)));
    sp_v3 yr = sp_v3_sub(sp_v3_scale(yc, cosf(roll)), sp_v3_scale(xc, sinf(roll)));

    cam->width = w;
    cam->height = hh;
    cam->fx = cam->fy = fy;
    cam->cx = 0.5f * (float)w + sc->principal_offset_px[0];
    cam->cy = 0.5f * (float)hh + sc->principal_offset_px[1];
    sp_v3 rows[3] = {xr, yr, zc};
    for (int i = 0; i < 3; i++) {
        cam->R[i][0] = rows[i].x;
        cam->R[i][1] = rows[i].y;
        cam->R[i][2] = rows[i].z;
        cam->t[i] = -sp_v3_dot(rows[i], pos);
    }
    cam_pos[0] = pos.x;
    cam_pos[1] = pos.y;
    cam_pos[2] = pos.z;
}

/* ---- hair ---------------------------------------------------------------------------- */

int pl_add_strands(rt_scene *scene, const hr_strands *hs, int flat, enum rt_curve_basis basis,
                   sp_err *err)
{
    if (hs->nstrands == 0) return 0;
    enum { MAXBIN = 64 };
    int bin_key[MAXBIN], bin_mat[MAXBIN], nb = 0;
    int32_t *smat = malloc(sizeof(int32_t) * (size_t)hs->nstrands);
    int32_t *spts = malloc(sizeof(int32_t) * (size_t)hs->nstrands);
    uint16_t *slab = malloc(sizeof(uint16_t) * (size_t)hs->nstrands);
    float *pts = malloc(sizeof(float) * 4 * (size_t)hs->npoints);
    int rc = 0;
    if (!smat || !spts || !slab || !pts) rc = sp_err_set(err, "hair: out of memory");
    for (int i = 0; i < hs->nstrands && !rc; i++) {
        float eu = hs->melanin[2 * i], ph = hs->melanin[2 * i + 1];
        int ke = (int)floorf(logf(eu + 0.02f) * 6.f + 0.5f), kp = (int)floorf(ph * 6.f + 0.5f);
        int key = (ke + 64) * 64 + kp, b;
        for (b = 0; b < nb && bin_key[b] != key; b++) {}
        if (b == nb) {
            if (nb == MAXBIN) {
                b = nb - 1;
            } else {
                rt_material m = rt_material_default(RT_MAT_HAIR);
                m.eumelanin = fmaxf(0.f, expf((float)ke / 6.f) - 0.02f);
                m.pheomelanin = (float)kp / 6.f;
                bin_mat[nb] = rt_scene_add_material(scene, &m, err);
                if (bin_mat[nb] < 0) { rc = -1; break; }
                bin_key[nb++] = key;
            }
        }
        smat[i] = bin_mat[b];
        spts[i] = hs->count[i];
        slab[i] = hs->label[i];
    }
    if (!rc) {
        for (long q = 0; q < hs->npoints; q++) {
            memcpy(pts + 4 * q, hs->xyz + 3 * q, sizeof(float) * 3);
            pts[4 * q + 3] = hs->radius[q];
        }
        rt_curves_desc cd = {0};
        cd.num_strands = hs->nstrands;
        cd.strand_points = spts;
        cd.points = pts;
        cd.strand_material = smat;
        cd.strand_label = slab;
        cd.shape = flat ? RT_CURVE_FLAT : RT_CURVE_ROUND;
        cd.basis = basis;
        if (rt_scene_add_curves(scene, &cd, err) < 0) rc = -1;
    }
    free(smat);
    free(spts);
    free(slab);
    free(pts);
    return rc;
}

/* ---- the stage ------------------------------------------------------------------------- */

/* The head mesh minus dropped teeth and unrendered parts, with a material per part. */
static int add_head(pl_pipeline *p, sp_err *err)
{
    const hm_head *h = p->head;
    const pl_result *res = &p->res;
    int ids[PL_MAT_COUNT];
    if (pl_add_materials(p->scene, h, &p->maps, ids, err)) return -1;
    int nk = 0;
    for (int t = 0; t < h->ntris; t++) {
        int part = h->tri_part[t];
        if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH &&
            res->missing_teeth[part - HM_PART_TOOTH0])
            continue;
        int mat = pl_part_material(part, ids);
        if (mat < 0) continue;
        memcpy(p->tris_kept + 3 * nk, h->tris + 3 * t, 3 * sizeof(uint32_t));
        p->tri_mat[nk] = mat;
        p->label_kept[nk] = p->tri_label16[t];
        nk++;
    }
    p->nkept = nk;
    rt_mesh_desc *md = &p->mesh;
    memset(md, 0, sizeof *md);
    md->num_vertices = h->nverts;
    md->num_triangles = nk;
    md->positions = h->pos;
    md->normals = h->nrm;
    md->uvs = h->uv;
    md->attrib = h->tmpl;
    md->triangles = p->tris_kept;
    md->tri_material = p->tri_mat;
    md->tri_label = p->label_kept;
    return rt_scene_add_mesh(p->scene, md, err) < 0 ? -1 : 0;
}

/* Level of detail: strands in proportion to the head's area on screen (a 140-pixel face keeps
 * ~10k scalp strands), each widened so coverage is kept. */
static int add_hair(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    pl_result *res = &p->res;
    const hm_head *h = p->head;
    float u0, v0, u1, v1, z;
    rt_camera_project(&res->cam, h->lm3d + 3 * 10, &u0, &v0, &z);
    rt_camera_project(&res->cam, h->lm3d + 3 * 152, &u1, &v1, &z);
    float face_px = hypotf(u1 - u0, v1 - v0);
    long budget = (long)(LOD_K * face_px * face_px);
    if (budget < 2000) budget = 2000;
    hr_strands_free(&p->strands_lod);
    if (hr_strands_lod(&p->strands, budget, s->hair.p.seed, &p->strands_lod, err) ||
        pl_add_strands(p->scene, &p->strands_lod, 1, PL_HAIR_BASIS, err))
        return -1;
    res->nstrands = p->strands_lod.nstrands;
    return 0;
}

/* The same head without strands, one diffuse material (labels and template coordinates). */
static int add_bare(pl_pipeline *p, sp_err *err)
{
    rt_scene_clear(p->scene_bare);
    rt_material bm = rt_material_default(RT_MAT_DIFFUSE);
    int bid = rt_scene_add_material(p->scene_bare, &bm, err);
    for (int t = 0; t < p->nkept && bid >= 0; t++) p->tri_mat[t] = bid;
    if (bid < 0 || rt_scene_add_mesh(p->scene_bare, &p->mesh, err) < 0 || rt_scene_commit(p->scene_bare, err))
        return -1;
    return 0;
}

int pl_stage_scene(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    pl_result *res = &p->res;
    frame_camera(p, s, &res->cam, res->cam_pos);
    rt_scene_clear(p->scene);
    if (add_head(p, err) || add_hair(p, s, err) || rt_scene_commit(p->scene, err)) return -1;
    return p->scene_bare ? add_bare(p, err) : 0;
}
