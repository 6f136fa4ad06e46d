/* plant_drive.h - the servo drive, leadscrew and encoder that move the crosshead.
 *
 * A velocity-mode servo drive: while enabled, the crosshead velocity follows
 * the (clamped) command as a first-order lag with time constant tau; disabled,
 * faulted or without power it brakes at a constant deceleration that stops the
 * top speed within brake_s. Position and velocity are integrated exactly over
 * each step (closed-form solutions, not Euler), so any step size gives the
 * same trajectory. A jam stops the crosshead dead whatever the motor does.
 *
 * The watchdog (CiA 402's reaction to a lost RPDO): once armed by the first
 * command, an enabled drive that has received no command for watchdog_s
 * disables itself and latches a fault; a command with enable = false clears it
 * (the controller acknowledging, as a CiA 402 fault reset does). */
#ifndef PLANT_DRIVE_H
#define PLANT_DRIVE_H

#include <stdbool.h> /* bool */
#include <stdint.h>  /* int32_t */

typedef struct {
    double time_constant_s; /* velocity loop, > 0 */
    double max_speed_m_per_s;
    double brake_s;         /* stop from max speed within this time, > 0 */
    double watchdog_s;      /* command silence that trips the drive, > 0 */
} plant_drive_config_t;

typedef struct {
    plant_drive_config_t cfg;
    double position_m;      /* crosshead, from the power-on position */
    double velocity_m_per_s;
    double cmd_velocity_m_per_s; /* latched command, clamped to max speed */
    bool cmd_enable;
    bool fresh;             /* a command arrived since the last step */
    bool armed;             /* watchdog armed by a first command */
    bool watchdog_fault;    /* latched until a command with enable = false */
    double silence_s;       /* time since the last command */
    bool enabled;           /* power stage on during the last step */
} plant_drive_t;

/* Conditions from outside the drive for one step. */
typedef struct {
    bool jammed;       /* crosshead blocked mechanically */
    bool power_off;    /* E-stop (safe torque off) or an internal drive fault */
} plant_drive_inputs_t;

void plant_drive_init(plant_drive_t *d, const plant_drive_config_t *cfg);

/* Latch a command (applied from the next step on). */
void plant_drive_command(plant_drive_t *d, double velocity_m_per_s, bool enable);

/* Advance dt_s; returns true when the power stage was on during the step. */
bool plant_drive_step(plant_drive_t *d, double dt_s, const plant_drive_inputs_t *in);

/* Encoder on the screw: floor(position / lead * counts_per_rev), saturated to
 * int32 (floor, not round: an incremental encoder counts edges it has passed). */
int32_t plant_encoder_counts(double position_m, double lead_m, int32_t counts_per_rev);

#endif /* PLANT_DRIVE_H */
