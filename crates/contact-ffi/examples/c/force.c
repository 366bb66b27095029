/*
 * A contact force from C: zirconia's built-in table, the composite modulus of two zirconia
 * spheres in given orientations (eq 40, eq 62) and the Hertz force and stiffness (eq 41).
 *
 *   cargo build --release -p contact-ffi
 *   cc -I crates/contact-ffi/include crates/contact-ffi/examples/c/force.c \
 *      target/release/libcontact_ffi.a -lpthread -ldl -lm -o force && ./force
 */
#include <math.h>
#include <stdio.h>

#include "aniso_dem.h"

int main(void) {
    AnisoTable *zirconia = NULL;
    if (aniso_table_open_builtin("zirconia", &zirconia) != ANISO_OK) {
        fprintf(stderr, "open: %s\n", aniso_last_error());
        return 1;
    }
    /* Body 1 in its crystal frame; body 2 turned 90 degrees about the global z axis.
       Quaternions are (w, x, y, z), body to global. */
    const double h = sqrt(0.5);
    const double q1[4] = {1.0, 0.0, 0.0, 0.0};
    const double q2[4] = {h, 0.0, 0.0, h};
    /* The global unit normal from body 1 to body 2. */
    const double n[3] = {0.6, 0.0, 0.8};

    double e_star = 0.0, force = 0.0, stiffness = 0.0;
    if (aniso_composite_modulus(zirconia, q1, zirconia, q2, n, &e_star) != ANISO_OK ||
        /* Two spheres of radius 5 mm (composite radius 2.5 mm), overlap 1 micrometre. */
        aniso_sphere_force(e_star, 2.5e-3, 1e-6, &force, &stiffness) != ANISO_OK) {
        fprintf(stderr, "contact: %s\n", aniso_last_error());
        aniso_table_close(zirconia);
        return 1;
    }
    printf("composite modulus E* = %.6e Pa\n", e_star);
    printf("force F = %.6e N, stiffness dF/ddelta = %.6e N/m\n", force, stiffness);
    aniso_table_close(zirconia);
    return 0;
}
