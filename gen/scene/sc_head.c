/* sc_head: the head's material presets, the part filter and the mesh descriptor; see sc_head.h.
 *
 * The presets hold the head's names and numbers (which part is wet, which refracts, how dark a
 * socket is) as parameter sets of the renderer's generic BSDFs (LAYERED, DIELECTRIC, DIFFUSE):
 * render/ knows no heads. The maps version is what the dataset renders; the
 * plain version is the look of `sphear-gen hair render`, where the hair is the subject.
 * The builder keeps the kept-triangle arrays between calls (a head's triangle count is fixed
 * per model, so after the first sample nothing is allocated) and the last descriptor, so a
 * second scene (the labels-only bare head of outputs.mask_behind_hair) gets the very same
 * triangles. */
#include "sc_head.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sc_hair.h"

struct sc_builder {
    uint32_t *tris; /* [3*cap] */
    int32_t *mat;   /* [cap] */
    uint16_t *label;
    int cap;
    rt_mesh_desc md; /* the last head added */
    int mesh_id;
};

static rt_texture *tex_of(const ap_image *im, int *bad, sp_err *err)
{
    if (!im->data) return NULL;
    rt_texture *t = rt_texture_new(im->w, im->h, im->channels, im->data, RT_WRAP_REPEAT, 0, err);
    if (!t) *bad = 1;
    return t;
}

/* Skin: a Lambert base with a red grazing tint (the cheap look of light that travelled under
 * the skin at the terminator) under two GGX lobes, from measurements (Weyrich et al. 2006,
 * d'Eon & Luebke 2007): F0 = 0.028 (ior 1.4); weight 0.85 on the main lobe, alpha = 0.34
 * (roughness 0.58; with maps: the face map's value, sharper on the oily T-zone, broader on the
 * cheeks, ap_maps.c), weight 0.15 on a broad lobe, alpha 0.6 (roughness 0.775). The old preset
 * (main alpha ~0.25-0.3 plus 15% at alpha 0.09) read as a wet mannequin. */
static rt_material mat_skin(void)
{
    rt_material k = rt_material_default(RT_MAT_LAYERED);
    k.albedo[0] = 0.70f;
    k.albedo[1] = 0.48f;
    k.albedo[2] = 0.38f;
    k.roughness = 0.58f;
    k.roughness2 = 0.775f;
    k.lobe_mix = 0.15f;
    k.ior = 1.4f;
    k.grazing_tint[0] = 1.0f;
    k.grazing_tint[1] = 0.45f;
    k.grazing_tint[2] = 0.35f;
    k.grazing_strength = 0.6f;
    return k;
}

/* Wet tissue (mouth, gums, tongue): one sharp lobe over a Lambert base. */
static rt_material mat_wet(void)
{
    rt_material k = rt_material_default(RT_MAT_LAYERED);
    k.albedo[0] = 0.60f;
    k.albedo[1] = 0.25f;
    k.albedo[2] = 0.25f;
    k.roughness = 0.2f;
    k.ior = 1.37f;
    return k;
}

/* Enamel: one lobe at the IOR of enamel, blue-grey translucent edges. */
static rt_material mat_teeth(void)
{
    rt_material k = rt_material_default(RT_MAT_LAYERED);
    k.albedo[0] = 0.85f;
    k.albedo[1] = 0.82f;
    k.albedo[2] = 0.72f;
    k.roughness = 0.35f;
    k.ior = 1.54f;
    k.grazing_tint[0] = 0.75f;
    k.grazing_tint[1] = 0.80f;
    k.grazing_tint[2] = 0.95f;
    k.grazing_strength = 0.4f;
    return k;
}

