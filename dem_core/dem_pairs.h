/* dem_pairs.h - lists of particle pairs and their springs: intact bonds, broken
 * bonds, neighbour pairs.
 *
 * SoA, so that the force loops stream through memory. Every field is named once,
 * in DEM_PAIRS_FIELDS, and every operation here walks that list: a new field is
 * one line there, and no copy of a pair can forget it. A list's kind says which
 * fields it has; the others stay NULL. The bottom of dem_core: it knows nothing
 * of the model. */
#ifndef DEM_PAIRS_H
#define DEM_PAIRS_H

#include <stddef.h>     /* size_t */
#include <stdint.h>     /* uint8_t, uint32_t, SIZE_MAX */

/* The kinds of list. */
#define DEM_PAIRS_CONTACT 0   /* neighbour pairs, never bonded */
#define DEM_PAIRS_BOND 1      /* intact contact bonds */
#define DEM_PAIRS_PBOND 2     /* intact parallel bonds */
#define DEM_PAIRS_BROKEN 3    /* broken bonds: contacts for good */

/* Which kinds have a field: one bit per kind. */
#define DEM_PAIRS_IN_ALL 0xFu
#define DEM_PAIRS_IN_BONDS ((1u << DEM_PAIRS_BOND) | (1u << DEM_PAIRS_PBOND))
#define DEM_PAIRS_IN_PBOND (1u << DEM_PAIRS_PBOND)
#define DEM_PAIRS_IN_BROKEN (1u << DEM_PAIRS_BROKEN)
#define DEM_PAIRS_IN_ID (DEM_PAIRS_IN_BONDS | DEM_PAIRS_IN_BROKEN)
#define DEM_PAIRS_IN_TOUCH ((1u << DEM_PAIRS_CONTACT) | (1u << DEM_PAIRS_BROKEN))

/* Every field: X(type, name, kinds that have it, spring state). Spring state
 * (double) is what the force passes change every step: dem_group_response
 * saves it and puts it back. */
#define DEM_PAIRS_FIELDS(X)                                                                        \
    X(uint32_t, i, DEM_PAIRS_IN_ALL, 0)      /* internal particle indices, i < j */                \
    X(uint32_t, j, DEM_PAIRS_IN_ALL, 0)                                                            \
    X(double, rest, DEM_PAIRS_IN_ALL, 0)     /* rest length: bond's length when made, or ri + rj */ \
    X(double, lever, DEM_PAIRS_IN_ALL, 0)    /* ri / (ri + rj): where along the axis the contact sits */ \
    X(double, fsx, DEM_PAIRS_IN_ALL, 1)      /* shear force on i (contact spring) */               \
    X(double, fsy, DEM_PAIRS_IN_ALL, 1)                                                            \
    X(double, fsz, DEM_PAIRS_IN_ALL, 1)                                                            \
    /* bonds only */                                                                               \
    X(double, sn, DEM_PAIRS_IN_BONDS, 0)     /* strengths: N (contact bond) or Pa (parallel bond) */ \
    X(double, ss, DEM_PAIRS_IN_BONDS, 0)                                                           \
    X(uint32_t, id, DEM_PAIRS_IN_ID, 0)      /* bond id at creation (stable, for output) */        \
    /* parallel bonds only */                                                                      \
    X(double, pr, DEM_PAIRS_IN_PBOND, 0)     /* bond radius */                                     \
    X(double, pfx, DEM_PAIRS_IN_PBOND, 1)    /* bond shear force on i */                           \
    X(double, pfy, DEM_PAIRS_IN_PBOND, 1)                                                          \
    X(double, pfz, DEM_PAIRS_IN_PBOND, 1)                                                          \
    X(double, mbx, DEM_PAIRS_IN_PBOND, 1)    /* bending moment on i */                             \
    X(double, mby, DEM_PAIRS_IN_PBOND, 1)                                                          \
    X(double, mbz, DEM_PAIRS_IN_PBOND, 1)                                                          \
    X(double, mt, DEM_PAIRS_IN_PBOND, 1)     /* twisting moment on i, along the axis */            \
    /* contacts (neighbour pairs, broken bonds): the last force pass's result, */                 \
    /* computed on any thread and added to the spheres by the threads that own them */            \
    X(uint8_t, touch, DEM_PAIRS_IN_TOUCH, 0) /* 0 apart, 1 in touch, 2 in touch and compressed */  \
    X(double, ofx, DEM_PAIRS_IN_TOUCH, 0)    /* force on i (-F on j) */                            \
    X(double, ofy, DEM_PAIRS_IN_TOUCH, 0)                                                          \
    X(double, ofz, DEM_PAIRS_IN_TOUCH, 0)                                                          \
    X(double, oqx, DEM_PAIRS_IN_TOUCH, 0)    /* n x Fs: times each side's lever, the torques */    \
    X(double, oqy, DEM_PAIRS_IN_TOUCH, 0)                                                          \
    X(double, oqz, DEM_PAIRS_IN_TOUCH, 0)                                                          \
    X(double, oai, DEM_PAIRS_IN_TOUCH, 0)    /* lever arms of i and j */                           \
    X(double, oaj, DEM_PAIRS_IN_TOUCH, 0)                                                          \
    X(double, oe, DEM_PAIRS_IN_TOUCH, 0)     /* twice its strain energy, when compressed */        \
    /* broken bonds only */                                                                        \
    X(double, t_break, DEM_PAIRS_IN_BROKEN, 0) /* model time of the break */                       \
    X(uint8_t, mode, DEM_PAIRS_IN_BROKEN, 0)   /* 1 tension, 2 shear */

