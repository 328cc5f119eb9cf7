/* pipeline_export: one sample's scene as plain files, for other renderers (bench/cycles/).
 *
 * The sample goes through the pipeline's own evaluate and build-scene stages (no path tracing),
 * and what is written is read from what those stages made, so the files are the scene our
 * renderer would trace, not a second description of it that could drift:
 * - geometry and strands from the pipeline's posed head and level-of-detail strands (the arrays
 *   the scene copied);
 * - the kept triangles, their materials and every material's parameters and textures from the
 *   built rt_scene, through rt.h's read-only scene getters (rt_scene_material,
 *   rt_scene_mesh_triangles), after the commit.
 *
 * Files (docs/render.md "Scene export" is the reference; format "sphear-gen scene 1"):
 *   scene.json       ties everything together: camera (K, R, t, OpenCV as rt.h), lighting (HDRI
 *                    path, rotation, exposure, key light), background, render settings, the
 *                    posed 3D landmarks (world), the sample's params (smp_write_json)
 *   head.obj/.mtl    the rendered triangles (positions, UVs, normals), one group per part
 *                    ("g part_<id>_<name>") with "usemtl <material name>"; .mtl is a rough
 *                    approximation for generic importers, materials.json is the truth
 *   materials.json   every material of the scene by index: our type and parameters
 *   textures/N.exr   float EXR, linear (albedo) or data (normal in [0,1] encoding, roughness),
 *                    top row = v = 1 (the usual image convention; in memory our row 0 is v = 0)
 *   strands.bin      hair: little-endian, "SPSTRND1", int32 version 1, int32 nstrands, int64
 *                    npoints, int32 count[nstrands], int32 material[nstrands], int32
 *                    label[nstrands], float32 points[npoints][4] (x, y, z, radius; world)
 * Every file goes through sp_file (img_write_float for the EXRs): a failed write is an error
 * and leaves no partial file. */
#include "pipeline_stages.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "jw.h"
#include "sc_hair.h"
#include "sp_file.h"

#define PL_SCENE_FORMAT "sphear-gen scene 1"

/* ---- a growable text buffer ---- */
typedef struct sbuf {
    char *d;
    size_t len, cap;
    int failed;
} sbuf;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    if (b->failed) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        size_t room = b->cap - b->len;
        int n = vsnprintf(b->d ? b->d + b->len : NULL, room, fmt, ap);
        va_end(ap);
        if (n < 0) { b->failed = 1; return; }
        if ((size_t)n < room) { b->len += (size_t)n; return; }
        size_t nc = b->cap ? b->cap * 2 : 1 << 16;
        while (nc - b->len <= (size_t)n) nc *= 2;
        char *d = realloc(b->d, nc);
        if (!d) { b->failed = 1; return; }
        b->d = d;
        b->cap = nc;
    }
}

static void sb_bytes(sbuf *b, const void *p, size_t n)
{
    if (b->failed) return;
    if (b->len + n > b->cap) {
        size_t nc = b->cap ? b->cap : 1 << 16;
        while (nc < b->len + n) nc *= 2;
        char *d = realloc(b->d, nc);
        if (!d) { b->failed = 1; return; }
        b->d = d;
        b->cap = nc;
    }
    memcpy(b->d + b->len, p, n);
    b->len += n;
}

static int write_file(const char *dir, const char *name, const void *data, size_t len, int failed, sp_err *err)
{
    char path[4096];
    if (failed) return sp_err_set(err, "scene export: out of memory (%s)", name);
    if (sp_pathf(path, sizeof path, "%s/%s", dir, name)) return sp_err_set(err, "scene export: path too long: %s", dir);
    return sp_file_write_atomic(path, data, len, err);
}

/* ---- materials and textures ---- */

static const char *const tile_names[AP_N_TILES] = {"face", "head", "mouth", "teeth", "eye"};

/* The file name of a material texture: the appearance map it was made from ("albedo_face.exr"),
 * found by content (rt_texture copies its data), or "texture<k>.exr". */
static void texture_name(const ap_maps *maps, const rt_texture *t, int k, char *out, size_t n)
{
    static const char *const kinds[3] = {"albedo", "normal", "roughness"};
    int tw, th, tc;
    const float *td = rt_texture_data(t, &tw, &th, &tc);
    for (int kind = 0; kind < 3; kind++)
        for (int tile = 0; tile < AP_N_TILES; tile++) {
            const ap_image *im = kind == 0 ? &maps->albedo[tile] : kind == 1 ? &maps->normal[tile] : &maps->roughness[tile];
            if (im->data && im->w == tw && im->h == th && im->channels == tc &&
                !memcmp(im->data, td, sizeof(float) * (size_t)im->w * (size_t)im->h * (size_t)im->channels)) {
                snprintf(out, n, "%s_%s.exr", kinds[kind], tile_names[tile]);
                return;
            }
        }
    snprintf(out, n, "texture%d.exr", k);
}

