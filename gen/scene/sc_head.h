/* sc_head: an evaluated head (model/head hm_head), its appearance maps and its hair strands
 * as render geometry: the one way every command, test, bench and the dataset pipeline puts a
 * head into an rt_scene, so a preview and a dataset image of the same parameters are the same
 * image.
 *
 * What goes in:
 * - the head's material presets (sc_head_materials): with appearance maps, skin per UV tile
 *   (face, back of head) with albedo, normal and roughness maps, darkened eye sockets, wet
 *   mouth tissue, textured gums/tongue and teeth, a refracting cornea and a thin tear film
 *   (both transparent for labels, depth and visibility), and the inner eyeball with the iris
 *   texture; without maps the plain untextured preset of `sphear-gen hair render` (one skin
 *   colour, sclera-coloured eyeballs, no tear film);
 * - the part filter: each triangle gets its part's material and the model's label; parts
 *   without material (ICT's eyelash strips: lashes are strands) and dropped teeth are left out;
 * - the strands (sc_hair.h), after the materials and the mesh.
 * Materials are added in a fixed order (head presets, then one HAIR material per melanin bin)
 * so the same inputs give the same scene, whether the scene is new or cleared and refilled.
 *
 * Ownership: nothing here keeps a pointer to its inputs past the call; rt_scene copies what it
 * is given. A builder (sc_builder) only keeps its buffers between calls, so a run that adds a
 * head per sample does not allocate per sample. */
#ifndef SC_HEAD_H
#define SC_HEAD_H

#include <stdint.h>

#include "ap.h"
#include "hm.h"
#include "hr_gen.h"
#include "rt.h"
#include "sp_err.h"

/* Material slots of a head. A preset may leave slots unused (ids[slot] = -1: those parts are
 * not rendered) or share one material between slots. */
enum {
    SC_MAT_FACE, SC_MAT_HEAD, SC_MAT_SOCKET, SC_MAT_MOUTH, SC_MAT_GUMS, SC_MAT_TEETH,
    SC_MAT_CORNEA, SC_MAT_EYE_R, SC_MAT_EYE_L, SC_MAT_TEAR, SC_MAT_COUNT
};

/* Adds the head's materials to scene; ids[] receives their indices (-1: slot unused). maps
 * NULL: the plain preset (see above). Textures are retained by the materials. */
int sc_head_materials(rt_scene *scene, const ap_maps *maps, int ids[SC_MAT_COUNT], sp_err *err);

/* The material index of an hm_part from those ids, or -1 for parts that are not rendered. */
int sc_part_material(int part, const int ids[SC_MAT_COUNT]);

/* The teeth an ap_maps marks missing, as sc_head_desc.missing_teeth wants them. */
void sc_teeth_missing_of_maps(const ap_maps *maps, uint8_t missing[HM_N_TEETH]);

/* One head as the scene gets it. Only head is required. */
typedef struct sc_head_desc {
    const hm_head *head;           /* evaluated (posed) head */
    const ap_maps *maps;           /* NULL: the plain preset */
    const uint8_t *missing_teeth;  /* [HM_N_TEETH], 1 = the tooth is dropped; NULL: all kept */
    const hr_strands *strands;     /* NULL or empty: no hair */
    int flat_strands;              /* 1: camera-facing ribbons, 0: round tubes */
    enum rt_curve_basis strand_basis;
} sc_head_desc;

/* Reusable buffers for adding heads of one topology to scenes. Caller frees with
 * sc_builder_free. NULL on allocation failure. */
typedef struct sc_builder sc_builder;
sc_builder *sc_builder_new(void);
void sc_builder_free(sc_builder *b);

/* Adds d's materials, head mesh and strands to scene (which the caller cleared or made, and
 * commits afterwards). -1 with err on failure. */
int sc_builder_add(sc_builder *b, rt_scene *scene, const sc_head_desc *d, sp_err *err);

/* Adds the triangles of the last sc_builder_add again, all with one material (e.g. a
 * labels-only copy of the head without strands in a second scene). */
int sc_builder_add_again(sc_builder *b, rt_scene *scene, int material, sp_err *err);

/* Triangles kept by the last sc_builder_add, and the mesh id it got (for rt_scene_update_mesh). */
int sc_builder_triangles(const sc_builder *b);
int sc_builder_mesh_id(const sc_builder *b);

/* sc_builder_add with a builder of its own (for one-off scenes). */
int sc_add_head(rt_scene *scene, const sc_head_desc *d, sp_err *err);

#endif
