/* mps2_libc.c - the four memory functions the compiler and the firmware call
 * (string.h's memcpy, memset, memmove, memcmp), so that the board links with
 * no C library at all (-nostdlib). memcpy and memset go a word at a time
 * where both ends are word-aligned (the firmware's structs are), bytes
 * otherwise: the tick's frame packing and struct copies go through them. */
#include <stddef.h> /* size_t */
#include <stdint.h> /* uint32_t, uintptr_t */
#include <string.h> /* the declarations implemented here */

void *memcpy(void *restrict dst, const void *restrict src, size_t n)
{
    unsigned char *d = dst;
    const unsigned char *s = src;
    if ((((uintptr_t)d | (uintptr_t)s) & 3U) == 0) {
        /* may_alias: the words copied are any type's bytes */
        typedef uint32_t __attribute__((may_alias)) word_t;
        for (; n >= 4; n -= 4, d += 4, s += 4)
            *(word_t *)d = *(const word_t *)s;
    }
    while (n--)
        *d++ = *s++;
    return dst;
}

void *memmove(void *dst, const void *src, size_t n)
{
    unsigned char *d = dst;
    const unsigned char *s = src;
    if (d < s)
        while (n--)
            *d++ = *s++;
    else
        while (n--)
            d[n] = s[n];
    return dst;
}

void *memset(void *dst, int value, size_t n)
{
    unsigned char *d = dst;
    if (((uintptr_t)d & 3U) == 0) {
        typedef uint32_t __attribute__((may_alias)) word_t;
        const uint32_t w = 0x01010101U * (unsigned char)value;
        for (; n >= 4; n -= 4, d += 4)
            *(word_t *)d = w;
    }
    while (n--)
        *d++ = (unsigned char)value;
    return dst;
}

int memcmp(const void *a, const void *b, size_t n)
{
    const unsigned char *x = a, *y = b;
    for (; n--; x++, y++)
        if (*x != *y)
            return *x < *y ? -1 : 1;
    return 0;
}
