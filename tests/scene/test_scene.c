/* test_scene: a head with appearance maps, dropped teeth and generated hair through gen/scene.
 *
 * 1. Labels per part: for every kept triangle whose centroid is the visible surface of its
 *    pixel (the exact centre-ray depth equals the centroid's depth), the pixel shows a label of
 *    the triangle's part; the eyeballs are seen through the cornea; skin, nose, both irises,
 *    teeth, scalp hair and brow hair all show, the tear line does not; no teeth pixel belongs
 *    to a dropped tooth. The cornea and tear film are transparent for labels and depth: the
 *    planes equal those of the head built without them, and differ from those of the head with
 *    them opaque.
 * 2. One way: the scene built once in a fresh scene (as the previews do) and built again in a
 *    scene that held another sample and was cleared, with a builder that served that sample
 *    (as the dataset does), render to the same bytes in every plane.
 * Needs the model file ($SPHEAR_MODEL, from the model.build fixture); skips (77) without it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ap.h"
#include "hm.h"
#include "hr_gen.h"
#include "hr_hm.h"
#include "hr_scalp.h"
#include "rt.h"
#include "sc_camera.h"
#include "sc_hair.h"
#include "sc_head.h"
#include "sc_surface.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_test.h"
#include "tooth_of.h"

enum { S = 160 };

typedef struct world {
    hm_model *model;
    hm_head *h0, *h;
    ap_raster *raster;
    rt_device *dev;
    rt_env *env;
    rt_camera cam;
    rt_settings st;
} world;

static int is_dropped_tooth(int part, const uint8_t *drop)
{
    int k = part - HM_PART_TOOTH0;
    return drop && k >= 0 && k < HM_N_TEETH && drop[k];
}

static int render(world *w, const rt_scene_opts *so, const sc_head_desc *d, sc_builder *b, const sc_head_desc *before,
                  rt_frame *fr, sp_err *err)
{
    rt_scene *sc = rt_scene_new(w->dev, so, err);
    if (!sc) return -1;
    int rc = -1;
    if (before) { /* another sample first, then clear: the dataset's per-sample reuse */
        if (sc_builder_add(b, sc, before, err) || rt_scene_commit(sc, err)) goto done;
        rt_scene_clear(sc);
    }
    if ((b ? sc_builder_add(b, sc, d, err) : sc_add_head(sc, d, err)) || rt_scene_commit(sc, err)) goto done;
    rc = rt_render(sc, &w->cam, w->env, &w->st, fr, err);
done:
    rt_scene_free(sc);
    return rc;
}

/* A reference scene built by hand from sc_head_materials: the cornea and tear film left out
 * (opaque_shells 0) or drawn with an opaque diffuse material (1). */
static int build_ref(rt_scene *sc, const sc_head_desc *d, int opaque_shells, sp_err *err)
{
    const hm_head *h = d->head;
    int ids[SC_MAT_COUNT];
    if (sc_head_materials(sc, d->maps, ids, err)) return -1;
    int shell = -1;
    if (opaque_shells) {
        rt_material dm = rt_material_default(RT_MAT_DIFFUSE);
        if ((shell = rt_scene_add_material(sc, &dm, err)) < 0) return -1;
    }
    ids[SC_MAT_CORNEA] = ids[SC_MAT_TEAR] = shell;
    uint32_t *tris = malloc(sizeof(uint32_t) * 3 * (size_t)h->ntris);
    int32_t *mat = malloc(sizeof(int32_t) * (size_t)h->ntris);
    uint16_t *lab = malloc(sizeof(uint16_t) * (size_t)h->ntris);
    int nk = 0, rc = -1;
    if (!tris || !mat || !lab) { sp_err_set(err, "oom"); goto done; }
    for (int t = 0; t < h->ntris; t++) {
        int id = sc_part_material(h->tri_part[t], ids);
        if (id < 0 || is_dropped_tooth(h->tri_part[t], d->missing_teeth)) continue;
        memcpy(tris + 3 * nk, h->tris + 3 * t, sizeof(uint32_t) * 3);
        mat[nk] = id;
        lab[nk++] = h->tri_label[t];
    }
    rt_mesh_desc md = {0};
    md.num_vertices = h->nverts;
    md.num_triangles = nk;
    md.positions = h->pos;
    md.normals = h->nrm;
    md.uvs = h->uv;
    md.attrib = h->tmpl;
    md.triangles = tris;
    md.tri_material = mat;
    md.tri_label = lab;
    if (rt_scene_add_mesh(sc, &md, err) < 0 || sc_add_strands(sc, d->strands, d->flat_strands, d->strand_basis, err) < 0)
        goto done;
    rc = 0;
done:
    free(tris);
    free(mat);
    free(lab);
    return rc;
}