typedef struct tex_list {
    const rt_texture *tex[64];
    char name[64][48];
    int n;
} tex_list;

static const char *tex_ref(tex_list *tl, const ap_maps *maps, const rt_texture *t)
{
    if (!t) return NULL;
    for (int i = 0; i < tl->n; i++)
        if (tl->tex[i] == t) return tl->name[i];
    if (tl->n == 64) return NULL; /* the head presets use about ten */
    tl->tex[tl->n] = t;
    texture_name(maps, t, tl->n, tl->name[tl->n], sizeof tl->name[0]);
    return tl->name[tl->n++];
}

static int write_texture(const char *dir, const char *name, const rt_texture *t, sp_err *err)
{
    int tw, th, tc;
    const float *td = rt_texture_data(t, &tw, &th, &tc);
    size_t row = (size_t)tw * (size_t)tc;
    float *flip = malloc(sizeof(float) * row * (size_t)th);
    if (!flip) return sp_err_set(err, "scene export: out of memory (%s)", name);
    for (int y = 0; y < th; y++)
        memcpy(flip + row * (size_t)(th - 1 - y), td + row * (size_t)y, sizeof(float) * row);
    char path[4096];
    int rc = sp_pathf(path, sizeof path, "%s/textures/%s", dir, name)
                 ? sp_err_set(err, "scene export: path too long: %s", dir)
                 : img_write_float(path, tw, th, tc, flip, 0, err);
    free(flip);
    return rc;
}

static const char *type_name(enum rt_material_type t)
{
    switch (t) {
    case RT_MAT_DIFFUSE: return "diffuse";
    case RT_MAT_LAYERED: return "layered";
    case RT_MAT_DIELECTRIC: return "dielectric";
    case RT_MAT_HAIR: return "hair";
    default: return "unknown";
    }
}

/* ---- the export ---- */

