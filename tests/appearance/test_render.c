/* test_render: maps on the real head through the real renderer.
 * A sample whose missing-tooth selection drops front teeth must render without them: with the
 * tooth index as the mesh attribute, no pixel may show a dropped tooth, which were visible
 * before dropping, while the kept teeth still show; and the rendered skin must darken from type I to type VI.
 * Needs the model file of the build ($SPHEAR_MODEL, made by the model.build fixture). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ap.h"
#include "hm.h"
#include "rt.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_test.h"

static rt_camera front_camera(const float target[3], float dist, float fov_deg, int size)
{
    rt_camera cam;
    memset(&cam, 0, sizeof cam);
    cam.width = cam.height = size;
    cam.fx = cam.fy = 0.5f * (float)size / tanf(0.5f * fov_deg * 3.14159265f / 180.0f);
    cam.cx = cam.cy = 0.5f * (float)size;
    cam.R[0][0] = 1.0f;
    cam.R[1][1] = -1.0f;
    cam.R[2][2] = -1.0f;
    float pos[3] = {target[0], target[1], target[2] + dist};
    for (int i = 0; i < 3; i++) cam.t[i] = -(cam.R[i][0] * pos[0] + cam.R[i][1] * pos[1] + cam.R[i][2] * pos[2]);
    return cam;
}

/* All parts but the eyes' clear shells, with one material per skin tile and one for teeth. */
static int build(rt_scene *sc, const hm_head *h, const ap_maps *m, const uint8_t *drop, sp_err *err)
{
    /* skin and teeth: the old SKIN / TEETH presets as generic layered materials */
    rt_material skin = rt_material_default(RT_MAT_LAYERED), teeth = rt_material_default(RT_MAT_LAYERED),
                other = rt_material_default(RT_MAT_DIFFUSE);
    skin.roughness2 = 0.3f; skin.lobe_mix = 0.15f; skin.ior = 1.4f;
    skin.grazing_tint[0] = 1.0f; skin.grazing_tint[1] = 0.45f; skin.grazing_tint[2] = 0.35f;
    skin.grazing_strength = 0.6f;
    teeth.albedo[0] = 0.85f; teeth.albedo[1] = 0.82f; teeth.albedo[2] = 0.72f;
    teeth.roughness = 0.35f; teeth.ior = 1.54f;
    teeth.grazing_tint[0] = 0.75f; teeth.grazing_tint[1] = 0.80f; teeth.grazing_tint[2] = 0.95f;
    teeth.grazing_strength = 0.4f;
    skin.albedo[0] = skin.albedo[1] = skin.albedo[2] = 1.0f;
    skin.roughness = 1.0f;
    skin.albedo_tex = rt_texture_new(m->albedo[AP_TILE_FACE].w, m->albedo[AP_TILE_FACE].h, 3, m->albedo[AP_TILE_FACE].data,
                                     RT_WRAP_REPEAT, 0, err);
    skin.roughness_tex = rt_texture_new(m->roughness[AP_TILE_FACE].w, m->roughness[AP_TILE_FACE].h, 1,
                                        m->roughness[AP_TILE_FACE].data, RT_WRAP_REPEAT, 0, err);
    int ms = rt_scene_add_material(sc, &skin, err), mt = rt_scene_add_material(sc, &teeth, err),
        mo = rt_scene_add_material(sc, &other, err);
    rt_texture_free(skin.albedo_tex);
    rt_texture_free(skin.roughness_tex);
    if (ms < 0 || mt < 0 || mo < 0) return -1;
    uint32_t *tris = malloc(sizeof(uint32_t) * 3 * (size_t)h->ntris);
    int32_t *mat = malloc(sizeof(int32_t) * (size_t)h->ntris);
    uint16_t *lab = malloc(sizeof(uint16_t) * (size_t)h->ntris);
    int nk = 0;
    for (int t = 0; t < h->ntris; t++) {
        int part = h->tri_part[t];
        int tooth = part - HM_PART_TOOTH0;
        if (tooth >= 0 && tooth < HM_N_TEETH && drop[tooth]) continue;
        if (part == HM_PART_CORNEA_LEFT || part == HM_PART_CORNEA_RIGHT || part == HM_PART_LACRIMAL_LEFT ||
            part == HM_PART_LACRIMAL_RIGHT || part == HM_PART_EYELASHES_LEFT || part == HM_PART_EYELASHES_RIGHT)
            continue;
        memcpy(tris + 3 * nk, h->tris + 3 * t, 3 * sizeof(uint32_t));
        mat[nk] = (tooth >= 0 && tooth < HM_N_TEETH) ? mt : part == HM_PART_FACE ? ms : mo;
        lab[nk] = (tooth >= 0 && tooth < HM_N_TEETH) ? SP_LABEL_TEETH : h->tri_label[t];
        nk++;
    }
    /* attribute: tooth index + 1 on every tooth vertex (teeth do not share vertices), so the
     * exact centre-ray attribute AOV says which tooth a pixel shows */
    float *attr = calloc(3 * (size_t)h->nverts, sizeof(float));
    for (int k = 0; k < HM_N_TEETH; k++)
        for (int t = h->tooth_first[k]; t < h->tooth_first[k] + h->tooth_count[k]; t++)
            for (int v = 0; v < 3; v++) attr[3 * h->tris[3 * t + v]] = (float)(k + 1);
    rt_mesh_desc md;
    memset(&md, 0, sizeof md);
    md.num_vertices = h->nverts;
    md.num_triangles = nk;
    md.positions = h->pos;
    md.normals = h->nrm;
    md.uvs = h->uv;
    md.attrib = attr;
    md.triangles = tris;
    md.tri_material = mat;
    md.tri_label = lab;
    int rc = rt_scene_add_mesh(sc, &md, err) < 0 || rt_scene_commit(sc, err) ? -1 : 0;
    free(tris);
    free(mat);
    free(lab);
    free(attr);
    return rc;
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    const char *mp = sp_test_env("SPHEAR_MODEL", "");
    hm_model *model = NULL;
    if (!*mp || !sp_path_exists(mp)) {
        fprintf(stderr, "no model file at '%s' (run the model.build fixture)\n", mp);
        return 1;
    }
    REQUIRE(hm_model_load(mp, &model, &err) == 0, "%s", err.msg);
    hm_head *h0 = hm_head_new(model), *h = hm_head_new(model);
    REQUIRE(h0 && h, "oom");
    hm_params hp;
    hm_params_neutral(&hp);
    REQUIRE(hm_eval(model, &hp, h0, &err) == 0, "%s", err.msg);
    ap_surface surf;
    ap_surface_from_head(h0, &surf);
    ap_raster *r = NULL;
    REQUIRE(ap_surface_raster(&surf, 128, &r, &err) == 0, "%s", err.msg);

    /* a seed whose selection drops at least one incisor (positions 6..9 of either arch) */
    ap_params p;
    ap_params_default(&p);
    p.resolution = 128;
    p.teeth_missing = 0.3f;
    ap_maps m;
    memset(&m, 0, sizeof m);
    uint8_t drop[HM_N_TEETH];
    int found = 0;
    for (uint64_t seed = 1; seed < 200 && !found; seed++) {
        REQUIRE(ap_generate(&p, seed, r, 2, &m, &err) == 0, "%s", err.msg);
        for (int k = 0; k < HM_N_TEETH; k++) drop[k] = (uint8_t)m.teeth[k].missing;
        for (int k = 0; k < HM_N_TEETH; k++)
            if (drop[k] && (k % 16) >= 6 && (k % 16) <= 9) found = 1;
    }
    REQUIRE(found, "no seed in 200 dropped an incisor at p = 0.3");

    float w[HM_N_EXPRESSION];
    REQUIRE(hm_expression_preset("laugh", 1.0f, w, &err) == 0, "%s", err.msg);
    memcpy(hp.expression, w, sizeof w);
    REQUIRE(hm_eval(model, &hp, h, &err) == 0, "%s", err.msg);
    float mouth[3] = {0, 0, 0};
    for (int t = 0; t < HM_N_TEETH; t++)
        for (int c = 0; c < 3; c++) mouth[c] += h->pos[3 * h->tris[3 * h->tooth_first[t]] + c] / HM_N_TEETH;

    rt_device *dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    rt_env *env = rt_env_new_constant(1, 1, 1, &err);
    const int S = 160;
    rt_camera cam = front_camera(mouth, 0.30f, 14.0f, S);
    rt_settings st = rt_settings_default();
    st.spp = 1;
    rt_frame *fr = rt_frame_new(S, S, &err);
    int hits_kept = 0, hits_dropped = 0;
    for (int pass = 0; pass < 2; pass++) {
        rt_scene *sc = rt_scene_new(dev, NULL, &err);
        REQUIRE(sc, "%s", err.msg);
        uint8_t none[HM_N_TEETH] = {0};
        REQUIRE(build(sc, h, &m, pass ? drop : none, &err) == 0, "%s", err.msg);
        REQUIRE(rt_render(sc, &cam, env, &st, fr, &err) == 0, "%s", err.msg);
        int in_dropped = 0, teeth = 0;
        for (int i = 0; i < S * S; i++) {
            if (fr->label[i] != SP_LABEL_TEETH) continue;
            teeth++;
            /* the attribute channel carries the tooth index + 1 (see build) */
            int k = (int)lrintf(fr->tmpl[3 * i]) - 1;
            if (k >= 0 && k < HM_N_TEETH && drop[k]) in_dropped++;
        }
        printf("pass %d (%s): %d teeth pixels, %d inside dropped teeth\n", pass, pass ? "teeth dropped" : "all teeth",
               teeth, in_dropped);
        if (pass == 0) { hits_dropped = in_dropped; CHECK(teeth > 200, "teeth not visible with the mouth open (%d px)", teeth); }
        else { hits_kept = teeth; CHECK(in_dropped == 0, "%d pixels hit a dropped tooth", in_dropped); }
        rt_scene_free(sc);
    }
    CHECK(hits_dropped > 0, "the dropped incisors were not visible before dropping them");
    CHECK(hits_kept > 0, "kept teeth vanished too");

    /* rendered face darkens with the type */
    float prev = 1e9f;
    float face[3] = {0.5f * (h0->eye_centre[0][0] + h0->eye_centre[1][0]), 0.5f * (h0->eye_centre[0][1] + h0->eye_centre[1][1]) - 0.04f,
                     0.5f * (h0->eye_centre[0][2] + h0->eye_centre[1][2])};
    rt_camera fc = front_camera(face, 0.6f, 14.0f, 64);
    rt_frame *ff = rt_frame_new(64, 64, &err);
    st.spp = 4;
    for (int t = 1; t <= 6; t++) {
        ap_params q;
        ap_params_default(&q);
        q.resolution = 128;
        const ap_skin_type *band = ap_skin_type_range(t);
        q.melanin = 0.5f * (band->melanin_min + band->melanin_max);
        q.eumelanin = 0.5f * (band->eu_min + band->eu_max);
        REQUIRE(ap_generate(&q, 5, r, 2, &m, &err) == 0, "%s", err.msg);
        rt_scene *sc = rt_scene_new(dev, NULL, &err);
        uint8_t none[HM_N_TEETH] = {0};
        REQUIRE(sc && build(sc, h0, &m, none, &err) == 0, "%s", err.msg);
        REQUIRE(rt_render(sc, &fc, env, &st, ff, &err) == 0, "%s", err.msg);
        double y = 0;
        int n = 0;
        for (int i = 0; i < 64 * 64; i++)
            if (ff->label[i] == SP_LABEL_SKIN || ff->label[i] == SP_LABEL_NOSE) {
                y += 0.2126 * ff->rgb[3 * i] + 0.7152 * ff->rgb[3 * i + 1] + 0.0722 * ff->rgb[3 * i + 2];
                n++;
            }
        y /= n ? n : 1;
        printf("type %d: rendered skin luminance %.3f over %d px\n", t, y, n);
        CHECK(n > 500, "face not in view (%d px)", n);
        CHECK(y < prev, "type %d not darker than type %d (%.3f vs %.3f)", t, t - 1, y, prev);
        prev = (float)y;
        rt_scene_free(sc);
    }
    rt_frame_free(ff);
    rt_frame_free(fr);
    rt_env_free(env);
    rt_device_free(dev);
    ap_maps_free(&m);
    ap_raster_free(r);
    hm_head_free(h);
    hm_head_free(h0);
    hm_model_free(model);
    return sp_test_result();
}