static int render_ref(world *w, const sc_head_desc *d, int opaque_shells, rt_frame *fr, sp_err *err)
{
    rt_scene_opts so = {RT_BUILD_MEDIUM, 1, 0};
    rt_scene *sc = rt_scene_new(w->dev, &so, err);
    if (!sc) return -1;
    int rc = build_ref(sc, d, opaque_shells, err) || rt_scene_commit(sc, err) || rt_render(sc, &w->cam, w->env, &w->st, fr, err) ? -1 : 0;
    rt_scene_free(sc);
    return rc;
}

/* Every visible kept triangle shows a label of its part (parts like the eyeball carry several:
 * sclera, iris, pupil); dropped teeth and the lash strips show nowhere. */
static void check_parts(const world *w, const rt_frame *fr, const uint8_t *drop)
{
    const hm_head *h = w->h;
    static unsigned char part_has[HM_PART_COUNT][SP_LABEL_COUNT];
    memset(part_has, 0, sizeof part_has);
    for (int t = 0; t < h->ntris; t++)
        if (h->tri_label[t] < SP_LABEL_COUNT) part_has[h->tri_part[t]][h->tri_label[t]] = 1;
    int vis[HM_PART_COUNT] = {0}, bad[HM_PART_COUNT] = {0};
    for (int t = 0; t < h->ntris; t++) {
        int part = h->tri_part[t];
        if (part == HM_PART_EYELASHES_LEFT || part == HM_PART_EYELASHES_RIGHT || part == HM_PART_CORNEA_LEFT ||
            part == HM_PART_CORNEA_RIGHT || part == HM_PART_LACRIMAL_LEFT || part == HM_PART_LACRIMAL_RIGHT ||
            is_dropped_tooth(part, drop))
            continue;
        float c[3] = {0, 0, 0};
        for (int k = 0; k < 3; k++)
            for (int q = 0; q < 3; q++) c[q] += h->pos[3 * h->tris[3 * t + k] + (uint32_t)q] / 3.0f;
        float u, v, z;
        if (!rt_camera_project(&w->cam, c, &u, &v, &z) || u < 0 || v < 0 || u >= S || v >= S) continue;
        size_t i = (size_t)v * S + (size_t)u;
        if (fabsf(fr->depth[i] - z) > 5e-5f) continue; /* hidden, or the pixel centre hits another surface */
        vis[part]++;
        if (fr->label[i] >= SP_LABEL_COUNT || !part_has[part][fr->label[i]]) bad[part]++;
    }
    int vt = 0, bt = 0;
    for (int k = 0; k < HM_N_TEETH; k++) {
        vt += vis[HM_PART_TOOTH0 + k];
        bt += bad[HM_PART_TOOTH0 + k];
    }
    printf("visible triangle centroids: face %d (%d off-part labels), eyeball L %d (%d) R %d (%d), teeth %d (%d)\n",
           vis[HM_PART_FACE], bad[HM_PART_FACE], vis[HM_PART_EYEBALL_LEFT], bad[HM_PART_EYEBALL_LEFT],
           vis[HM_PART_EYEBALL_RIGHT], bad[HM_PART_EYEBALL_RIGHT], vt, bt);
    CHECK(vis[HM_PART_FACE] > 200, "face not in view (%d centroids)", vis[HM_PART_FACE]);
    CHECK(vis[HM_PART_EYEBALL_LEFT] > 5 && vis[HM_PART_EYEBALL_RIGHT] > 5, "eyeballs not seen through the cornea");
    CHECK(vt > 5, "teeth not in view (%d centroids)", vt);
    /* at most 1 in 20, and 2 for small parts (18 gum centroids: a centroid on a shared edge with
     * the lip can meet the lip's pixel centre at the same depth) */
    for (int p = 0; p < HM_PART_COUNT; p++)
        CHECK(bad[p] * 20 <= vis[p] || bad[p] <= 2, "part %d: %d of %d visible centroids carry a label of another part",
              p, bad[p], vis[p]);

    /* which labels show */
    int n[SP_LABEL_COUNT] = {0};
    for (int i = 0; i < S * S; i++)
        if (fr->label[i] < SP_LABEL_COUNT) n[fr->label[i]]++;
    static const int want[] = {SP_LABEL_SKIN, SP_LABEL_NOSE, SP_LABEL_IRIS_LEFT, SP_LABEL_IRIS_RIGHT, SP_LABEL_TEETH,
                               SP_LABEL_HAIR, SP_LABEL_EYEBROW_HAIR_LEFT, SP_LABEL_EYEBROW_HAIR_RIGHT};
    for (unsigned k = 0; k < sizeof want / sizeof *want; k++)
        CHECK(n[want[k]] > 0, "label %s does not show", sp_label_name(want[k]));
    CHECK(n[SP_LABEL_TEAR_LINE] == 0, "the tear film shows in the labels (%d px)", n[SP_LABEL_TEAR_LINE]);

    /* teeth pixels: never on a dropped tooth (by the template-coordinate AOV) */
    int in_dropped = 0, teeth_px = 0;
    for (int i = 0; i < S * S; i++) {
        if (fr->label[i] != SP_LABEL_TEETH) continue;
        teeth_px++;
        int k = tooth_of(h, fr->tmpl + 3 * (size_t)i);
        if (k >= 0 && drop[k]) in_dropped++;
    }
    printf("teeth pixels %d, %d of them on a dropped tooth\n", teeth_px, in_dropped);
    CHECK(teeth_px > 20, "teeth pixels %d", teeth_px);
    CHECK(in_dropped == 0, "%d of %d teeth pixels show a dropped tooth", in_dropped, teeth_px);
}