int pl_export_scene(pl_pipeline *p, const smp_sample *s, const char *dir, sp_err *err)
{
    pl_result *res = &p->res;
    if (pl_prepare(p, s, err)) return -1;
    res->hdri_path = s->lighting.hdri_path;

    const rt_scene *sc = p->scene;
    int ntri = 0, nmats = rt_scene_material_count(sc);
    const uint32_t *tris = NULL;
    const int32_t *tmat = NULL;
    if (rt_scene_mesh_triangles(sc, 0, &ntri, &tris, &tmat))
        return sp_err_set(err, "scene export: the built scene has no head mesh");
    const hm_head *h = p->head;
    char sub[4096];
    if (sp_pathf(sub, sizeof sub, "%s/textures", dir)) return sp_err_set(err, "scene export: path too long: %s", dir);
    if (sp_mkdirs(sub, err)) return -1;

    /* material names: the part that first uses a head material; hair materials by bin */
    char (*mname)[48] = calloc((size_t)(nmats ? nmats : 1), sizeof *mname);
    int *part_of_tri = malloc(sizeof(int) * (size_t)(ntri ? ntri : 1));
    sbuf obj = {0}, mtl = {0}, hb = {0};
    int rc = -1;
    tex_list tl;
    tl.n = 0;
    if (!mname || !part_of_tri) { sp_err_set(err, "scene export: out of memory"); goto done; }
    /* the kept triangles are the head's in order with some left out: walk both to get parts */
    {
        int k = 0;
        for (int t = 0; t < h->ntris && k < ntri; t++)
            if (!memcmp(h->tris + 3 * t, tris + 3 * k, 3 * sizeof(uint32_t))) part_of_tri[k++] = h->tri_part[t];
        if (k != ntri) { sp_err_set(err, "scene export: the mesh's triangles are not the head's"); goto done; }
    }
    for (int k = 0; k < ntri; k++) {
        int mi = tmat[k];
        if (mi >= 0 && mi < nmats && !mname[mi][0]) {
            const char *pn = hm_part_name(part_of_tri[k]);
            int part = part_of_tri[k];
            /* one name for shared materials: all teeth, both sockets, both lacrimal films */
            if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH) pn = "teeth";
            else if (part == HM_PART_EYE_SOCKET_LEFT || part == HM_PART_EYE_SOCKET_RIGHT) pn = "eye_socket";
            else if (part == HM_PART_CORNEA_LEFT || part == HM_PART_CORNEA_RIGHT) pn = "cornea";
            else if (part == HM_PART_LACRIMAL_LEFT || part == HM_PART_LACRIMAL_RIGHT) pn = "tear_film";
            snprintf(mname[mi], sizeof mname[mi], "%s", pn ? pn : "part");
        }
    }
    for (int i = 0, hb_k = 0; i < nmats; i++)
        if (!mname[i][0]) {
            if (rt_scene_material(sc, i)->type == RT_MAT_HAIR) snprintf(mname[i], sizeof mname[i], "hair%02d", hb_k++);
            else snprintf(mname[i], sizeof mname[i], "unused%02d", i);
        }

    /* materials.json and the textures */
    {
        jw w;
        jw_init(&w);
        jw_obj_begin(&w);
        jw_key(&w, "format");
        jw_str(&w, PL_SCENE_FORMAT " materials");
        jw_key(&w, "materials");
        jw_arr_begin(&w);
        for (int i = 0; i < nmats; i++) {
            const rt_material *m = rt_scene_material(sc, i);
            jw_obj_begin(&w);
            jw_key(&w, "id"); jw_int(&w, i);
            jw_key(&w, "name"); jw_str(&w, mname[i]);
            jw_key(&w, "type"); jw_str(&w, type_name(m->type));
            jw_key(&w, "aov_transparent"); jw_bool(&w, (m->flags & RT_MATF_AOV_TRANSPARENT) != 0);
            jw_key(&w, "thin"); jw_bool(&w, (m->flags & RT_MATF_THIN) != 0);
            if (m->type == RT_MAT_HAIR) {
                jw_key(&w, "eumelanin"); jw_num(&w, m->eumelanin, 6);
                jw_key(&w, "pheomelanin"); jw_num(&w, m->pheomelanin, 6);
                jw_key(&w, "roughness"); jw_num(&w, m->hair_roughness, 6);
                jw_key(&w, "azimuthal_roughness"); jw_num(&w, m->hair_azimuthal_roughness, 6);
                jw_key(&w, "cuticle_tilt_deg"); jw_num(&w, m->cuticle_tilt_deg, 6);
            } else {
                jw_key(&w, "albedo"); jw_num_array(&w, m->albedo, 3, 6);
                if (m->type == RT_MAT_LAYERED) {
                    jw_key(&w, "roughness"); jw_num(&w, m->roughness, 6);
                    jw_key(&w, "roughness2"); jw_num(&w, m->roughness2, 6);
                    jw_key(&w, "lobe_mix"); jw_num(&w, m->lobe_mix, 6);
                    jw_key(&w, "specular"); jw_num(&w, m->specular, 6);
                    jw_key(&w, "grazing_tint"); jw_num_array(&w, m->grazing_tint, 3, 6);
                    jw_key(&w, "grazing_strength"); jw_num(&w, m->grazing_strength, 6);
                }
                if (m->type == RT_MAT_LAYERED || m->type == RT_MAT_DIELECTRIC) {
                    jw_key(&w, "ior"); jw_num(&w, m->ior, 6);
                }
                const rt_texture *tx[3] = {m->albedo_tex, m->normal_tex, m->roughness_tex};
                static const char *const keys[3] = {"albedo_map", "normal_map", "roughness_map"};
                for (int k = 0; k < 3; k++) {
                    const char *nm = tex_ref(&tl, &p->maps, tx[k]);
                    jw_key(&w, keys[k]);
                    if (!nm) { jw_null(&w); continue; }
                    char rel[64];
                    snprintf(rel, sizeof rel, "textures/%s", nm);
                    jw_str(&w, rel);
                }
                jw_key(&w, "normal_strength"); jw_num(&w, m->normal_strength, 6);
            }
            jw_obj_end(&w);
        }
        jw_arr_end(&w);
        jw_key(&w, "texture_convention");
        jw_str(&w, "albedo_map: linear Rec.709, multiplies albedo; roughness_map: data, multiplies roughness "
                   "(the maps hold absolute roughness, roughness = 1); normal_map: data, tangent space in [0,1], "
                   "OpenGL (+v = +bitangent); files: top row = v 1; sampled with repeat (UDIM tiles wrap onto "
                   "their tile image), bilinear");
        jw_key(&w, "model");
        jw_str(&w, "layered: albedo/pi Lambert base x (1 - specular F(cos_i))(1 - specular F(cos_o)) x grazing tint, "
                   "under (1 - lobe_mix) GGX(alpha = roughness^2) + lobe_mix GGX(roughness2^2), Schlick F from ior; "
                   "dielectric: smooth (thin: no refraction), crossed straight after a non-specular vertex; hair: "
                   "Chiang et al. 2016 (melanin concentrations); see render/rt.h");
        jw_obj_end(&w);
        jw_newline(&w);
        rc = write_file(dir, "materials.json", w.buf, w.len, !jw_ok(&w), err);
        jw_free(&w);
        if (rc) goto done;
        rc = -1;
        for (int i = 0; i < tl.n; i++)
            if (write_texture(dir, tl.name[i], tl.tex[i], err)) goto done;
    }

    /* head.obj + head.mtl */
    sb_printf(&obj, "# sphear-gen scene export: posed head, world frame (metres, +y up)\nmtllib head.mtl\n");
    for (int v = 0; v < h->nverts; v++)
        sb_printf(&obj, "v %.9g %.9g %.9g\n", (double)h->pos[3 * v], (double)h->pos[3 * v + 1], (double)h->pos[3 * v + 2]);
    for (int v = 0; v < h->nverts; v++)
        sb_printf(&obj, "vt %.9g %.9g\n", (double)h->uv[2 * v], (double)h->uv[2 * v + 1]);
    for (int v = 0; v < h->nverts; v++)
        sb_printf(&obj, "vn %.9g %.9g %.9g\n", (double)h->nrm[3 * v], (double)h->nrm[3 * v + 1], (double)h->nrm[3 * v + 2]);
    for (int k = 0, last = -1; k < ntri; k++) {
        if (part_of_tri[k] != last) {
            last = part_of_tri[k];
            const char *pn = hm_part_name(last);
            sb_printf(&obj, "g part_%02d_%s\nusemtl %s\n", last, pn ? pn : "part", mname[tmat[k]]);
        }
        uint32_t a = tris[3 * k] + 1, b = tris[3 * k + 1] + 1, c = tris[3 * k + 2] + 1;
        sb_printf(&obj, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", a, a, a, b, b, b, c, c, c);
    }
    if (write_file(dir, "head.obj", obj.d, obj.len, obj.failed, err)) goto done;
    sb_printf(&mtl, "# approximate; materials.json holds the renderer's parameters\n");
    for (int i = 0; i < nmats; i++) {
        const rt_material *m = rt_scene_material(sc, i);
        if (m->type == RT_MAT_HAIR) continue;
        sb_printf(&mtl, "newmtl %s\nKd %.6g %.6g %.6g\n", mname[i], (double)m->albedo[0], (double)m->albedo[1],
                  (double)m->albedo[2]);
        if (m->type == RT_MAT_LAYERED) sb_printf(&mtl, "Pr %.6g\nNi %.6g\n", (double)m->roughness, (double)m->ior);
        if (m->type == RT_MAT_DIELECTRIC) sb_printf(&mtl, "Ni %.6g\nd 0\n", (double)m->ior);
        const char *nm;
        if ((nm = tex_ref(&tl, &p->maps, m->albedo_tex))) sb_printf(&mtl, "map_Kd textures/%s\n", nm);
        if ((nm = tex_ref(&tl, &p->maps, m->roughness_tex))) sb_printf(&mtl, "map_Pr textures/%s\n", nm);
        if ((nm = tex_ref(&tl, &p->maps, m->normal_tex))) sb_printf(&mtl, "norm textures/%s\n", nm);
    }
    if (write_file(dir, "head.mtl", mtl.d, mtl.len, mtl.failed, err)) goto done;

    /* strands.bin: materials from the scene's curve set (per segment there; per strand here) */
    {
        const hr_strands *hs = &p->strands_lod;
        int cg = 0;
        for (int i = 1; i < rt_scene_geometry_count(sc); i++) cg |= rt_scene_is_curves(sc, i);
        int32_t *smat = malloc(sizeof(int32_t) * (size_t)(hs->nstrands ? hs->nstrands : 1));
        float *bins = NULL;
        int nb = 0;
        if (!smat) { sp_err_set(err, "scene export: out of memory (strands)"); goto done; }
        if (hs->nstrands > 0 && sc_hair_bins(hs, smat, &bins, &nb, err)) { free(smat); goto done; }
        free(bins);
        /* hair materials follow the head's in bin order (sc_add_strands) */
        int first_hair = -1;
        for (int i = 0; i < nmats && first_hair < 0; i++)
            if (rt_scene_material(sc, i)->type == RT_MAT_HAIR) first_hair = i;
        if (hs->nstrands > 0 && (!cg || first_hair < 0 || first_hair + nb > nmats)) {
            free(smat);
            sp_err_set(err, "scene export: strands without their curve set or hair materials");
            goto done;
        }
        const char magic[8] = {'S', 'P', 'S', 'T', 'R', 'N', 'D', '1'};
        int32_t hdr[2] = {1, hs->nstrands};
        int64_t np = hs->npoints;
        sb_bytes(&hb, magic, 8);
        sb_bytes(&hb, hdr, sizeof hdr);
        sb_bytes(&hb, &np, sizeof np);
        for (int i = 0; i < hs->nstrands; i++) {
            int32_t c = hs->count[i];
            sb_bytes(&hb, &c, sizeof c);
        }
        for (int i = 0; i < hs->nstrands; i++) {
            int32_t mi = smat[i] + first_hair;
            sb_bytes(&hb, &mi, sizeof mi);
        }
        for (int i = 0; i < hs->nstrands; i++) {
            int32_t l = hs->label[i];
            sb_bytes(&hb, &l, sizeof l);
        }
        for (int i = 0; i < hs->nstrands; i++)
            for (long q = hs->first[i]; q < hs->first[i] + hs->count[i]; q++) {
                float pt[4] = {hs->xyz[3 * q], hs->xyz[3 * q + 1], hs->xyz[3 * q + 2], hs->radius[q]};
                sb_bytes(&hb, pt, sizeof pt);
            }
        free(smat);
        if (write_file(dir, "strands.bin", hb.d, hb.len, hb.failed, err)) goto done;
    }

    /* scene.json */
    {
        const rt_camera *c = &res->cam;
        const smp_lighting *l = &s->lighting;
        jw w;
        jw_init(&w);
        jw_obj_begin(&w);
        jw_key(&w, "format"); jw_str(&w, PL_SCENE_FORMAT);
        jw_key(&w, "index"); jw_int(&w, (int64_t)s->index);
        char seed[32];
        snprintf(seed, sizeof seed, "0x%016llx", (unsigned long long)s->seed);
        jw_key(&w, "seed"); jw_str(&w, seed);
        jw_key(&w, "world");
        jw_str(&w, "head model frame: metres, +y up, +z out of the face, +x subject's left");
        jw_key(&w, "mesh");
        jw_obj_begin(&w);
        jw_key(&w, "obj"); jw_str(&w, "head.obj");
        jw_key(&w, "mtl"); jw_str(&w, "head.mtl");
        jw_key(&w, "vertices"); jw_int(&w, h->nverts);
        jw_key(&w, "triangles"); jw_int(&w, ntri);
        jw_key(&w, "groups"); jw_str(&w, "one 'g part_<hm_part id>_<name>' per part, 'usemtl' = materials.json name");
        jw_obj_end(&w);
        jw_key(&w, "materials"); jw_str(&w, "materials.json");
        jw_key(&w, "strands");
        jw_obj_begin(&w);
        jw_key(&w, "file"); jw_str(&w, "strands.bin");
        jw_key(&w, "count"); jw_int(&w, p->strands_lod.nstrands);
        jw_key(&w, "points"); jw_int(&w, (int64_t)p->strands_lod.npoints);
        jw_key(&w, "shape"); jw_str(&w, "flat"); /* the pipeline's camera-facing ribbons */
        jw_key(&w, "basis"); jw_str(&w, SC_HAIR_BASIS == RT_CURVE_LINEAR ? "linear" : "catmull_rom");
        jw_key(&w, "layout");
        jw_str(&w, "little-endian: char[8] SPSTRND1, int32 version, int32 nstrands, int64 npoints, "
                   "int32 count[n], int32 material[n], int32 label[n], float32 xyzr[npoints][4]");
        jw_obj_end(&w);
        jw_key(&w, "camera");
        jw_obj_begin(&w);
        float K[9] = {c->fx, 0, c->cx, 0, c->fy, c->cy, 0, 0, 1};
        jw_key(&w, "K");
        jw_arr_begin(&w);
        for (int r = 0; r < 3; r++) jw_num_array(&w, K + 3 * r, 3, 9);
        jw_arr_end(&w);
        jw_key(&w, "R");
        jw_arr_begin(&w);
        for (int r = 0; r < 3; r++) jw_num_array(&w, c->R[r], 3, 9);
        jw_arr_end(&w);
        jw_key(&w, "t"); jw_num_array(&w, c->t, 3, 9);
        jw_key(&w, "width"); jw_int(&w, c->width);
        jw_key(&w, "height"); jw_int(&w, c->height);
        jw_key(&w, "position_world"); jw_num_array(&w, res->cam_pos, 3, 9);
        jw_key(&w, "convention");
        jw_str(&w, "OpenCV: x_cam = R x_world + t; x right, y down, z forward; u = fx x/z + cx; pixel (i,j) "
                   "covers [i,i+1)x[j,j+1), centre at i+0.5");
        jw_obj_end(&w);
        jw_key(&w, "lighting");
        jw_obj_begin(&w);
        jw_key(&w, "hdri"); jw_str(&w, l->hdri_path);
        jw_key(&w, "rotation_deg"); jw_num(&w, l->rotation_deg, 9);
        jw_key(&w, "exposure_ev"); jw_num(&w, l->exposure_ev, 9);
        jw_key(&w, "hdri_convention");
        jw_str(&w, "lat-long, row 0 = zenith (+y); column s in [0,1) is azimuth phi = 2 pi (s - 0.5), direction "
                   "(sin phi sin theta, cos theta, -cos phi sin theta): centre = -z, s 0.75 = +x; rotation_deg turns "
                   "it about +y (+90 moves -z to -x); radiance x 2^exposure_ev");
        jw_key(&w, "key_light"); jw_bool(&w, l->key_light);
        jw_key(&w, "key_dir"); jw_num_array(&w, l->key_dir, 3, 9);
        float kir[3] = {l->key_light ? l->key_irradiance : 0, l->key_light ? l->key_irradiance : 0,
                        l->key_light ? l->key_irradiance : 0};
        jw_key(&w, "key_irradiance"); jw_num_array(&w, kir, 3, 9);
        jw_key(&w, "key_convention");
        jw_str(&w, "distant delta light; key_dir points towards the light (world); irradiance on a surface facing it");
        jw_obj_end(&w);
        jw_key(&w, "background");
        jw_obj_begin(&w);
        const smp_background *bg = &s->background;
        jw_key(&w, "mode");
        jw_str(&w, bg->mode == SMP_BG_COLOR ? "color" : bg->mode == SMP_BG_HDRI_BLUR ? "hdri_blur" : "hdri");
        float bc[3] = {(float)bg->color[0], (float)bg->color[1], (float)bg->color[2]};
        jw_key(&w, "color"); jw_num_array(&w, bc, 3, 6);
        jw_obj_end(&w);
        jw_key(&w, "render");
        jw_obj_begin(&w);
        jw_key(&w, "width"); jw_int(&w, s->image.width);
        jw_key(&w, "height"); jw_int(&w, s->image.height);
        jw_key(&w, "spp"); jw_int(&w, s->image.spp);
        jw_key(&w, "max_depth"); jw_int(&w, s->image.max_depth);
        jw_key(&w, "max_depth_convention");
        jw_str(&w, "scattering events with light sampling along a path: max_depth 1 = direct light only "
                   "(Cycles max_bounces = max_depth - 1); smooth dielectrics crossed straight do not count");
        rt_settings st = rt_settings_default();
        jw_key(&w, "rr_depth"); jw_int(&w, st.rr_depth);
        jw_key(&w, "clamp_indirect"); jw_num(&w, 8.0, 3); /* pipeline_render.c */
        jw_key(&w, "view"); jw_str(&w, s->image.view);
        jw_obj_end(&w);
        jw_key(&w, "landmarks_3d_world");
        jw_arr_begin(&w);
        for (int i = 0; i < HM_N_LANDMARKS; i++) jw_num_array(&w, h->lm3d + 3 * i, 3, 9);
        jw_arr_end(&w);
        jw_key(&w, "params");
        smp_write_json(s, &w);
        jw_obj_end(&w);
        jw_newline(&w);
        rc = write_file(dir, "scene.json", w.buf, w.len, !jw_ok(&w), err);
        jw_free(&w);
        if (rc) goto done;
    }
    rc = 0;
done:
    free(mname);
    free(part_of_tri);
    free(obj.d);
    free(mtl.d);
    free(hb.d);
    return rc;
}
