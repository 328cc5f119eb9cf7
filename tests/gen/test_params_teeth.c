/* Missing teeth are drawn once per sample (smp_draw) and used everywhere: the appearance maps
 * (ap_maps.teeth[k].missing, what `sphear-gen appearance` shows), the rendered geometry and the
 * annotation's missing_teeth are the same set. (Before, the pipeline and ap_maps.c drew them
 * from different seeds, so the maps and the dataset dropped different teeth.) */
#include <cJSON.h>
#include <string.h>

#include "jw.h"
#include "pipeline.h"
#include "recipe.h"
#include "sample.h"
#include "sp_paths.h"
#include "sp_file.h"
#include "sp_test.h"
#include "write.h"

static const char text[] =
    "[image]\nwidth = 64\nheight = 64\nspp = 1\nmax_depth = 1\n"
    "[head]\nexpression = \"jaw_open\"\n[hair]\nstyle = \"bald\"\n"
    "[teeth]\nmissing_prob = { uniform = [0.2, 0.6] }\n[lighting]\nhdri = \"studio\"\n";

int main(void)
{
    if (!sp_path_exists(SP_BLENDER_HDRI_DIR "/studio.exr")) {
        printf("SKIP: %s/studio.exr missing (blender-data)\n", SP_BLENDER_HDRI_DIR);
        return 77;
    }
    sp_err err;
    hm_model *m;
    REQUIRE(hm_model_load(sp_test_env("SPHEAR_MODEL", "assets/sphear-head.safetensors"), &m, &err) == 0, "%s", err.msg);
    rcp_recipe *r;
    REQUIRE(rcp_load_string(text, sizeof text - 1, "teeth.toml", NULL, NULL, 0, &r, &err) == 0, "%s", err.msg);
    pl_pipeline *pl = pl_new(r, m, 0, &err);
    REQUIRE(pl, "%s", err.msg);
    smp_sample s;
    REQUIRE(smp_init(&s, r, &err) == 0, "%s", err.msg);
    int dropped = 0, samples_with = 0;
    for (uint64_t i = 0; i < 4; i++) {
        const pl_result *res;
        REQUIRE(smp_draw(&s, 3, i, &err) == 0 && pl_run(pl, &s, &res, &err) == 0, "%s", err.msg);
        int n = 0, same_maps = 1, same_draw = 1;
        for (int k = 0; k < HM_N_TEETH; k++) {
            same_maps &= res->missing_teeth[k] == res->maps->teeth[k].missing;
            same_draw &= res->missing_teeth[k] == s.appearance.ap.teeth_missing_which[k];
            n += res->missing_teeth[k];
        }
        CHECK(same_maps, "sample %llu: the dataset's missing teeth equal what the appearance maps dropped",
              (unsigned long long)i);
        CHECK(same_draw, "sample %llu: both are the sample's draw", (unsigned long long)i);
        /* the annotation says the same */
        jw w;
        jw_init(&w);
        wr_annotation(&w, res, "images/x.png");
        cJSON *j = cJSON_Parse(w.buf);
        const cJSON *mt = cJSON_GetObjectItemCaseSensitive(j, "missing_teeth"), *it;
        int listed = 0, agree = cJSON_IsArray(mt);
        cJSON_ArrayForEach(it, mt) {
            int k = (int)it->valuedouble;
            agree &= k >= 0 && k < HM_N_TEETH && res->maps->teeth[k].missing;
            listed++;
        }
        CHECK(agree && listed == n, "sample %llu: annotation's missing_teeth (%d) = the maps' (%d)",
              (unsigned long long)i, listed, n);
        cJSON_Delete(j);
        jw_free(&w);
        dropped += n;
        samples_with += n > 0;
        printf("sample %llu: %d teeth missing\n", (unsigned long long)i, n);
    }
    CHECK(samples_with >= 3, "the recipe drops teeth (%d of 4 samples, %d teeth)", samples_with, dropped);
    smp_free(&s);
    pl_free(pl);
    rcp_free(r);
    hm_model_free(m);
    return sp_test_result();
}
