/* specimen.h - what the plant asks of a virtual specimen (elastic, DEM, CSV curve).
 *
 * The plant moves the moving grip and reads the grip force back once per tick;
 * a specimen model is anything that answers that. SI units throughout. */
#ifndef SPECIMEN_H
#define SPECIMEN_H

#include <stdbool.h> /* bool */
#include <stddef.h>  /* size_t */

typedef struct specimen specimen_t;

typedef struct {
    const char *name;
    /* Advance by dt_s with the grips elongation_m apart from their unloaded
     * start; returns the tensile force on the grips in N (compression < 0). */
    double (*step)(specimen_t *s, double elongation_m, double dt_s);
    /* Tangent stiffness in N/m near the present state: the plant uses it to
     * solve the specimen in series with the frame and grips. */
    double (*stiffness)(const specimen_t *s);
    /* True once the specimen has fractured (ground truth for the tests). */
    bool (*broken)(const specimen_t *s);
    void (*destroy)(specimen_t *s);
} specimen_ops_t;

struct specimen {
    const specimen_ops_t *ops;
};

#endif /* SPECIMEN_H */
