/* hm: the SPHEAR-style head model - building the model file from ICT-FaceKit, loading it, and
 * evaluating the geometry G(identity, expression, pose, gaze) with its 478 FaceMesh landmarks.
 *
 * Frame and units (everything here): METRES, ICT's axes - +y up, +z forward out of the face,
 * +x towards the subject's LEFT. "Left"/"right" are always the subject's own.
 * The unposed neutral mean head is the ICT neutral mesh scaled from cm to m.
 *
 * The evaluated head (hm_head) is a plain struct of arrays that gen/ and render/ read directly.
 * Topology (tris, parts, labels, UVs, template coordinates) is constant for a model; only
 * positions, normals, landmarks, eyes and pose change per evaluation. Triangles are ordered by
 * part, so every part (and every tooth) is one contiguous triangle range.
 *
 * Ownership: hm_model_load gives a model the caller frees with hm_model_free; hm_head_new gives
 * a head the caller frees with hm_head_free (free heads before their model: a head's constant
 * arrays may point into the model). A model is read-only after load and may be shared by
 * threads; a head belongs to one thread at a time. */
#ifndef HM_H
#define HM_H

#include <stddef.h>
#include <stdint.h>

#include "sp_err.h"
#include "sp_rng.h"

#define HM_N_IDENTITY 100
#define HM_N_EXPRESSION 53
#define HM_N_LANDMARKS 478     /* 468 FaceMesh face points + 10 iris points */
#define HM_N_TEETH 32
#define HM_FORMAT_VERSION 2 /* 2: CRC-32 of every tensor and of the header */
#define HM_ICT_COMMIT "da5f95a607f5e6b37755b38d3385d7f2853732e5"

/* Parts (per-triangle part id). Teeth are parts HM_PART_TOOTH0 + k, k in ICT's order
 * (0 = 3rd molar upper left ... 31 = 3rd molar lower right; see docs/model.md).
 * Eyes are two shells as in ICT: the outer "cornea" shell (ICT material M_Sclera*) is the
 * clear wet layer with the corneal bulge; the inner "eyeball" shell (ICT M_Iris*) is the opaque
 * eyeball on which sclera, iris and pupil are shaded. */
enum hm_part {
    HM_PART_FACE = 0,
    HM_PART_HEAD_NECK,
    HM_PART_MOUTH_SOCKET,
    HM_PART_EYE_SOCKET_LEFT,
    HM_PART_EYE_SOCKET_RIGHT,
    HM_PART_GUMS_TONGUE,
    HM_PART_TOOTH0,                                  /* 32 parts, one per tooth */
    HM_PART_CORNEA_LEFT = HM_PART_TOOTH0 + HM_N_TEETH, /* outer clear shell */
    HM_PART_EYEBALL_LEFT,                            /* inner opaque shell (iris + sclera) */
    HM_PART_CORNEA_RIGHT,
    HM_PART_EYEBALL_RIGHT,
    HM_PART_LACRIMAL_LEFT,
    HM_PART_LACRIMAL_RIGHT,
    HM_PART_EYELASHES_LEFT,
    HM_PART_EYELASHES_RIGHT,
    HM_PART_COUNT
};

/* Stable lower-case part names ("face", "tooth07", "cornea_left", ...); NULL past the end. */
const char *hm_part_name(int part);

/* Per-triangle region bits for later stages (hair roots, brows, beard, lips). */
enum hm_region {
    HM_REGION_SCALP = 1u << 0,      /* top/back of the head: hair roots */
    HM_REGION_BROW_LEFT = 1u << 1,
    HM_REGION_BROW_RIGHT = 1u << 2,
    HM_REGION_BEARD = 1u << 3,      /* cheeks, jaw, chin, upper lip, upper neck (not the lips) */
    HM_REGION_LIPS = 1u << 4,
    HM_REGION_EYELID_LEFT = 1u << 5,
    HM_REGION_EYELID_RIGHT = 1u << 6
};

