/* record.h - the pull's force-extension curve in bounded memory: a decimated record with a fine head.
 *
 * Every sample of the pull goes in; REC_POINTS points come out, each the mean
 * extension and mean force of 2^shift consecutive samples (a box-car mean: the
 * point lies on the curve wherever the curve is straight over it, and the
 * load cell's noise falls by the square root of the samples in it).
 *
 * When the record is full, neighbouring points are merged in pairs and the
 * samples per point double, so any length of test fits, at a resolution of
 * 1/128 to 1/256 of it. That alone would thin out the start of a long test,
 * where the modulus and the toe are measured, so the start is kept apart: the
 * head, the points up to an extension given at rec_init() (the analysis asks
 * for the modulus window's upper strain plus 1 %), is frozen once the curve
 * has passed it, with at most REC_POINTS / 2 points (at least REC_POINTS / 4
 * unless the test reached it sooner); from then on only the tail, the points
 * after the head, is merged. So the head always resolves its strain range
 * with 64..128 points, whatever the test's length, and the tail the rest of
 * the test with at least 64.
 *
 * Force resolution: a point's force is kept in the record's unit of 2^-f_shift
 * mN (REC_FORCE_SHIFT_MAX = 8 at most), chosen at rec_init() as fine as twice
 * the load cell's capacity allows in int32 (10 kN: 1/64 mN; 100 N: 1/256 mN;
 * 1 MN: 1 mN). A whole-mN mean would put up to 0.5 mN of rounding into each
 * end of a chord, 0.07 % of the paper's 1.5 N modulus window.
 *
 * Rounding: the mean of 2^k samples and the merge of two points round to
 * nearest, halves to even, so repeated merging has no bias (halves away from
 * zero would add +1/4 unit per merge on average). The sums cannot overflow:
 * at most 2^25 samples of int32 go into a point (a 2^32-sample test, 49 days,
 * in the tail's 2^7 points or more), below 2^57. */
#ifndef RECORD_H
#define RECORD_H

#include <stdint.h> /* int32_t, int64_t, uint16_t, uint32_t */

#define REC_POINTS 256 /* a power of two; 2 KiB */
#define REC_FORCE_SHIFT_MAX 8 /* 1/256 mN: finer than any cell's count here */

typedef struct {
    int32_t ext_nm;
    int32_t force;   /* in the record's unit, 2^-f_shift mN */
} rec_point_t;

typedef struct {
    rec_point_t pt[REC_POINTS];
    uint16_t count;         /* points in pt[] */
    uint16_t head;          /* pt[0..head) frozen; 0 while the head still grows */
    uint8_t shift;          /* samples per new point = 2^shift */
    uint8_t head_shift;     /* the head's, once frozen */
    uint8_t f_shift;        /* force unit: 2^-f_shift mN */
    int32_t head_until_nm;  /* the head freezes once a point reaches this extension */
    int64_t sum_ext_nm;     /* the point being gathered */
    int64_t sum_force_mN;
    uint32_t gathered;      /* samples in it */
    uint32_t samples;       /* samples taken in all */
} rec_t;

/* capacity_mN: the load cell's capacity (the force unit is chosen from it). */
void rec_init(rec_t *r, int32_t head_until_nm, int64_t capacity_mN);
/* A force in mN as the record keeps it, saturated, and back (rounded). */
int32_t rec_force_from_mN(const rec_t *r, int64_t force_mN);
int32_t rec_force_to_mN(const rec_t *r, int64_t force);
/* One sample: a few additions; a merge (REC_POINTS / 2 point means) when full. */
void rec_add(rec_t *r, int32_t ext_nm, int32_t force_mN);
/* The end of the test: the samples gathered so far become the last point. */
void rec_flush(rec_t *r);
/* How many leading points hold only the first `samples` samples (a point
 * holds 2^head_shift samples in the head, 2^shift in the tail): the curve up
 * to a sample already in the record, the points after it left out. */
uint16_t rec_points_through(const rec_t *r, uint32_t samples);

#endif /* RECORD_H */
