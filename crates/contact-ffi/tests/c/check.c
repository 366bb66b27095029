/*
 * The C side of tests/c_abi.rs: opens zirconia's built-in table and prints, one per line as
 * "name value" with %.17g (which round-trips a double), moduli and a force for fixed
 * orientations, and the status and message of refused calls. The Rust test compares every
 * value with the contact-table API to the bit.
 */
#include <math.h>
#include <stdio.h>

#include "aniso_dem.h"

int main(void) {
    AnisoTable *t = NULL;
    if (aniso_table_open_builtin("zirconia", &t) != ANISO_OK) {
        printf("error %s\n", aniso_last_error());
        return 1;
    }
    const double h = sqrt(0.5);
    const double q1[4] = {1.0, 0.0, 0.0, 0.0};
    const double q2[4] = {h, 0.0, 0.0, h};           /* 90 degrees about z */
    const double q3[4] = {0.5, 0.5, 0.5, 0.5};       /* 120 degrees about (1, 1, 1) */
    const double n[3] = {0.6, 0.0, 0.8};

    double e = 0.0, f = 0.0, k = 0.0;
    int32_t s = aniso_body_modulus(t, q3, n, &e);
    printf("body %d %.17g\n", s, e);
    s = aniso_composite_modulus(t, q1, t, q2, n, &e);
    printf("composite %d %.17g\n", s, e);
    s = aniso_sphere_force(e, 2.5e-3, 1e-6, &f, &k);
    printf("force %d %.17g\n", s, f);
    printf("stiffness %d %.17g\n", s, k);
    s = aniso_composite_modulus(t, q3, NULL, NULL, n, &e);
    printf("wall %d %.17g\n", s, e);

    const double q1s[8] = {1.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5};
    const double q2s[8] = {h, 0.0, 0.0, h, 1.0, 0.0, 0.0, 0.0};
    const double ns[6] = {0.6, 0.0, 0.8, 0.0, 1.0, 0.0};
    double out[2] = {0.0, 0.0};
    s = aniso_composite_moduli(t, t, 2, q1s, q2s, ns, out);
    printf("batch0 %d %.17g\n", s, out[0]);
    printf("batch1 %d %.17g\n", s, out[1]);

    const double bad[4] = {1.0, 1.0, 0.0, 0.0};
    s = aniso_composite_modulus(t, q1, t, bad, n, &e);
    printf("refused %d %s\n", s, aniso_last_error());
    aniso_table_close(t);
    aniso_table_close(NULL);
    return 0;
}