/* The look of the hair renders: one skin colour, plain sclera-coloured eyeballs, no tear film. */
static int plain_materials(rt_scene *scene, int ids[SC_MAT_COUNT], sp_err *err)
{
    enum { P_SKIN, P_SOCKET, P_MOUTH, P_TEETH, P_CORNEA, P_EYE_R, P_EYE_L, P_COUNT };
    rt_material m[P_COUNT];
    m[P_SKIN] = mat_skin();
    m[P_SKIN].albedo[0] = 0.56f;
    m[P_SKIN].albedo[1] = 0.38f;
    m[P_SKIN].albedo[2] = 0.30f;
    m[P_SOCKET] = m[P_SKIN];
    for (int k = 0; k < 3; k++) m[P_SOCKET].albedo[k] = m[P_SKIN].albedo[k] * 0.35f;
    m[P_MOUTH] = mat_wet();
    m[P_MOUTH].albedo[0] = 0.1f;
    m[P_MOUTH].albedo[1] = 0.015f;
    m[P_MOUTH].albedo[2] = 0.015f;
    m[P_TEETH] = mat_teeth();
    m[P_CORNEA] = rt_material_default(RT_MAT_DIELECTRIC);
    m[P_CORNEA].flags |= RT_MATF_AOV_TRANSPARENT;
    for (int e = 0; e < 2; e++) {
        rt_material *em = &m[e == HM_EYE_RIGHT ? P_EYE_R : P_EYE_L];
        *em = rt_material_default(RT_MAT_DIFFUSE);
        em->albedo[0] = 0.8f;
        em->albedo[1] = 0.75f;
        em->albedo[2] = 0.7f;
    }
    int id[P_COUNT];
    for (int i = 0; i < P_COUNT; i++)
        if ((id[i] = rt_scene_add_material(scene, &m[i], err)) < 0) return -1;
    ids[SC_MAT_FACE] = ids[SC_MAT_HEAD] = id[P_SKIN];
    ids[SC_MAT_SOCKET] = id[P_SOCKET];
    ids[SC_MAT_MOUTH] = ids[SC_MAT_GUMS] = id[P_MOUTH];
    ids[SC_MAT_TEETH] = id[P_TEETH];
    ids[SC_MAT_CORNEA] = id[P_CORNEA];
    ids[SC_MAT_EYE_R] = id[P_EYE_R];
    ids[SC_MAT_EYE_L] = id[P_EYE_L];
    ids[SC_MAT_TEAR] = -1;
    return 0;
}

/* The grazing tint of a person's skin from the spectral model's mean albedo a (issue 18; the
 * cheap stand-in for subsurface scattering, not a diffusion profile: it only recolours and
 * darkens the base towards grazing light or view). Light that comes out near the terminator
 * has scattered more often inside the same tissue, so its colour is the albedo's chromaticity
 * raised to a power: tint_c = (a_c / max a)^SC_SKIN_TINT_POW. The power 1.8 gives about the old
 * fixed tint (1, 0.45, 0.35) for a type II albedo (1, 0.48, 0.26); each person's tint follows
 * the hue of their own skin (type I (1, 0.54, 0.39), type V (1, 0.40, 0.18)). */
#define SC_SKIN_TINT_POW 1.8f
static void skin_tint(const float a[3], float tint[3])
{
    float mx = a[0] > a[1] ? a[0] : a[1];
    if (a[2] > mx) mx = a[2];
    for (int c = 0; c < 3; c++) tint[c] = mx > 0 ? powf(a[c] / mx, SC_SKIN_TINT_POW) : 1.0f;
}

