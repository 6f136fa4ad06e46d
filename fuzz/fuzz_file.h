/* fuzz_file.h - a fuzz input as a file, for readers that take a path: the
 * bytes in a memfd (no disk), its path /proc/self/fd/N. fuzz_as_file()
 * returns the fd (close it after), or -1 when it could not be made. */
#ifndef FUZZ_FILE_H
#define FUZZ_FILE_H

#define _GNU_SOURCE          /* memfd_create */
#include <stddef.h>          /* size_t */
#include <stdint.h>          /* uint8_t */
#include <stdio.h>           /* snprintf */
#include <sys/mman.h>        /* memfd_create */
#include <unistd.h>          /* write, close */

static inline int fuzz_as_file(const uint8_t *data, size_t size, char *path, size_t n)
{
    int fd = memfd_create("fuzz", 0);
    if (fd < 0)
        return -1;
    size_t done = 0;
    while (done < size) {
        ssize_t w = write(fd, data + done, size - done);
        if (w <= 0) {
            close(fd);
            return -1;
        }
        done += (size_t)w;
    }
    snprintf(path, n, "/proc/self/fd/%d", fd);
    return fd;
}

#endif /* FUZZ_FILE_H */
