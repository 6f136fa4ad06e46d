/* plant_chain.c - frame, grips and specimen in series (see plant_chain.h). */
#include "plant_chain.h"
#include <math.h> /* exp, expm1, fabs */

double plant_chain_slip(const plant_chain_config_t *c, double force_n)
{
    if (force_n <= 0.0 || c->toe_m <= 0.0)
        return 0.0;
    /* -expm1 keeps full precision at forces far below the seat force. */
    return -c->toe_m * expm1(-force_n / c->seat_force_n);
}

static double slip_slope(const plant_chain_config_t *c, double force_n)
{
    if (force_n < 0.0 || c->toe_m <= 0.0)
        return 0.0;
    return c->toe_m / c->seat_force_n * exp(-force_n / c->seat_force_n);
}

/* Put the specimen line into the chain and solve for F:
 *   h(F) = F + k_t (F / k_frame + slip(F)) - A = 0,  A = f_prev + k_t (x - u_prev).
 * A is the force if frame and grips were rigid.
 *  - A <= 0: the root is in [A, 0], where slip is 0 and h is linear: closed form.
 *  - A > 0: h(0) = -A <= 0 and h(A) >= 0, so the root is in [0, A]. There h is
 *    increasing and concave (slip is concave for F > 0), so a Newton step from
 *    any point lands at or below the root, and from below the iterates rise
 *    monotonically to it: no overshoot, no cycling, quadratic at the end. An
 *    iterate that lands below 0 (only possible from above the root) is clamped
 *    to 0, which is still below the root. Counting the last, confirming
 *    update: warm-started from the last tick's force (a run at 5 mm/min on the
 *    default chain) 2 to 4 updates; from cold (F = 0) 6 for the default
 *    specimen and at most 12 for specimen stiffnesses from 1 to 1e8 N/m
 *    (tests/unit/host/plant/test_plant_chain.c checks these figures). */
plant_chain_solution_t plant_chain_solve(const plant_chain_config_t *c, double x_m,
                                         const plant_chain_specimen_t *s)
{
    plant_chain_solution_t sol = { 0 };
    double kt = s->stiffness_n_per_m > 0.0 ? s->stiffness_n_per_m : 0.0;
    double cf = 1.0 / c->frame_stiffness_n_per_m;
    double a = s->force_n + kt * (x_m - s->elongation_m);
    double f;
    if (a <= 0.0) {
        f = a / (1.0 + kt * cf);
    } else {
        f = s->force_n; /* warm start: the last tick's force */
        if (!(f >= 0.0))
            f = 0.0;
        if (f > a)
            f = a;
        double tol = PLANT_CHAIN_REL_TOL * a + 1e-300;
        for (int i = 0; i < PLANT_CHAIN_MAX_ITER; i++) {
            double h = f + kt * (f * cf + plant_chain_slip(c, f)) - a;
            double dh = 1.0 + kt * (cf + slip_slope(c, f)); /* >= 1 */
            double next = f - h / dh;
            if (next < 0.0)
                next = 0.0;
            else if (next > a)
                next = a;
            sol.iterations = i + 1;
            double step = fabs(next - f);
            f = next;
            if (step <= tol)
                break;
        }
    }
    sol.force_n = f;
    sol.slip_m = plant_chain_slip(c, f);
    /* The specimen takes whatever travel frame and grips leave, so the travel
     * always adds up exactly; at the root this equals its line's u (and with
     * k_t = 0, a broken specimen, it is the only answer). */
    sol.elongation_m = x_m - f * cf - sol.slip_m;
    return sol;
}