int sc_head_materials(rt_scene *scene, const ap_maps *m, int ids[SC_MAT_COUNT], sp_err *err)
{
    if (!m) return plain_materials(scene, ids, err);
    rt_material mt[SC_MAT_COUNT];
    rt_texture *tx[16];
    int nt = 0, bad = 0;
    for (int t = 0; t < 2; t++) {
        rt_material *k = &mt[t == 0 ? SC_MAT_FACE : SC_MAT_HEAD];
        *k = mat_skin();
        k->albedo[0] = k->albedo[1] = k->albedo[2] = 1.0f;
        k->roughness = 1.0f; /* the map holds absolute roughness */
        skin_tint(m->skin_mean_albedo, k->grazing_tint);
        k->albedo_tex = tx[nt++] = tex_of(&m->albedo[t], &bad, err);
        k->normal_tex = tx[nt++] = tex_of(&m->normal[t], &bad, err);
        k->roughness_tex = tx[nt++] = tex_of(&m->roughness[t], &bad, err);
    }
    mt[SC_MAT_SOCKET] = mat_skin();
    for (int c = 0; c < 3; c++) mt[SC_MAT_SOCKET].albedo[c] = 0.35f * m->skin_mean_albedo[c];
    mt[SC_MAT_MOUTH] = mat_wet();
    mt[SC_MAT_MOUTH].albedo[0] = 0.10f;
    mt[SC_MAT_MOUTH].albedo[1] = 0.012f;
    mt[SC_MAT_MOUTH].albedo[2] = 0.014f;
    mt[SC_MAT_GUMS] = mat_wet();
    mt[SC_MAT_GUMS].albedo[0] = mt[SC_MAT_GUMS].albedo[1] = mt[SC_MAT_GUMS].albedo[2] = 1.0f;
    mt[SC_MAT_GUMS].roughness = 1.0f;
    mt[SC_MAT_GUMS].albedo_tex = tx[nt++] = tex_of(&m->albedo[AP_TILE_MOUTH], &bad, err);
    mt[SC_MAT_GUMS].roughness_tex = tx[nt++] = tex_of(&m->roughness[AP_TILE_MOUTH], &bad, err);
    mt[SC_MAT_TEETH] = mat_teeth();
    mt[SC_MAT_TEETH].albedo[0] = mt[SC_MAT_TEETH].albedo[1] = mt[SC_MAT_TEETH].albedo[2] = 1.0f;
    mt[SC_MAT_TEETH].roughness = 1.0f;
    mt[SC_MAT_TEETH].albedo_tex = tx[nt++] = tex_of(&m->albedo[AP_TILE_TEETH], &bad, err);
    mt[SC_MAT_TEETH].roughness_tex = tx[nt++] = tex_of(&m->roughness[AP_TILE_TEETH], &bad, err);
    memcpy(mt[SC_MAT_TEETH].grazing_tint, m->teeth[8].edge_tint, sizeof mt[SC_MAT_TEETH].grazing_tint);
    mt[SC_MAT_TEETH].grazing_strength = m->teeth[8].translucency;
    mt[SC_MAT_CORNEA] = rt_material_default(RT_MAT_DIELECTRIC);
    mt[SC_MAT_CORNEA].flags |= RT_MATF_AOV_TRANSPARENT;
    mt[SC_MAT_TEAR] = rt_material_default(RT_MAT_DIELECTRIC);
    mt[SC_MAT_TEAR].flags |= RT_MATF_AOV_TRANSPARENT | RT_MATF_THIN;
    rt_texture *eye = tx[nt++] = tex_of(&m->albedo[AP_TILE_EYE], &bad, err);
    for (int e = 0; e < 2; e++) {
        /* the inner eyeball: Lambert under the cornea, albedo 0.8 x the eye tile (iris, pupil and
         * sclera painted by the appearance maps) */
        rt_material *em = &mt[e == HM_EYE_RIGHT ? SC_MAT_EYE_R : SC_MAT_EYE_L];
        *em = rt_material_default(RT_MAT_DIFFUSE);
        em->albedo_tex = eye;
    }
    int rc = bad ? -1 : 0;
    for (int i = 0; i < SC_MAT_COUNT && rc == 0; i++) {
        ids[i] = rt_scene_add_material(scene, &mt[i], err);
        if (ids[i] < 0) rc = -1;
    }
    for (int i = 0; i < nt; i++) rt_texture_free(tx[i]);
    return rc;
}

int sc_part_material(int part, const int ids[SC_MAT_COUNT])
{
    if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH) return ids[SC_MAT_TEETH];
    switch (part) {
    case HM_PART_FACE: return ids[SC_MAT_FACE];
    case HM_PART_HEAD_NECK: return ids[SC_MAT_HEAD];
    case HM_PART_EYE_SOCKET_LEFT: case HM_PART_EYE_SOCKET_RIGHT: return ids[SC_MAT_SOCKET];
    case HM_PART_MOUTH_SOCKET: return ids[SC_MAT_MOUTH];
    case HM_PART_GUMS_TONGUE: return ids[SC_MAT_GUMS];
    case HM_PART_CORNEA_LEFT: case HM_PART_CORNEA_RIGHT: return ids[SC_MAT_CORNEA];
    case HM_PART_EYEBALL_RIGHT: return ids[SC_MAT_EYE_R];
    case HM_PART_EYEBALL_LEFT: return ids[SC_MAT_EYE_L];
    case HM_PART_LACRIMAL_LEFT: case HM_PART_LACRIMAL_RIGHT: return ids[SC_MAT_TEAR];
    default: return -1; /* not rendered (ICT's eyelash strips: lashes are strands) */
    }
}

