/* fuzz_hair: libFuzzer target for the Cem Yuksel .hair reader (hr_hair_parse) on arbitrary
 * bytes. A file that parses must describe consistent strands: counts >= 1 summing to the point
 * total, first[] contiguous, every coordinate and thickness finite; then the strands are
 * resampled (hr_resample_polyline, what the importer does next). Anything else aborts.
 * Seeds: tests/hair/fuzz_seed (make_fuzz_seed.py); crashers kept in tests/hair/fuzz_regress. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "hr_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    hr_polys p;
    sp_err err;
    if (hr_hair_parse("fuzz.hair", data, size, &p, &err)) {
        if (err.kind != SP_ERR_INPUT && !strstr(err.msg, "out of memory")) abort();
        return 0;
    }
    long sum = 0;
    for (int i = 0; i < p.nstrands; i++) {
        if (p.count[i] < 1 || p.first[i] != sum) abort();
        sum += p.count[i];
    }
    if (sum != p.npoints) abort();
    for (long i = 0; i < p.npoints; i++)
        if (!isfinite(p.xyz[3 * i]) || !isfinite(p.xyz[3 * i + 1]) || !isfinite(p.xyz[3 * i + 2]) || !isfinite(p.thickness[i]))
            abort();
    float out[HR_NPTS * 3];
    for (int i = 0; i < p.nstrands && i < 64; i++) hr_resample_polyline(p.xyz + 3 * p.first[i], p.count[i], out);
    hr_polys_free(&p);
    return 0;
}