/* The 53 expression shapes, in ICT's (ARKit-named) order; names from hm_expression_name. */
enum hm_expr {
    HM_EXPR_BROW_DOWN_L, HM_EXPR_BROW_DOWN_R, HM_EXPR_BROW_INNER_UP_L, HM_EXPR_BROW_INNER_UP_R,
    HM_EXPR_BROW_OUTER_UP_L, HM_EXPR_BROW_OUTER_UP_R, HM_EXPR_CHEEK_PUFF_L, HM_EXPR_CHEEK_PUFF_R,
    HM_EXPR_CHEEK_SQUINT_L, HM_EXPR_CHEEK_SQUINT_R, HM_EXPR_EYE_BLINK_L, HM_EXPR_EYE_BLINK_R,
    HM_EXPR_EYE_LOOK_DOWN_L, HM_EXPR_EYE_LOOK_DOWN_R, HM_EXPR_EYE_LOOK_IN_L, HM_EXPR_EYE_LOOK_IN_R,
    HM_EXPR_EYE_LOOK_OUT_L, HM_EXPR_EYE_LOOK_OUT_R, HM_EXPR_EYE_LOOK_UP_L, HM_EXPR_EYE_LOOK_UP_R,
    HM_EXPR_EYE_SQUINT_L, HM_EXPR_EYE_SQUINT_R, HM_EXPR_EYE_WIDE_L, HM_EXPR_EYE_WIDE_R,
    HM_EXPR_JAW_FORWARD, HM_EXPR_JAW_LEFT, HM_EXPR_JAW_OPEN, HM_EXPR_JAW_RIGHT, HM_EXPR_MOUTH_CLOSE,
    HM_EXPR_MOUTH_DIMPLE_L, HM_EXPR_MOUTH_DIMPLE_R, HM_EXPR_MOUTH_FROWN_L, HM_EXPR_MOUTH_FROWN_R,
    HM_EXPR_MOUTH_FUNNEL, HM_EXPR_MOUTH_LEFT, HM_EXPR_MOUTH_LOWER_DOWN_L, HM_EXPR_MOUTH_LOWER_DOWN_R,
    HM_EXPR_MOUTH_PRESS_L, HM_EXPR_MOUTH_PRESS_R, HM_EXPR_MOUTH_PUCKER, HM_EXPR_MOUTH_RIGHT,
    HM_EXPR_MOUTH_ROLL_LOWER, HM_EXPR_MOUTH_ROLL_UPPER, HM_EXPR_MOUTH_SHRUG_LOWER,
    HM_EXPR_MOUTH_SHRUG_UPPER, HM_EXPR_MOUTH_SMILE_L, HM_EXPR_MOUTH_SMILE_R,
    HM_EXPR_MOUTH_STRETCH_L, HM_EXPR_MOUTH_STRETCH_R, HM_EXPR_MOUTH_UPPER_UP_L,
    HM_EXPR_MOUTH_UPPER_UP_R, HM_EXPR_NOSE_SNEER_L, HM_EXPR_NOSE_SNEER_R
};

/* ICT's name of expression i ("browDown_L", ...); NULL past the end. */
const char *hm_expression_name(int i);
/* Index of an ICT expression name, or -1. */
int hm_expression_index(const char *name);

/* Eyes are indexed like MediaPipe's iris landmarks: the subject's right eye first. */
enum { HM_EYE_RIGHT = 0, HM_EYE_LEFT = 1 };

typedef struct hm_model hm_model; /* opaque, read-only after load */

/* Loads a model file written by hm_model_build. Every failure is bad input (sp_err_input)
 * naming the file and what is wrong: missing, truncated (with the real and the expected
 * size), a header field out of range, wrong format version (files before version 2 carry no
 * checksums and are refused), a checksum mismatch (naming the tensor), a missing tensor, a
 * non-finite or implausible value. On success *out is the caller's to free with hm_model_free. */
int hm_model_load(const char *path, hm_model **out, sp_err *err);
/* As hm_model_load on a model file's bytes in memory (name is used in messages). buf stays
 * the caller's; nothing points into it after the call. */
int hm_model_load_mem(const char *name, const void *buf, size_t len, hm_model **out, sp_err *err);
void hm_model_free(hm_model *m);

/* The output vertex holding ICT vertex ict_index (0..26718; the first copy where a UV seam
 * split it), or -1 if that vertex was dropped (eye blend / eye occlusion) or out of range.
 * For tests and tools that speak ICT's indices (e.g. its 68 Multi-PIE landmarks). */
int hm_model_ict_vertex(const hm_model *m, int ict_index);
/* ICT's 68 Multi-PIE landmark vertex indices (from vertex_indices.json), for the above. */
const int32_t *hm_model_ict68(const hm_model *m);

/* What hm_model_build measured. Residuals are distances in millimetres. */
typedef struct hm_build_report {
    int nverts, ntris;                 /* output mesh (after dropping eye blend / occlusion) */
    double import_seconds, total_seconds;
    /* FaceMesh registration, over the 468 face points */
    double rigid_mean_mm, rigid_max_mm;        /* similarity-aligned canonical mesh to ICT face */
    double icp_mean_mm, icp_max_mm;            /* after non-rigid ICP, before snapping */
    double snap_mean_mm, snap_max_mm;          /* how far the final snap/projection moved points */
    double eye_corner_mean_mm, eye_corner_max_mm; /* 33/133/362/263 vs ICT 68-pt 36/39/42/45 */
    double similarity_scale;                   /* canonical cm -> ICT cm */
} hm_build_report;

/* Builds the model file from ICT-FaceKit sources and the FaceMesh package data, and writes it
 * atomically to out_path (parent directories are created).
 * ict_dir: NULL/"" -> hm_find_ict_dir's search order (see hm_paths.h).
 * facemesh_data_path: the face_mesh_solution_packed_assets.data file or the directory holding
 *   it (with its _loader.js beside it); NULL/"" -> $SPHEAR_FACEMESH, then
 *   <root>/node_modules/@mediapipe/face_mesh/ (<root>: sp_root_dir, base/sp_paths.h).
 * rep may be NULL. */
int hm_model_build(const char *ict_dir, const char *facemesh_data_path, const char *out_path,
                   hm_build_report *rep, sp_err *err);

