/* plant_drive.c - servo drive, leadscrew and encoder (see plant_drive.h). */
#include "plant_drive.h"
#include <math.h> /* expm1, fabs, floor, isnan */

void plant_drive_init(plant_drive_t *d, const plant_drive_config_t *cfg)
{
    *d = (plant_drive_t){ .cfg = *cfg };
}

void plant_drive_command(plant_drive_t *d, double velocity_m_per_s, bool enable)
{
    double vmax = d->cfg.max_speed_m_per_s;
    double v = velocity_m_per_s;
    if (isnan(v)) /* a NaN command means no motion */
        v = 0.0;
    d->cmd_velocity_m_per_s = v > vmax ? vmax : (v < -vmax ? -vmax : v);
    d->cmd_enable = enable;
    d->fresh = true;
    d->armed = true;
    if (!enable)
        d->watchdog_fault = false; /* fault reset */
}

/* Constant deceleration a toward zero over dt: exact position and velocity. */
static void brake(plant_drive_t *d, double dt_s)
{
    double v = d->velocity_m_per_s;
    double a = d->cfg.max_speed_m_per_s / d->cfg.brake_s;
    double t_stop = fabs(v) / a;
    if (t_stop <= dt_s) {
        d->position_m += 0.5 * v * t_stop;
        d->velocity_m_per_s = 0.0;
    } else {
        double dv = v > 0.0 ? -a * dt_s : a * dt_s;
        d->position_m += (v + 0.5 * dv) * dt_s;
        d->velocity_m_per_s = v + dv;
    }
}

/* First-order lag toward vc: v(t) = vc + (v0 - vc) e^(-t/tau), and its exact
 * integral x(t) = x0 + vc t + (v0 - vc) tau (1 - e^(-t/tau)). expm1 keeps the
 * small-step case (dt << tau) accurate. */
static void track(plant_drive_t *d, double dt_s)
{
    double tau = d->cfg.time_constant_s;
    double vc = d->cmd_velocity_m_per_s;
    double dv0 = d->velocity_m_per_s - vc;
    double decay_m1 = expm1(-dt_s / tau); /* e^(-dt/tau) - 1, in (-1, 0] */
    d->position_m += vc * dt_s - dv0 * tau * decay_m1;
    d->velocity_m_per_s = vc + dv0 * (1.0 + decay_m1);
}

bool plant_drive_step(plant_drive_t *d, double dt_s, const plant_drive_inputs_t *in)
{
    /* Watchdog, in plant time: a step without a new command adds its length. */
    if (d->fresh)
        d->silence_s = 0.0;
    else
        d->silence_s += dt_s;
    d->fresh = false;
    /* Half a nanosecond of slack so that whole milliseconds summed in double
     * trip at exactly the configured count. */
    if (d->armed && d->cmd_enable && !d->watchdog_fault &&
        d->silence_s + 0.5e-9 >= d->cfg.watchdog_s)
        d->watchdog_fault = true;

    d->enabled = d->cmd_enable && !d->watchdog_fault && !in->power_off;
    if (in->jammed) {
        d->velocity_m_per_s = 0.0; /* stopped dead; the position stays */
        return d->enabled;
    }
    if (d->enabled)
        track(d, dt_s);
    else
        brake(d, dt_s);
    return d->enabled;
}

int32_t plant_encoder_counts(double position_m, double lead_m, int32_t counts_per_rev)
{
    double counts = floor(position_m / lead_m * (double)counts_per_rev);
    if (counts >= 2147483647.0)
        return INT32_MAX;
    if (counts <= -2147483648.0)
        return INT32_MIN;
    return (int32_t)counts;
}
