/* fm_canon: MediaPipe's canonical FaceMesh geometry, decoded from the npm package
 * @mediapipe/face_mesh@0.4.1657299874 (Apache-2.0): the bytes of
 * geometry_pipeline_metadata_landmarks.binarypb inside face_mesh_solution_packed_assets.data,
 * located by the "start"/"end" offsets that face_mesh_solution_packed_assets_loader.js lists.
 * The protobuf (mediapipe.face_geometry.GeometryPipelineMetadata) holds canonical_mesh = 1
 * (Mesh3d: vertex_type = 1, primitive_type = 2, vertex_buffer = 3 (x,y,z,u,v per vertex, cm),
 * index_buffer = 4); it is decoded here with a small varint/fixed32 reader of our own. */
#ifndef FM_CANON_H
#define FM_CANON_H

#include <stdint.h>

#include "sp_err.h"

#define FM_NV 468
#define FM_NT 898

typedef struct fm_canon {
    int nv, nt;
    float v[3 * FM_NV];      /* cm, MediaPipe canonical frame (+y up, +z out of the face) */
    float uv[2 * FM_NV];
    uint32_t tris[3 * FM_NT];
} fm_canon;

/* data_path: face_mesh_solution_packed_assets.data; its _loader.js must sit beside it. */
int fm_canon_load(const char *data_path, fm_canon *out, sp_err *err);
/* Decodes a GeometryPipelineMetadata message (for tests and fuzzing). */
int fm_canon_decode(const unsigned char *buf, size_t len, fm_canon *out, sp_err *err);
static inline void fm_canon_free(fm_canon *c) { (void)c; }

#endif
