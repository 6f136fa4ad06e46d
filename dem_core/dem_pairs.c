/* dem_pairs.c - the pair lists (see dem_pairs.h): every operation walks
 * DEM_PAIRS_FIELDS, each field where the list's kind has it. */
#include "dem_pairs.h"
#include <stdbool.h>    /* bool */
#include <stdlib.h>     /* realloc, free */
#include <string.h>     /* memcpy */

/* Spring state is saved and put back as doubles. */
#define STATE_IS_DOUBLE(type, name, kinds, state)                                                  \
    _Static_assert(!(state) || _Generic((type)0, double: 1, default: 0), #name " is spring state: double");
DEM_PAIRS_FIELDS(STATE_IS_DOUBLE)
#undef STATE_IS_DOUBLE

/* Does a list of this kind have a field of these kinds? */
static inline bool has(int kind, unsigned kinds)
{
    return (kinds >> kind) & 1u;
}

static int grow(void *pp, size_t cap, size_t elem)
{
    void **p = pp;
    void *q = realloc(*p, (cap ? cap : 1) * elem);
    if (q == NULL)
        return -1;
    *p = q;
    return 0;
}

void dem_pairs_init(dem_pairs_t *p, int kind)
{
    *p = (dem_pairs_t){ .kind = kind };
}

int dem_pairs_reserve(dem_pairs_t *p, size_t cap)
{
    if (cap <= p->cap)
        return 0;
    /* An array that grew before one failed is only larger: the capacity is
     * the smallest, and stays as it was. */
#define GROW(type, name, kinds, state)                                                             \
    if (has(p->kind, kinds) && grow(&p->name, cap, sizeof *p->name) != 0)                          \
        return -1;
    DEM_PAIRS_FIELDS(GROW)
#undef GROW
    p->cap = cap;
    return 0;
}

void dem_pairs_free(dem_pairs_t *p)
{
#define FREE(type, name, kinds, state) free(p->name);
    DEM_PAIRS_FIELDS(FREE)
#undef FREE
    dem_pairs_init(p, p->kind);
}

size_t dem_pairs_push(dem_pairs_t *p, uint32_t i, uint32_t j)
{
    if (p->n == p->cap && dem_pairs_reserve(p, 2 * p->cap + 64) != 0)
        return SIZE_MAX;
    const size_t k = p->n++;
    p->i[k] = i;
    p->j[k] = j;
    return k;
}

void dem_pairs_swap_remove(dem_pairs_t *p, size_t k)
{
    const size_t last = --p->n;
    if (k == last)
        return;
#define TAKE_LAST(type, name, kinds, state)                                                        \
    if (has(p->kind, kinds))                                                                       \
        p->name[k] = p->name[last];
    DEM_PAIRS_FIELDS(TAKE_LAST)
#undef TAKE_LAST
}

size_t dem_pairs_move(dem_pairs_t *dst, dem_pairs_t *src, size_t k)
{
    const size_t m = dem_pairs_push(dst, src->i[k], src->j[k]);
    if (m == SIZE_MAX)
        return SIZE_MAX;
#define COPY(type, name, kinds, state)                                                             \
    if (has(dst->kind, kinds) && has(src->kind, kinds))                                            \
        dst->name[m] = src->name[k];
    DEM_PAIRS_FIELDS(COPY)
#undef COPY
    dem_pairs_swap_remove(src, k);
    return m;
}

void dem_pairs_sort_run(dem_pairs_t *p, size_t lo, size_t hi)
{
    for (size_t a = lo + 1; a < hi; a++) {
        const uint32_t j = p->j[a];
        size_t b = a;
        while (b > lo && p->j[b - 1] > j)
            b--;
        if (b == a)
            continue;
        /* Pair a goes to b, and [b, a) one up. */
#define ROTATE(type, name, kinds, state)                                                           \
    if (has(p->kind, kinds)) {                                                                     \
        const type t = p->name[a];                                                                 \
        memmove(p->name + b + 1, p->name + b, (a - b) * sizeof *p->name);                          \
        p->name[b] = t;                                                                            \
    }
        DEM_PAIRS_FIELDS(ROTATE)
#undef ROTATE
    }
}

void dem_pairs_permute(dem_pairs_t *p, size_t k0, size_t n, const uint32_t *perm, void *scratch)
{
    /* Each field through scratch as bytes (n doubles hold n of any field). */
    unsigned char *t = scratch;
#define PERMUTE(type, name, kinds, state)                                                          \
    if (has(p->kind, kinds)) {                                                                     \
        for (size_t q = 0; q < n; q++)                                                             \
            memcpy(t + q * sizeof(type), p->name + k0 + perm[q], sizeof(type));                    \
        memcpy(p->name + k0, t, n * sizeof(type));                                                 \
    }
    DEM_PAIRS_FIELDS(PERMUTE)
#undef PERMUTE
}

size_t dem_pairs_state_len(const dem_pairs_t *p)
{
    size_t fields = 0;
#define COUNT(type, name, kinds, state) fields += (state) && has(p->kind, kinds);
    DEM_PAIRS_FIELDS(COUNT)
#undef COUNT
    return fields * p->n;
}

double *dem_pairs_state_save(const dem_pairs_t *p, double *w)
{
#define SAVE(type, name, kinds, state)                                                             \
    if ((state) && has(p->kind, kinds)) {                                                          \
        if (p->n > 0) /* an empty list may have no arrays yet */                                   \
            memcpy(w, p->name, p->n * sizeof *w);                                                  \
        w += p->n;                                                                                 \
    }
    DEM_PAIRS_FIELDS(SAVE)
#undef SAVE
    return w;
}

const double *dem_pairs_state_load(dem_pairs_t *p, const double *w)
{
#define LOAD(type, name, kinds, state)                                                             \
    if ((state) && has(p->kind, kinds)) {                                                          \
        if (p->n > 0)                                                                              \
            memcpy(p->name, w, p->n * sizeof *w);                                                  \
        w += p->n;                                                                                 \
    }
    DEM_PAIRS_FIELDS(LOAD)
#undef LOAD
    return w;
}