typedef struct {
    size_t n, cap;
#define DEM_PAIRS_MEMBER(type, name, kinds, state) type *name;
    DEM_PAIRS_FIELDS(DEM_PAIRS_MEMBER)
#undef DEM_PAIRS_MEMBER
    int kind;                 /* DEM_PAIRS_*: the fields it has */
} dem_pairs_t;

/* An empty list of a kind (no memory yet). */
void dem_pairs_init(dem_pairs_t *p, int kind);

/* Room for cap pairs. 0, or -1 when out of memory (the pairs and the capacity
 * stay as they were). */
int dem_pairs_reserve(dem_pairs_t *p, size_t cap);

/* Frees the arrays: an empty list of the same kind. */
void dem_pairs_free(dem_pairs_t *p);

/* Appends the pair (i, j), growing the list when full; its other fields are
 * the caller's to set. Its index, or SIZE_MAX when out of memory. */
size_t dem_pairs_push(dem_pairs_t *p, uint32_t i, uint32_t j);

/* Removes pair k: the last pair takes its place. */
void dem_pairs_swap_remove(dem_pairs_t *p, size_t k);

/* Moves pair k of src to the end of dst with every field both kinds have (the
 * fields only dst has are the caller's to set), and removes it from src as
 * dem_pairs_swap_remove does. Its index in dst, or SIZE_MAX when out of memory
 * (nothing moved). */
size_t dem_pairs_move(dem_pairs_t *dst, dem_pairs_t *src, size_t k);

/* Sorts the pairs [lo, hi) by j, every field with its pair (insertion: for the
 * short runs of one i that the pair searches make). */
void dem_pairs_sort_run(dem_pairs_t *p, size_t lo, size_t hi);

/* Reorders the pairs [k0, k0 + n): the one at k0 + q is the one that was at
 * k0 + perm[q]. scratch: room for n doubles. */
void dem_pairs_permute(dem_pairs_t *p, size_t k0, size_t n, const uint32_t *perm, void *scratch);

/* The spring state of the list's pairs: how many doubles it is, and a copy of
 * it to w and back from w (each returns w past what it used). */
size_t dem_pairs_state_len(const dem_pairs_t *p);
double *dem_pairs_state_save(const dem_pairs_t *p, double *w);
const double *dem_pairs_state_load(dem_pairs_t *p, const double *w);

#endif /* DEM_PAIRS_H */
