/* version.h - the software's version, for `tensile --version` and the report's
 * machine identity (a report names the software that produced it). */
#ifndef VERSION_H
#define VERSION_H

#define TENSILE_VERSION "0.1.0"

#endif /* VERSION_H */
