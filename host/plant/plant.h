/* plant.h - the virtual testing machine around the specimen: its physics and its sensors.
 *
 * One plant_step() advances everything by dt: the servo drive moves the
 * crosshead; frame, grips and specimen share the travel (plant_chain); the
 * load cell, the encoder and the switches are sampled at the end of the step.
 * The controller may see only plant_sensors(); plant_truth() is the ground
 * truth that tests and logs compare against. SI units, doubles.
 *
 * Fault injection (times in plant seconds, negative = never): a fault at t is
 * in force from plant time t on: every step that starts at or after t suffers
 * it (no drive power, a blocked crosshead) and every sample taken at or after
 * t shows it (the E-stop and drive-fault inputs, the force spike). The sample
 * at power-on is taken at t = 0. Plant time is kept in integer nanoseconds, so
 * "at 2.5 s" means the same step however many steps it takes to get there. */
#ifndef PLANT_H
#define PLANT_H

#include <stdbool.h>                /* bool */
#include <stddef.h>                 /* size_t */
#include <stdint.h>                 /* int32_t, int64_t, uint8_t, uint64_t */
#include "firmware/params.h"        /* PARAM_COUNT, the controller's shared keys */
#include "host/common/hparams.h"    /* hparams_t */
#include "plant_chain.h"            /* plant_chain_config_t */
#include "plant_drive.h"            /* plant_drive_t */
#include "plant_loadcell.h"         /* plant_loadcell_t */
#include "host/specimen/specimen.h" /* specimen_t */

#define PLANT_DEFAULT_SEED 1U /* load-cell noise seed when the caller gives none */

typedef struct {
    plant_drive_config_t drive;
    double lead_m;                   /* leadscrew lead, > 0 */
    int32_t encoder_counts_per_rev;  /* > 0 */
    plant_chain_config_t chain;
    plant_loadcell_config_t loadcell;
    double limit_lower_m;            /* lower switch: active at or below */
    double limit_upper_m;            /* upper switch: active at or above */
    double estop_at_s;               /* E-stop pressed for good; cuts drive power */
    double jam_at_s;                 /* crosshead blocked for good */
    double drive_fault_at_s;         /* drive faults for good; power stage off */
    double force_spike_at_s;         /* load cell sees force_spike_n extra ... */
    double force_spike_s;            /* ... for this long */
    double force_spike_n;
    double adc_saturate_at_s;        /* the ADC reads its positive rail for good */
    double adc_open_at_s;            /* the bridge opens: the ADC reads its negative rail for good */
    double encoder_stuck_at_s;       /* the encoder's count freezes for good */
    uint64_t seed;                   /* load-cell noise */
} plant_config_t;

/* What the controller can see: the SENSOR frame's content. */
typedef struct {
    int32_t adc_counts;     /* signed, within the ADC's bits */
    int32_t encoder_counts;
    uint8_t inputs;         /* HAL_IN_* */
} plant_sensors_t;

typedef struct {
    double time_s;              /* plant time at the end of the last step */
    double position_m;          /* crosshead, from the power-on position */
    double velocity_m_per_s;
    double force_n;             /* carried by frame, grips and specimen */
    double measured_force_n;    /* what the load cell felt: force_n + any spike */
    double elongation_m;        /* specimen (grip separation change, no specimen) */
    double slip_m;              /* grip slip */
    double fracture_time_s;     /* end of the first step with a broken specimen; < 0 */
    int chain_iterations;       /* Newton updates of the last step */
    bool drive_enabled;         /* power stage on during the last step */
    bool watchdog_fault;        /* latched: no drive command for too long */
    bool drive_fault;           /* injected drive fault, as sampled */
    bool estop;                 /* E-stop pressed, as sampled */
    bool jammed;                /* crosshead blocked during the last step */
    bool force_spike;           /* spike in the last sample */
    bool adc_saturated;         /* last sample at or beyond a rail */
    bool adc_fault;             /* the injected saturation or open bridge in the last sample */
    bool encoder_stuck;         /* the injected frozen count in the last sample */
} plant_truth_t;

typedef struct {
    plant_config_t cfg;
    plant_drive_t drive;
    plant_loadcell_t loadcell;
    specimen_t *specimen;   /* not owned; NULL = empty grips */
    int64_t time_ns;
    /* fault times in ns, INT64_MAX for never */
    int64_t estop_at_ns, jam_at_ns, drive_fault_at_ns, spike_at_ns, spike_end_ns;
    int64_t adc_saturate_at_ns, adc_open_at_ns, encoder_stuck_at_ns;
    int32_t encoder_stuck_counts; /* the count it froze at */
    plant_sensors_t sensors;
    plant_truth_t truth;
} plant_t;

/* Build and check a configuration from the host parameters and the
 * controller's values of the keys both sides share (capacity, leadscrew lead,
 * encoder counts). 0, or -1 with a message naming the bad value. seed is set
 * to PLANT_DEFAULT_SEED; the caller may change it. */
int plant_config_from_params(plant_config_t *cfg, const hparams_t *hp,
                             const int32_t fw_values[PARAM_COUNT], char *err, size_t err_len);

/* Check a configuration however it was built: 0, or -1 with a message. */
int plant_config_check(const plant_config_t *cfg, char *err, size_t err_len);

/* Power on at rest at position 0, unloaded, drive disabled; the first sample
 * is taken at once. cfg must have passed plant_config_check(). The specimen
 * (NULL for none) is stepped by the plant but stays the caller's. */
void plant_init(plant_t *p, const plant_config_t *cfg, specimen_t *specimen);

/* Latch a drive command (crosshead velocity, + = pulling), used from the next
 * step on; it also feeds the drive's watchdog. */
void plant_command(plant_t *p, double velocity_m_per_s, bool enable);

/* Advance the machine by dt_s (> 0) and take a new sample. */
void plant_step(plant_t *p, double dt_s);

const plant_sensors_t *plant_sensors(const plant_t *p);
const plant_truth_t *plant_truth(const plant_t *p);

#endif /* PLANT_H */
