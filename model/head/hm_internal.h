/* hm_internal: the in-memory model shared by the builder, loader and evaluator (private to
 * model/head/hm_*.c; other modules use hm.h only).
 *
 * Two vertex sets: "welded" vertices (ICT's vertices minus eye blend / eye occlusion, one per
 * ICT vertex) carry the blendshape deltas, so the 153 shapes are evaluated once per surface
 * point and normals are smooth across UV seams; "output" vertices are welded vertices split at
 * UV seams, so the renderer gets one UV per vertex. out_src maps output -> welded. */
#ifndef HM_INTERNAL_H
#define HM_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "hm.h"

#define HM_N_PUPIL 2 /* PupilDilate_L, PupilDilate_R */

/* Eye rotation data (index HM_EYE_RIGHT/LEFT). */
typedef struct hm_eye {
    int rot_lo, rot_hi;     /* welded range rotated by gaze: cornea + eyeball shells */
    float centre_off[3];    /* eye centre = centroid(rotated range) + centre_off (m) */
    float axis[3];          /* rest optical axis, unit */
    float look_deg[4];      /* eyeball rotation of eyeLook Up/Down/In/Out at weight 1 */
} hm_eye;

struct hm_model {
    int nv0;                /* welded vertices */
    int nv;                 /* output vertices */
    int nt;
    float *tmpl0;           /* [3*nv0] neutral template, m */
    uint32_t *out_src;      /* [nv] */
    float *uv;              /* [2*nv] */
    float *tmpl;            /* [3*nv] */
    uint32_t *tris;         /* [3*nt] output vertex ids */
    uint8_t *tri_part, *tri_label, *tri_region;
    float *id_d;            /* [100][3*nv0] */
    float *ex_d;            /* [53][3*nv0] */
    float *pu_d;            /* [2][3*nv0] */
    int ex_lo[HM_N_EXPRESSION], ex_hi[HM_N_EXPRESSION]; /* welded range with non-zero deltas */
    int pu_lo[HM_N_PUPIL], pu_hi[HM_N_PUPIL];
    int32_t *lm_vid;        /* [478*3] welded vertex ids (iris centres: -1, mean of rims) */
    float *lm_w;            /* [478*3] barycentric weights */
    hm_eye eye[2];
    float neck_pivot[3];
    float neck_y0, neck_y1; /* pose weight ramps from 0 at y0 to 1 at y1 (template y, m) */
    int part_first[HM_PART_COUNT], part_count[HM_PART_COUNT];
    uint32_t *lid[2][2];    /* lid margins, output vertex ids */
    int lid_n[2][2];
    uint32_t *wtris;        /* [3*nt] welded ids (same order as tris), for normals */
    int32_t ict_to_out[26719]; /* first output vertex of each ICT vertex, -1 if dropped */
    int32_t ict68[68];
    int deltas_f16;         /* the file stored the deltas as float16 */
};

#define HM_ICT_NV 26719
#define HM_ICT_NF 26384
/* ICT vertex -> welded vertex (eye blend and eye occlusion, ICT 24999..25350, dropped). */
static inline int hm_ict_to_welded(int i)
{
    return i < 24999 ? i : (i <= 25350 ? -1 : i - (25350 - 24999 + 1));
}

/* Writes m as a model file (metadata strings given as key/value pairs, NULL-terminated). */
int hm_model_write(const hm_model *m, const char *path, int deltas_f16, const char *const *meta,
                   sp_err *err);
void hm_model_clear(hm_model *m); /* frees the arrays of a model built in place */
/* Accumulated seconds per evaluation stage (identity, expression, gaze, pose, normals), for
 * bench/bench_model.c. */
const double *hm_head_timings(const hm_head *h);

/* --- safetensors container (hm_st.c) --- */
typedef struct hm_st_tensor {
    char name[64];
    char dtype[8];          /* "F32", "F16", "I32", "U8" */
    int ndim;
    int64_t shape[4];
    const void *data;       /* writer: caller's bytes; reader: points into the file buffer */
    size_t nbytes;
} hm_st_tensor;

typedef struct hm_st_writer {
    hm_st_tensor *t;
    int n, cap;
    char *meta_json;        /* built by hm_st_meta */
    struct cJSON *meta;
} hm_st_writer;

void hm_st_init(hm_st_writer *w);
int hm_st_add(hm_st_writer *w, const char *name, const char *dtype, int ndim, const int64_t *shape,
              const void *data, sp_err *err);
int hm_st_meta(hm_st_writer *w, const char *key, const char *value, sp_err *err);
int hm_st_write(hm_st_writer *w, const char *path, sp_err *err);
void hm_st_free(hm_st_writer *w);

