/* hm_paths: where the ICT-FaceKit sources are found.
 * Order: the path the user gave, $ICT_FACEKIT_DIR, <root>/../shared/ict-facekit (a shared
 * folder beside the checkout), <root>/assets/ict-facekit (a download verified by
 * tools/fetch-ict.sh), where <root> is the data root of base/sp_paths.h (sp_root_dir: $SPHEAR_ROOT
 * or found from the executable). A directory counts only if it holds
 * FaceXModel/generic_neutral_mesh.obj(.gz). */
#ifndef HM_PATHS_H
#define HM_PATHS_H

#include <stddef.h>

#include "sp_err.h"

int hm_find_ict_dir(const char *user_path, char *out, size_t outsize, sp_err *err);

#endif
