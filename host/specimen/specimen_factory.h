/* specimen_factory.h - a specimen model by name: --specimen elastic | dem[:preset] | csv:FILE */
#ifndef SPECIMEN_FACTORY_H
#define SPECIMEN_FACTORY_H

#include <stddef.h>               /* size_t */
#include <stdint.h>               /* uint64_t */
#include "host/common/settings.h" /* settings_t */
#include "specimen.h"             /* specimen_t */

/* The specimen a run gets when --specimen is not given. */
extern const char specimen_default_name[];

/* A new specimen, or NULL with a message naming what is wrong. */
specimen_t *specimen_create(const char *name, const settings_t *s, uint64_t seed, char *err, size_t err_len);

#endif /* SPECIMEN_FACTORY_H */