/* Parameters of one evaluation. */
typedef struct hm_params {
    float identity[HM_N_IDENTITY];     /* PCA coefficients, prior N(0,1) */
    float expression[HM_N_EXPRESSION]; /* ICT/ARKit weights in [0,1] */
    float head_yaw_deg;   /* about +y: positive turns the face towards the subject's left (+x) */
    float head_pitch_deg; /* about +x: positive tilts the face down (chin towards the neck) */
    float head_roll_deg;  /* about +z: positive tilts the top of the head towards the subject's right */
    float gaze_yaw_deg;   /* positive looks towards +x (the subject's left) */
    float gaze_pitch_deg; /* positive looks up */
    float blink;          /* [0,1], added to eyeBlink_L/R (sum clamped to 1) */
    float pupil;          /* [-1,1]: 0 = ICT's rest pupil, 1 = PupilDilate; negative constricts */
} hm_params;

/* All zeros: the neutral mean head looking straight ahead. */
void hm_params_neutral(hm_params *p);

/* Named expression presets: neutral, smile, laugh, surprise, anger, disgust, fear, sadness,
 * pout, kiss, jaw_open, wink_left, wink_right. Fills weights[53] (scaled by intensity, clamped
 * to [0,1]); returns -1 with a message listing the names for an unknown name. */
int hm_expression_preset(const char *name, float intensity, float weights[HM_N_EXPRESSION],
                         sp_err *err);
/* NULL-terminated list of preset names. */
const char *const *hm_expression_preset_names(void);
/* A random sparse mixture: 1..max_active shapes (left/right pairs often together) with
 * weights uniform in [0, max_weight]. Deterministic in the rng state. */
void hm_expression_random(sp_rng *rng, int max_active, float max_weight,
                          float weights[HM_N_EXPRESSION]);

/* The evaluated head. Arrays are owned by the head (or, for constant topology, by the model);
 * callers read them and must not free them. Vertex arrays are per output vertex: vertices are
 * split where ICT has a UV seam, so UVs are per vertex; normals are smooth across seams. */
typedef struct hm_head {
    int nverts;
    float *pos;          /* [3*nverts] posed positions, m */
    float *nrm;          /* [3*nverts] unit vertex normals */
    const float *uv;     /* [2*nverts] ICT UVs (constant), UDIM tiles: tile = floor(u):
                            face 0, head/mouth socket/eye sockets 1, gums+tongue 2, teeth 3,
                            lacrimal 4-5, lashes 6; the eye shells use [0,1] of their own */
    const float *tmpl;   /* [3*nverts] neutral mean-identity unposed position (constant):
                            the dense correspondence coordinate */
    int ntris;
    const uint32_t *tris;     /* [3*ntris] counter-clockwise seen from outside */
    const uint8_t *tri_part;  /* [ntris] enum hm_part */
    const uint8_t *tri_label; /* [ntris] enum sp_label (base/sp_labels.h); rules: docs/model.md */
    const uint8_t *tri_region;/* [ntris] enum hm_region bits */
    int part_first[HM_PART_COUNT], part_count[HM_PART_COUNT]; /* triangle range of each part */
    int tooth_first[HM_N_TEETH], tooth_count[HM_N_TEETH];     /* = part range of each tooth */
    /* Lid margins as vertex-index polylines from the inner (nasal) to the outer corner:
     * [eye][0] upper, [eye][1] lower (eye: HM_EYE_RIGHT/LEFT). Constant. */
    const uint32_t *lid_margin[2][2];
    int lid_margin_n[2][2];

    float lm3d[3 * HM_N_LANDMARKS]; /* posed landmarks, MediaPipe order */
    float eye_centre[2][3];         /* posed eyeball rotation centres */
    float gaze_dir[2][3];           /* posed unit gaze directions (ray origin = eye_centre): the
                                       visual axis, +z at rest turned by gaze yaw/pitch; the
                                       optical axis through the iris sits ~3.6 deg outward
                                       (ICT's eyes, like the human angle kappa) */
    float head_R[9];                /* row-major: p_posed = head_R * p_unposed + head_t */
    float head_t[3];
    float neck_pivot[3];            /* unposed pivot of the head rotation */
    struct hm_head_cache *cache;    /* private: identity cache and scratch */
} hm_head;

/* A head for this model (constant arrays filled in, positions at the neutral mean head).
 * Returns NULL on out of memory. Caller frees with hm_head_free (before the model). */
hm_head *hm_head_new(const hm_model *m);
void hm_head_free(hm_head *h);

/* Evaluates the model into head, reusing its buffers (no allocation after the first call).
 * The identity part is cached: consecutive calls with the same identity skip it.
 * Gaze turns both eye shells (cornea and eyeball) about the eye centre and drives the eyeLook*
 * shapes at 30 degrees per unit weight so the lids follow; the tear line follows the lids.
 * Fails (without touching the head's constant arrays) on non-finite parameters, and (as bad
 * input, without writing pos/nrm/lm3d) if any evaluated vertex is non-finite or farther than
 * 1 km from the origin, so NaN never reaches the renderer. */
int hm_eval(const hm_model *m, const hm_params *p, hm_head *head, sp_err *err);

#endif
