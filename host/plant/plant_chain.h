/* plant_chain.h - frame, grips and specimen in series: how crosshead travel splits up.
 *
 * The crosshead's travel x is shared by three springs carrying the same force F:
 *   x = F / k_frame + slip(F) + u
 * the frame (with load cell and grip bodies), the grips seating on the specimen
 *   slip(F) = toe (1 - exp(-F / seat_force)) for F > 0, 0 otherwise
 * (the toe of the measured curves: the grips slip before they bite), and the
 * specimen's elongation u. The specimen is known only through its force at its
 * last elongation and its tangent stiffness there, so each tick solves the
 * chain with the specimen linearised about its last state:
 *   F = f_prev + k_t (u - u_prev).
 * For an elastic specimen that line is exact, and so is the solution. */
#ifndef PLANT_CHAIN_H
#define PLANT_CHAIN_H

typedef struct {
    double frame_stiffness_n_per_m; /* > 0 */
    double toe_m;                   /* >= 0; 0 = grips that never slip */
    double seat_force_n;            /* > 0 */
} plant_chain_config_t;

/* The specimen's last state, as the solver needs it. */
typedef struct {
    double elongation_m;        /* u_prev */
    double force_n;             /* f_prev, the force it returned at u_prev */
    double stiffness_n_per_m;   /* k_t; 0 = broken or a force source. A softening
                                 * specimen's k_t < 0 is taken as 0: its force is
                                 * held for the solve, then stepped explicitly */
} plant_chain_specimen_t;

typedef struct {
    double force_n;       /* F, the same through all three */
    double elongation_m;  /* u, to step the specimen with */
    double slip_m;        /* slip(F) */
    int iterations;       /* Newton updates used (0 when solved in closed form) */
} plant_chain_solution_t;

/* Newton's method stops once an update moves F by no more than this fraction
 * of its bracket (plus an absolute floor), or after PLANT_CHAIN_MAX_ITER. */
#define PLANT_CHAIN_REL_TOL 1e-13
#define PLANT_CHAIN_MAX_ITER 40

double plant_chain_slip(const plant_chain_config_t *c, double force_n);

/* Solve the chain for a crosshead position x_m (see plant_chain.c for the
 * method and why it always converges). */
plant_chain_solution_t plant_chain_solve(const plant_chain_config_t *c, double x_m,
                                         const plant_chain_specimen_t *s);

#endif /* PLANT_CHAIN_H */