/* One tensor entry of a file's header, validated at open: dtype known, shape of non-negative
 * integers, byte range inside the data section and exactly as long as dtype x shape. */
typedef struct hm_st_entry {
    char name[64];
    char dtype[8];
    int ndim;
    int64_t shape[4];
    size_t begin, end;      /* byte range relative to the data section */
} hm_st_entry;

typedef struct hm_st_file {
    char *buf;              /* whole file (owned by the file unless opened from memory) */
    size_t len;
    int own;
    const char *data;       /* start of the byte buffer */
    size_t data_len;
    size_t header_len;      /* N of the 8-byte prefix */
    struct cJSON *header;
    hm_st_entry *e;         /* every tensor of the header, in header order */
    int ne;
    int header_crc;         /* 1: the header carries header_crc32 and it matched */
    char path[1024];
} hm_st_file;

/* Integrity (format version 2): the writer stores in __metadata__ one "crc32.<tensor>" per
 * tensor (zlib CRC-32 of its bytes, 8 lower-case hex digits) and "header_crc32", the CRC-32 of
 * the 8-byte prefix, the header JSON and its padding as written with that value's own 8
 * digits set to '0'. hm_st_open checks the header CRC where present and validates every
 * entry; hm_st_verify checks the tensor CRCs. All errors are sp_err_input naming the file. */
int hm_st_open(const char *path, hm_st_file *f, sp_err *err);
/* As hm_st_open on bytes in memory; buf stays the caller's and must outlive f. name is used
 * in messages. */
int hm_st_open_mem(const char *name, const void *buf, size_t len, hm_st_file *f, sp_err *err);
/* Checks every tensor's CRC-32 against its "crc32.<name>" metadata (missing -> error). */
int hm_st_verify(const hm_st_file *f, sp_err *err);
/* Rewrites, in place, every "crc32.<name>" and the header_crc32 of a file's bytes so they
 * match its current contents (for tests and fuzzing: a deliberately changed value then passes
 * the integrity check and reaches the value checks). */
int hm_st_reseal(char *buf, size_t len, sp_err *err);
/* Finds a tensor; checks dtype and, where expect_shape[i] >= 0, the shape. */
int hm_st_get(const hm_st_file *f, const char *name, const char *dtype, int ndim,
              const int64_t *expect_shape, hm_st_tensor *out, sp_err *err);
const char *hm_st_meta_get(const hm_st_file *f, const char *key);
void hm_st_close(hm_st_file *f);

/* half <-> float */
uint16_t hm_f32_to_f16(float f);
float hm_f16_to_f32(uint16_t h);

/* --- OBJ reading (hm_obj.c) --- */
typedef struct hm_obj {
    int nv, nvt, nf;
    float *v;               /* [3*nv] as in the file (cm) */
    float *vt;              /* [2*nvt] */
    int *f_start;           /* [nf+1] corner offsets */
    int *f_v, *f_vt;        /* [f_start[nf]] 0-based */
    int *f_mtl;             /* [nf] index into mtl names */
    char mtl[32][32];
    int nmtl;
} hm_obj;

/* Parses an OBJ text. vertices_only: stop after the v block (for shape files). */
int hm_obj_parse(const char *path, const char *text, size_t len, int vertices_only, hm_obj *o,
                 sp_err *err);
void hm_obj_free(hm_obj *o);

/* --- landmark registration (hm_register.c) --- */
typedef struct hm_reg_input {
    int nv0;
    const float *pos;            /* [3*nv0] welded neutral template, cm */
    int nt;
    const uint32_t *wtris;       /* welded triangles */
    const uint8_t *tri_part;
    const int32_t *ict68;        /* 68 welded ids of ICT's Multi-PIE landmarks */
    const float *fm_v;           /* [3*468] canonical FaceMesh vertices, cm */
    int fm_nt;
    const uint32_t *fm_tris;
    const hm_eye *eyes;          /* rot ranges, centre offsets, axes (m; converted inside) */
} hm_reg_input;

/* Fills lm_vid/lm_w (478 x 3) and the report's registration figures. */
int hm_register_landmarks(const hm_reg_input *in, int32_t *lm_vid, float *lm_w,
                          float *lm_canon_reg, hm_build_report *rep, sp_err *err);

/* --- the committed landmark table (hm_lmfile.c) --- */
/* Reads model/head/landmarks_triangulated.json (path) into lm_vid/lm_w (478 x 3) for the welded
 * template tmpl_m (metres, nv0 rows). Every defect is sp_err_input naming the file and row. */
int hm_lmfile_read(const char *path, const float *tmpl_m, int nv0, int32_t *lm_vid, float *lm_w, sp_err *err);

#endif