/* The cornea and the tear film are transparent for labels and depth: the frame's label and
 * depth planes are those of the same head without them, and differ from a head where they are
 * opaque (so they are in view). */
static void check_shells(world *w, const sc_head_desc *d, const rt_frame *fa)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    rt_frame *f = rt_frame_new(S, S, &err);
    REQUIRE(f, "%s", err.msg);
    REQUIRE(render_ref(w, d, 0, f, &err) == 0, "%s", err.msg);
    int lab = 0, dep = 0, eye = 0;
    for (int i = 0; i < S * S; i++) {
        lab += fa->label[i] != f->label[i];
        dep += fabsf(fa->depth[i] - f->depth[i]) > 1e-6f;
        eye += fa->label[i] >= SP_LABEL_SCLERA_LEFT && fa->label[i] <= SP_LABEL_PUPIL_RIGHT;
    }
    printf("without cornea and tear film: %d labels, %d depths differ (%d eye pixels)\n", lab, dep, eye);
    CHECK(lab == 0 && dep == 0, "the cornea or tear film shows in the labels (%d px) or depth (%d px)", lab, dep);
    CHECK(eye > 20, "eyes not in view (%d px)", eye);
    REQUIRE(render_ref(w, d, 1, f, &err) == 0, "%s", err.msg);
    dep = 0;
    for (int i = 0; i < S * S; i++) dep += fabsf(fa->depth[i] - f->depth[i]) > 1e-6f;
    printf("with opaque cornea and tear film: %d depths differ\n", dep);
    CHECK(dep > 20, "opaque shells changed only %d depths: they are not in view", dep);
    rt_frame_free(f);
}

