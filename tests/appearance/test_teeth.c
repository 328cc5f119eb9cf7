/* test_teeth: which teeth are missing.
 * The selection must be deterministic per seed, honour its probability statistically (each
 * tooth's frequency over many seeds within 4 sigma of prob * w_k, the count's mean within
 * 4 sigma of its expectation), favour third molars over canines, and reject bad probabilities. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ap.h"
#include "sp_test.h"

int main(void)
{
    uint8_t a[AP_N_TEETH], b[AP_N_TEETH];
    double wsum = 0;
    for (int k = 0; k < AP_N_TEETH; k++) wsum += ap_tooth_missing_weight(k);
    CHECK(fabs(wsum / AP_N_TEETH - 1.0) < 1e-5, "weights must average 1 (%g)", wsum / AP_N_TEETH);
    CHECK(ap_tooth_missing_weight(0) > ap_tooth_missing_weight(5) * 4, "third molar vs canine weight");
    CHECK(ap_tooth_missing_weight(0) == ap_tooth_missing_weight(15) && ap_tooth_missing_weight(16) == ap_tooth_missing_weight(31),
          "left/right symmetric");

    CHECK(ap_teeth_missing(0.0f, 1, a) == 0, "prob 0 drops teeth");
    CHECK(ap_teeth_missing(-0.1f, 1, a) == -1 && ap_teeth_missing(1.5f, 1, a) == -1 && ap_teeth_missing(NAN, 1, a) == -1,
          "bad probabilities accepted");
    int n1 = ap_teeth_missing(0.2f, 1234, a), n2 = ap_teeth_missing(0.2f, 1234, b);
    CHECK(n1 == n2 && !memcmp(a, b, sizeof a), "not deterministic per seed");
    int differ = 0;
    for (uint64_t s = 0; s < 50; s++) {
        ap_teeth_missing(0.2f, s, b);
        differ += memcmp(a, b, sizeof a) != 0;
    }
    CHECK(differ > 40, "seeds give the same selection (%d of 50 differ)", differ);
    /* monotone in prob for a fixed seed: a tooth missing at p stays missing at p' > p */
    ap_teeth_missing(0.1f, 77, a);
    ap_teeth_missing(0.2f, 77, b);
    for (int k = 0; k < AP_N_TEETH; k++) CHECK(!a[k] || b[k], "tooth %d missing at 0.1 but not at 0.2", k);

    const int N = 20000;
    const float prob = 0.05f;
    static int freq[AP_N_TEETH];
    double sum = 0, sum2 = 0;
    for (int s = 0; s < N; s++) {
        int n = ap_teeth_missing(prob, (uint64_t)s * 7919u + 3u, a);
        sum += n;
        sum2 += (double)n * n;
        for (int k = 0; k < AP_N_TEETH; k++) freq[k] += a[k];
    }
    double expect = 0, var = 0;
    int bad = 0;
    for (int k = 0; k < AP_N_TEETH; k++) {
        double pk = prob * ap_tooth_missing_weight(k);
        expect += pk;
        var += pk * (1 - pk);
        double sd = sqrt(pk * (1 - pk) / N), f = (double)freq[k] / N;
        if (fabs(f - pk) > 4 * sd) { bad++; fprintf(stderr, "tooth %d: frequency %.4f, expected %.4f +- %.4f\n", k, f, pk, sd); }
    }
    double mean = sum / N;
    printf("prob %.2f: mean %.3f teeth missing (expected %.3f), third molars %.3f, canines %.3f\n", prob, mean, expect,
           (double)freq[0] / N, (double)freq[5] / N);
    CHECK(bad == 0, "%d teeth off their probability", bad);
    CHECK(fabs(mean - expect) < 4 * sqrt(var / N), "mean count %.3f vs %.3f", mean, expect);
    CHECK(fabs(expect - prob * AP_N_TEETH) < 1e-4, "expected count is prob * 32 below the clamp");
    CHECK(freq[0] > 3 * freq[5], "third molars must go more often than canines");
    return sp_test_result();
}
