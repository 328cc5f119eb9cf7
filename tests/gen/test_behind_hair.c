/* outputs.mask_behind_hair: the masks carry a second label/template plane of the head with
 * the strands removed. Where the visible label is hair, the plane behind shows head surface
 * (scalp, skin, ...) or background, never a strand; where no strand is in front, both planes
 * agree. */
#include <stdlib.h>
#include <string.h>

#include "exr.h"
#include "gen_util.h"
#include "sp_labels.h"

static const char recipe_text[] =
    "[dataset]\nname = \"bh\"\ncount = 1\nseed = 3\n"
    "[image]\nwidth = 96\nheight = 96\nspp = 2\nmax_depth = 2\n"
    "[outputs]\nmasks = true\nmask_behind_hair = true\n"
    "[hair]\nstyle = \"bob\"\n";

/* Labels only strands carry (the brow labels also name the skin under the brows). */
static int is_strand(uint32_t l)
{
    return l == SP_LABEL_HAIR || l == SP_LABEL_EYELASHES || l == SP_LABEL_FACIAL_HAIR;
}

int main(void)
{
    const char *bin = sp_test_need_env("SPHEAR_BIN");
    char root[4096], rp[4200], mp[4300];
    sp_pathf(root, sizeof root, "%s/test_gen_behind_hair", sp_test_env("TMPDIR_TEST", "."));
    REQUIRE(gu_run(NULL, "rm -rf %s && mkdir -p %s", root, root) == 0, "mkdir");
    sp_pathf(rp, sizeof rp, "%s/bh.toml", root);
    sp_err err;
    REQUIRE(sp_file_write_atomic(rp, recipe_text, sizeof recipe_text - 1, &err) == 0, "%s", err.msg);
    REQUIRE(gu_run(NULL, "%s %s -o %s/out", bin, rp, root) == 0, "run failed");
    sp_pathf(mp, sizeof mp, "%s/out/masks/000000.exr", root);
    int w, h;
    exr_type ty;
    void *front, *back, *bx;
    REQUIRE(exr_read(mp, "label", &w, &h, &ty, &front, &err) == 0, "%s", err.msg);
    REQUIRE(exr_read(mp, "behind_hair.label", &w, &h, &ty, &back, &err) == 0, "%s", err.msg);
    REQUIRE(exr_read(mp, "behind_hair.tmpl.X", &w, &h, &ty, &bx, &err) == 0, "%s", err.msg);
    const uint32_t *f = front, *b = back;
    int hair = 0, under_head = 0, strand_behind = 0, same = 0, nonhair = 0;
    for (int i = 0; i < w * h; i++) {
        strand_behind += is_strand(b[i]);
        if (is_strand(f[i])) {
            hair++;
            under_head += b[i] != SP_LABEL_BACKGROUND;
        } else {
            nonhair++;
            same += f[i] == b[i];
        }
    }
    printf("%d hair pixels, %d of them over head surface; %d of %d other pixels agree\n", hair,
           under_head, same, nonhair);
    CHECK(hair > 200, "a bob covers part of the image (%d hair pixels)", hair);
    CHECK(strand_behind == 0, "no strand label behind the hair (%d)", strand_behind);
    /* a bob's volume reaches past the head's outline: part of it hides background only */
    CHECK(under_head * 10 > hair, "hair pixels hide head surface (%d of %d)", under_head, hair);
    CHECK(same * 100 >= nonhair * 99, "without hair in front the planes agree (%d of %d)", same, nonhair);
    free(front);
    free(back);
    free(bx);
    return sp_test_result();
}