static int same_frames(const rt_frame *a, const rt_frame *b)
{
    size_t n = (size_t)a->width * (size_t)a->height;
    return !memcmp(a->rgb, b->rgb, 3 * n * sizeof(float)) && !memcmp(a->alpha, b->alpha, n * sizeof(float)) &&
           !memcmp(a->depth, b->depth, n * sizeof(float)) && !memcmp(a->normal, b->normal, 3 * n * sizeof(float)) &&
           !memcmp(a->tmpl, b->tmpl, 3 * n * sizeof(float)) && !memcmp(a->albedo, b->albedo, 3 * n * sizeof(float)) &&
           !memcmp(a->label, b->label, n * sizeof(uint16_t));
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    const char *mp = sp_test_env("SPHEAR_MODEL", "");
    if (!*mp || !sp_path_exists(mp)) {
        printf("SKIP: no model file at '%s' (run the model.build fixture)\n", mp);
        return 77;
    }
    world w;
    memset(&w, 0, sizeof w);
    REQUIRE(hm_model_load(mp, &w.model, &err) == 0, "%s", err.msg);
    w.h0 = hm_head_new(w.model);
    w.h = hm_head_new(w.model);
    REQUIRE(w.h0 && w.h, "oom");
    hm_params hp;
    hm_params_neutral(&hp);
    REQUIRE(hm_eval(w.model, &hp, w.h0, &err) == 0, "%s", err.msg);
    ap_surface surf;
    sc_ap_surface(w.h0, &surf);
    REQUIRE(ap_surface_raster(&surf, 128, &w.raster, &err) == 0, "%s", err.msg);
    float ex[HM_N_EXPRESSION];
    REQUIRE(hm_expression_preset("laugh", 1.0f, ex, &err) == 0, "%s", err.msg);
    memcpy(hp.expression, ex, sizeof ex);
    REQUIRE(hm_eval(w.model, &hp, w.h, &err) == 0, "%s", err.msg);

    /* maps of a sample that drops an incisor */
    ap_params p;
    ap_params_default(&p);
    p.resolution = 128;
    p.teeth_missing = 0.3f;
    ap_maps m, m2;
    memset(&m, 0, sizeof m);
    memset(&m2, 0, sizeof m2);
    uint8_t drop[HM_N_TEETH];
    int found = 0;
    for (uint64_t seed = 1; seed < 200 && !found; seed++) {
        REQUIRE(ap_generate(&p, seed, w.raster, 2, &m, &err) == 0, "%s", err.msg);
        sc_teeth_missing_of_maps(&m, drop);
        for (int k = 0; k < HM_N_TEETH; k++)
            if (drop[k] && (k % 16) >= 6 && (k % 16) <= 9) found = 1;
    }
    REQUIRE(found, "no seed in 200 dropped an incisor at p = 0.3");
    ap_params p2;
    ap_params_default(&p2);
    p2.resolution = 128;
    p2.melanin = 0.3f;
    REQUIRE(ap_generate(&p2, 77, w.raster, 2, &m2, &err) == 0, "%s", err.msg);

    /* hair: a short style with brows and lashes, widened as the dataset does */
    hr_head_view view;
    hr_scalp *scalp = NULL;
    hr_face *face = NULL;
    REQUIRE(hr_head_view_make(w.model, w.h, &view, &err) == 0 && hr_scalp_build(&view.mesh, &scalp, &err) == 0 &&
                hr_face_build(&view.mesh, &view.marks, &face, &err) == 0,
            "%s", err.msg);
    hr_params hrp;
    hr_params_default(&hrp, hr_style_find("short"));
    hrp.brow_density = 0.5f;
    hr_strands hs = {0}, hs2 = {0};
    REQUIRE(hr_generate(&hrp, scalp, face, &view.mesh, &hs, &err) == 0, "%s", err.msg);
    sc_hair_widen(&hs);
    hr_params hrp2;
    hr_params_default(&hrp2, hr_style_find("bob"));
    REQUIRE(hr_generate(&hrp2, scalp, face, &view.mesh, &hs2, &err) == 0, "%s", err.msg);

    /* a frontal view of the open mouth and the eyes */
    float centre[3], fh;
    sc_face_frame(w.h, centre, &fh);
    sc_orbit o = {{centre[0], centre[1], centre[2]}, 0.f, 0.f, 0.f, 0.f, 24.f, {0.f, 0.f}};
    o.dist = sc_face_fill_distance(fh, sc_camera_focal(S, o.fov_deg), 0.55f, S);
    sc_camera_orbit(&w.cam, S, S, &o, NULL);
    w.dev = rt_device_new(2, &err);
    REQUIRE(w.dev, "%s", err.msg);
    w.env = rt_env_new_constant(1, 1, 1, &err);
    REQUIRE(w.env, "%s", err.msg);
    w.st = rt_settings_default();
    w.st.spp = 2;
    w.st.seed = 3;

    rt_scene_opts so = {RT_BUILD_MEDIUM, 1, 0};
    sc_head_desc d = {w.h, &m, drop, &hs, 1, SC_HAIR_BASIS};
    sc_head_desc other = {w.h0, &m2, NULL, &hs2, 0, RT_CURVE_CATMULL_ROM};
    rt_frame *fa = rt_frame_new(S, S, &err), *fb = rt_frame_new(S, S, &err);
    REQUIRE(fa && fb, "%s", err.msg);
    REQUIRE(render(&w, &so, &d, NULL, NULL, fa, &err) == 0, "%s", err.msg);
    check_parts(&w, fa, drop);
    check_shells(&w, &d, fa);

    sc_builder *b = sc_builder_new();
    REQUIRE(b, "oom");
    REQUIRE(render(&w, &so, &d, b, &other, fb, &err) == 0, "%s", err.msg);
    CHECK(same_frames(fa, fb), "the preview path and the dataset-style path rendered different frames");
    printf("preview path and dataset-style path: %s\n", same_frames(fa, fb) ? "identical frames" : "DIFFERENT");
    /* the comparison can fail: another sample's scene differs */
    sc_head_desc d2 = d;
    d2.maps = &m2;
    REQUIRE(render(&w, &so, &d2, b, NULL, fb, &err) == 0, "%s", err.msg);
    CHECK(!same_frames(fa, fb), "a different sample rendered the same frame");

    sc_builder_free(b);
    rt_frame_free(fa);
    rt_frame_free(fb);
    rt_env_free(w.env);
    rt_device_free(w.dev);
    hr_strands_free(&hs);
    hr_strands_free(&hs2);
    hr_face_free(face);
    hr_scalp_free(scalp);
    hr_head_view_free(&view);
    ap_maps_free(&m);
    ap_maps_free(&m2);
    ap_raster_free(w.raster);
    hm_head_free(w.h);
    hm_head_free(w.h0);
    hm_model_free(w.model);
    return sp_test_result();
}