void sc_teeth_missing_of_maps(const ap_maps *maps, uint8_t missing[HM_N_TEETH])
{
    for (int k = 0; k < HM_N_TEETH; k++) missing[k] = k < AP_N_TEETH && maps->teeth[k].missing ? 1 : 0;
}

sc_builder *sc_builder_new(void)
{
    sc_builder *b = calloc(1, sizeof(sc_builder));
    if (b) b->mesh_id = -1;
    return b;
}

void sc_builder_free(sc_builder *b)
{
    if (!b) return;
    free(b->tris);
    free(b->mat);
    free(b->label);
    free(b);
}

static int reserve(sc_builder *b, int n, sp_err *err)
{
    if (n <= b->cap) return 0;
    uint32_t *t = realloc(b->tris, sizeof *t * 3 * (size_t)n);
    if (t) b->tris = t;
    int32_t *m = realloc(b->mat, sizeof *m * (size_t)n);
    if (m) b->mat = m;
    uint16_t *l = realloc(b->label, sizeof *l * (size_t)n);
    if (l) b->label = l;
    if (!t || !m || !l) return sp_err_set(err, "scene: out of memory (%d triangles)", n);
    b->cap = n;
    return 0;
}

int sc_builder_add(sc_builder *b, rt_scene *scene, const sc_head_desc *d, sp_err *err)
{
    const hm_head *h = d->head;
    memset(&b->md, 0, sizeof b->md);
    b->mesh_id = -1;
    int ids[SC_MAT_COUNT];
    if (reserve(b, h->ntris, err) || sc_head_materials(scene, d->maps, ids, err)) return -1;
    int nk = 0;
    for (int t = 0; t < h->ntris; t++) {
        int part = h->tri_part[t];
        if (d->missing_teeth && part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH &&
            d->missing_teeth[part - HM_PART_TOOTH0])
            continue;
        int mat = sc_part_material(part, ids);
        if (mat < 0) continue;
        memcpy(b->tris + 3 * nk, h->tris + 3 * t, 3 * sizeof(uint32_t));
        b->mat[nk] = mat;
        b->label[nk] = h->tri_label[t];
        nk++;
    }
    rt_mesh_desc *md = &b->md;
    md->num_vertices = h->nverts;
    md->num_triangles = nk;
    md->positions = h->pos;
    md->normals = h->nrm;
    md->uvs = h->uv;
    md->attrib = h->tmpl;
    md->triangles = b->tris;
    md->tri_material = b->mat;
    md->tri_label = b->label;
    if ((b->mesh_id = rt_scene_add_mesh(scene, md, err)) < 0) return -1;
    if (d->strands && d->strands->nstrands > 0 &&
        sc_add_strands(scene, d->strands, d->flat_strands, d->strand_basis, err) < 0)
        return -1;
    return 0;
}

int sc_builder_add_again(sc_builder *b, rt_scene *scene, int material, sp_err *err)
{
    if (!b->md.positions) return sp_err_set(err, "scene: no head added yet");
    for (int t = 0; t < b->md.num_triangles; t++) b->mat[t] = material;
    return rt_scene_add_mesh(scene, &b->md, err) < 0 ? -1 : 0;
}

int sc_builder_triangles(const sc_builder *b) { return b->md.num_triangles; }
int sc_builder_mesh_id(const sc_builder *b) { return b->mesh_id; }

int sc_add_head(rt_scene *scene, const sc_head_desc *d, sp_err *err)
{
    sc_builder *b = sc_builder_new();
    if (!b) return sp_err_set(err, "scene: out of memory");
    int rc = sc_builder_add(b, scene, d, err);
    sc_builder_free(b);
    return rc;
}
