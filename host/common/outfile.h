/* outfile.h - output files that appear whole or not at all.
 *
 * A run writes DIR/.NAME.part and renames it to DIR/NAME only when the run
 * commits, so a script never reads half a file and a refused run leaves none. */
#ifndef OUTFILE_H
#define OUTFILE_H

#include <stdio.h> /* FILE */

typedef struct {
    FILE *fp;
    char final_path[4096];
    char part_path[4096];
} outfile_t;

/* 0, or -1 with errno set. */
int outfile_open(outfile_t *f, const char *dir, const char *name);
/* Close and rename into place; 0, or -1 (the part file is removed). */
int outfile_commit(outfile_t *f);
/* Close and remove the part file (no-op when not open). */
void outfile_discard(outfile_t *f);

/* mkdir -p; 0 or -1 with errno. */
int make_dirs(const char *path);

#endif /* OUTFILE_H */
