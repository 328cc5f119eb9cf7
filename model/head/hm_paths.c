/* hm_paths: locating the ICT-FaceKit sources; see hm_paths.h. */
#include "hm_paths.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sp_file.h"
#include "sp_paths.h"

static int is_ict_dir(const char *dir)
{
    char p[4096];
    if (sp_pathf(p, sizeof p, "%s/FaceXModel/generic_neutral_mesh.obj.gz", dir)) return 0;
    if (sp_path_exists(p)) return 1;
    if (sp_pathf(p, sizeof p, "%s/FaceXModel/generic_neutral_mesh.obj", dir)) return 0;
    return sp_path_exists(p);
}

int hm_find_ict_dir(const char *user_path, char *out, size_t outsize, sp_err *err)
{
    if (user_path && *user_path) {
        if (!is_ict_dir(user_path))
            return sp_err_set(err, "%s: not an ICT-FaceKit directory (expected "
                              "FaceXModel/generic_neutral_mesh.obj or .obj.gz inside)", user_path);
        snprintf(out, outsize, "%s", user_path);
        return 0;
    }
    const char *cands[3];
    char beside[4096] = "", fetched[4096] = "";
    sp_err root_err = {{0}, SP_ERR_RUNTIME};
    if (sp_root_path("../shared/ict-facekit", beside, sizeof beside, &root_err)) beside[0] = 0;
    if (sp_root_path("assets/ict-facekit", fetched, sizeof fetched, &root_err)) fetched[0] = 0;
    cands[0] = getenv("ICT_FACEKIT_DIR");
    cands[1] = beside;
    cands[2] = fetched; /* where tools/fetch-ict.sh puts a verified download */
    for (int i = 0; i < 3; i++) {
        if (cands[i] && *cands[i] && is_ict_dir(cands[i])) {
            snprintf(out, outsize, "%s", cands[i]);
            return 0;
        }
    }
    if (!beside[0]) snprintf(beside, sizeof beside, "<data root>/../shared/ict-facekit (%s)", root_err.msg);
    return sp_err_set(err, "ICT-FaceKit sources not found: give --ict DIR, set ICT_FACEKIT_DIR, "
                      "place them at %s, or download and verify them with 'bash tools/fetch-ict.sh' "
                      "(github.com/ICT-VGL/ICT-FaceKit at commit "
                      "da5f95a607f5e6b37755b38d3385d7f2853732e5)", beside);
}
