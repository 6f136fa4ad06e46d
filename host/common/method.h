/* method.h - test methods: the keys of a test saved to and loaded from a text file.
 *
 * A method is what a lab keeps per test standard and specimen: speed,
 * preload, the modulus window and method, the yield and break criteria, the
 * specimen's dimensions, the load cell. Its file (docs/methods.md):
 *
 *     # a comment, to the end of the line
 *     speed_mm_per_min = 5      # KEY = VALUE, in the unit the key names
 *
 * Every KEY is one of `tensile params` (the same KEY=VALUE as --set takes,
 * with spaces allowed around '='), each at most once. A file is taken whole
 * or not at all: the first bad line (unknown key, bad or out-of-range value,
 * a key twice, no '=') is an error naming the file and the line, and the
 * settings are left as they were. A key the user gave with --set keeps the
 * --set value, before or after --method. One module for every command that
 * takes --method (run, console, plant, method save). */
#ifndef METHOD_H
#define METHOD_H

#include <stddef.h>   /* size_t */
#include <stdio.h>    /* FILE */
#include "settings.h" /* settings_t */

/* Load the method file path into s (s->method_file, the *_from_method
 * marks). 0, or -1 with "FILE:LINE: what" (or "FILE: what") in err and s
 * unchanged. A second method file is refused. */
int method_load(settings_t *s, const char *path, char *err, size_t err_len);

/* The method file of s: every method key (method_key_count) with its current
 * value, then every other key the user set (--set, or the method loaded),
 * each with its unit, range and meaning as a comment. method_load() of what
 * it writes gives back the same values. */
void method_write(FILE *fp, const settings_t *s);

/* The method's keys, in the file's order. */
size_t method_key_count(void);
const char *method_key(size_t i);

/* For report.txt: the method's source and every key method_write() would
 * write, key=value, in lines of at most width characters, each but the
 * first starting with indent; a key set by --set over the file (or over the
 * defaults) is marked '*'. */
void method_write_echo(FILE *fp, const settings_t *s, const char *indent, size_t width);

#endif /* METHOD_H */
