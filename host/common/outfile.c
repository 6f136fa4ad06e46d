/* outfile.c - output files that appear whole or not at all (see outfile.h). */
#include "outfile.h"
#include <errno.h>    /* errno */
#include <string.h>   /* strlen */
#include <sys/stat.h> /* mkdir */
#include <unistd.h>   /* unlink */

int outfile_open(outfile_t *f, const char *dir, const char *name)
{
    f->fp = NULL;
    if ((size_t)snprintf(f->final_path, sizeof f->final_path, "%s/%s", dir, name) >= sizeof f->final_path ||
        (size_t)snprintf(f->part_path, sizeof f->part_path, "%s/.%s.part", dir, name) >= sizeof f->part_path) {
        errno = ENAMETOOLONG;
        return -1;
    }
    f->fp = fopen(f->part_path, "w");
    return f->fp ? 0 : -1;
}

int outfile_commit(outfile_t *f)
{
    if (!f->fp)
        return -1;
    int bad = ferror(f->fp);
    bad |= fclose(f->fp) != 0;
    f->fp = NULL;
    if (bad || rename(f->part_path, f->final_path) != 0) {
        int saved = errno;
        unlink(f->part_path);
        errno = saved ? saved : EIO;
        return -1;
    }
    return 0;
}

void outfile_discard(outfile_t *f)
{
    if (!f->fp)
        return;
    fclose(f->fp);
    f->fp = NULL;
    unlink(f->part_path);
}

int make_dirs(const char *path)
{
    char buf[4096];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf) {
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(buf, path, n + 1);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return -1;
        *p = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return -1;
    struct stat st;
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode)) {
        errno = ENOTDIR;
        return -1;
    }
    return 0;
}
