/* hm_paths: where the ICT-FaceKit sources are found.
 * Order: the path the user gave, $ICT_FACEKIT_DIR, ../shared/ict-facekit beside the
 * checkout (SPHEAR_SOURCE_DIR/../shared/ict-facekit), SPHEAR_SOURCE_DIR/assets/ict-facekit
 * (a download verified by tools/fetch-ict.sh), /work/shared/ict-facekit. A directory
 * counts only if it holds FaceXModel/generic_neutral_mesh.obj(.gz). */
#ifndef HM_PATHS_H
#define HM_PATHS_H

#include <stddef.h>

#include "sp_err.h"

int hm_find_ict_dir(const char *user_path, char *out, size_t outsize, sp_err *err);

#endif
