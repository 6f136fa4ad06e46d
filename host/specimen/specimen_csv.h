/* specimen_csv.h - a specimen that replays a measured or digitized curve.
 *
 * The force is the curve's, interpolated linearly at the grips' elongation;
 * below the first point the first segment's line goes on (compression too);
 * past the last point the specimen has broken for good and carries nothing.
 * So a curve goes through the whole machine: drive, frame, grips (their toe
 * adds to the curve's own), load cell and firmware. */
#ifndef SPECIMEN_CSV_H
#define SPECIMEN_CSV_H

#include <stddef.h>    /* size_t */
#include "specimen.h"  /* specimen_t */

/* From a CSV file (see csv_curve.h for its form), or NULL with a message. */
specimen_t *specimen_csv_create(const char *path, char *err, size_t err_len);

#endif /* SPECIMEN_CSV_H */
