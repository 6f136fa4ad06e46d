/* dem.h - the bonded-particle model: spheres, bonds, contacts and the explicit integrator.
 *
 * The model of PFC's bonded-particle method (Potyondy and Cundall 2004), in SI units:
 *  - contacts: linear springs kn (normal) and ks (shear, incremental, in the
 *    rotating contact plane) with Coulomb friction mu; compression only;
 *  - contact bonds (the default): the same springs, but they also hold tension,
 *    and break for good when the tensile normal force reaches the normal
 *    strength or the shear force the shear strength (forces, N);
 *  - parallel bonds (an option): a cemented disc of radius lambda * min(Ri, Rj)
 *    acting beside the contact, carrying force and moment with stiffnesses per
 *    area, breaking when sigma = Fn/A + |Mb| R/I or tau = |Fs|/A + |Mt| R/J
 *    reaches its strength;
 *  - a broken bond leaves an ordinary contact behind: it still pushes in
 *    compression (from the bond's rest length) and rubs with friction;
 *  - bonds are stress free when made: their rest length is the distance at
 *    creation, so small packing overlaps or gaps lock no force in.
 * Integration is velocity Verlet in its leapfrog (kick-drift) form with spins,
 * one force evaluation per step; Cundall's local non-viscous damping; a step
 * from the critical step times a safety factor; inertial (density) mass scaling.
 * Gravity is left out (the paper found it irrelevant for the pull).
 *
 * Particles are free, or belong to a kinematic group (a grip): a group moves
 * with a velocity its owner sets and each member spins at the group's spin; the
 * force the free particles put on a group is its reaction. Members of one group
 * are rigid together, so they get no bonds or contacts among themselves.
 * Everything is allocated in dem_create; dem_step allocates only when the
 * neighbour list outgrows its buffer. */
#ifndef DEM_H
#define DEM_H

#include <stdbool.h> /* bool */
#include <stddef.h>  /* size_t */
#include <stdint.h>  /* int8_t, uint32_t, uint64_t */
#include "dem_simd.h" /* dem_simd_t */

#define DEM_FREE (-1)     /* a particle that moves under its forces */
#define DEM_MAX_GROUPS 4  /* kinematic groups 0 .. DEM_MAX_GROUPS-1 */
#define DEM_MAX_THREADS 64

typedef enum {
    DEM_BOND_CONTACT = 0,  /* PFC contact bond: the contact springs hold tension */
    DEM_BOND_PARALLEL = 1, /* Potyondy-Cundall parallel bond beside the contact */
} dem_bond_model_t;

typedef struct {
    /* contact springs and friction, for every pair in touch */
    double kn_n_per_m;
    double ks_n_per_m;
    double friction;          /* Coulomb coefficient mu */
    /* bonds, made at creation between every pair closer than the gap */
    dem_bond_model_t bond_model;
    double bond_gap;          /* pairs with gap <= bond_gap * their mean radius are bonded; < 0:
                                 none. 1 bonds centres up to 1.5 diameters apart */
    double nbond_n, sbond_n;  /* contact bond: normal (tensile) and shear strength */
    double pb_radius_mult;    /* parallel bond radius / smaller radius (lambda) */
    double pb_kn_pa_per_m;    /* parallel bond normal stiffness per area */
    double pb_ks_pa_per_m;    /* parallel bond shear stiffness per area */
    double pb_sigma_pa;       /* parallel bond tensile strength */
    double pb_tau_pa;         /* parallel bond shear strength */
    double strength_cov;      /* bond strengths scatter: coefficient of variation (normal, >= 0) */
    /* inertia and time step */
    double density_kg_per_m3; /* solid density of the spheres */
    double mass_scale;        /* inertial mass = mass_scale * real mass (>= 1) */
    double damping;           /* local non-viscous damping alpha, [0, 1) */
    double dt_safety;         /* step = dt_safety * critical step, (0, 1] */
    double dt_s;              /* > 0: use this step instead (tests) */
    double skin;              /* neighbour-list skin, fraction of the mean radius */
    /* computing */
    int threads;              /* threads of the step; 0: every core this process may use.
                                 Any count gives the same bits (sums in a fixed order) */
} dem_config_t;

/* The particles to build from: centres, radii and groups (DEM_FREE or 0..3). */
typedef struct {
    size_t n;
    const double *x, *y, *z, *r;
    const int8_t *group;
} dem_input_t;

typedef struct dem dem_t;

/* Per-particle state; ids are the caller's input order. */
typedef struct {
    double pos[3], vel[3], spin[3];
    double force[3], torque[3]; /* resultant of the last step's forces (before damping) */
    double radius, mass_kg;     /* real (unscaled) mass */
    int group;
    unsigned bonds;             /* intact bonds */
} dem_particle_t;

typedef struct {
    uint32_t i, j;            /* particle ids */
    bool intact;
    int mode;                 /* when broken: 1 tension, 2 shear */
    double broke_at_s;        /* model time of the break; -1 while intact */
    double normal_n;          /* normal force, tension positive */
    double shear[3];          /* shear force on i */
    double moment[3];         /* parallel bond moment on i (0 for contact bonds) */
    double mid[3];            /* midpoint between the centres */
} dem_bond_info_t;

/* A bond's ends and shape, without its forces (dem_bond_geometry). */
typedef struct {
    uint32_t i, j;            /* particle ids */
    double e[3];              /* from i's centre to j's */
    double mid[3];            /* midpoint between the centres */
    double rest_m;            /* the distance between the centres when the bond was made */
    double radius_m;          /* an intact parallel bond's radius; 0 otherwise */
} dem_bond_geom_t;

typedef struct {
    double kinetic_j;         /* translation + spin, with the scaled masses */
    double strain_j;          /* elastic energy in bonds and contacts */
    double kinetic_real_j;    /* the same motion with the real masses */
} dem_energy_t;

typedef struct {
    size_t particles, free, kinematic;
    size_t bonds_made, bonds_intact, bonds_broken, broken_tension, broken_shear;
    size_t contacts;          /* unbonded pairs in touch in the last step */
    size_t neighbour_pairs;   /* candidates in the Verlet list */
    size_t rattlers;          /* free particles without any bond */
    uint64_t steps, rebuilds;
    double time_s, dt_s, critical_dt_s, mass_scale;
    double coordination;      /* 2 bonds made / particles */
} dem_stats_t;

/* PFC-like defaults: the paper's model 1 springs and strengths, mu 1, 0.7 damping. */
dem_config_t dem_config_default(void);

/* 0 when every value is possible, else -1 and a message naming it. */
int dem_config_check(const dem_config_t *c, char *err, size_t err_len);

/* Builds the model: checks, bonds (strength scatter drawn from seed), masses,
 * the step, the neighbour list. NULL with a message on bad input, no memory,
 * or a TENSILE_SIMD this processor cannot run. */
dem_t *dem_create(const dem_config_t *cfg, const dem_input_t *in, uint64_t seed, char *err,
                  size_t err_len);
void dem_destroy(dem_t *d);

/* Sets the inertial mass scaling (>= 1) and recomputes masses and the step. */
int dem_set_mass_scale(dem_t *d, double mass_scale, char *err, size_t err_len);
/* Critical step with the present masses (the step is dt_safety times it). */
double dem_critical_dt(const dem_t *d);
double dem_dt(const dem_t *d);
/* Sets the step (for tests and fixed sub-stepping); must not exceed the critical step. */
int dem_set_dt(dem_t *d, double dt_s, char *err, size_t err_len);

/* A group's velocity and spin from now on (m/s, rad/s). */
void dem_group_set_motion(dem_t *d, int group, const double vel[3], const double spin[3]);
/* How far the group has moved from where it started. */
void dem_group_displacement(const dem_t *d, int group, double u[3]);
/* Force the rest of the model put on the group in the last step, and the mean
 * over the steps since the last dem_group_force_reset. */
void dem_group_force(const dem_t *d, int group, double f[3]);
void dem_group_force_mean(const dem_t *d, int group, double f[3]);
void dem_group_force_reset(dem_t *d);

/* Local damping acts on each free particle's velocity relative to a reference:
 * (1 - w) times group a's velocity plus w times group b's, w given per particle
 * (by id, 0..1). Cundall's damping opposes the sign of the velocity, so a
 * steady drift (a specimen stretched between grips moves everywhere between 0
 * and the grip speed) would bias it and leave the slow modes ringing; measured
 * from the quasi-static drift it damps only the dynamics. NULL weights: from rest. */
int dem_set_damping_reference(dem_t *d, int group_a, int group_b, const double *weight_by_id,
                              char *err, size_t err_len);

/* Sets a free particle's velocity and spin (initial conditions, tests). */
void dem_particle_set_motion(dem_t *d, size_t id, const double vel[3], const double spin[3]);

/* How stiff the model is to a group over n steps: moves the group by delta_m
 * along axis (0..2) at a steady speed over n steps and returns minus the mean
 * force on it along that axis over delta_m (N/m), then puts every state back as
 * it was (positions, velocities, spring histories, clock). A mass-scaled model
 * answers a quick move far stiffer than its static stiffness: its spheres have
 * no time to follow. NaN (and nothing restored) if a bond broke or the
 * neighbour list had to be rebuilt: use a smaller delta. */
double dem_group_response(dem_t *d, int group, int axis, double delta_m, long n);

/* Advances n steps. With energy, the energies of the last step are measured. */
void dem_step(dem_t *d, long n, bool energy);

/* Energies measured in the last dem_step that asked for them. */
void dem_energy(const dem_t *d, dem_energy_t *e);

void dem_stats(const dem_t *d, dem_stats_t *s);

/* The instruction set of the hot passes: TENSILE_SIMD's choice when the model
 * was made (dem_simd.h), or another supported one from now on (tests and
 * benchmarks; every path gives the same bits). -1 with a message if the
 * processor or the build lacks it. */
int dem_set_simd(dem_t *d, dem_simd_t path, char *err, size_t err_len);
dem_simd_t dem_simd(const dem_t *d);
/* Threads the step may run on (the configured count, or every core), how
 * many cores this process may use, and the share of the steps so far that
 * ran on them: with threads 0 the model runs each stretch of steps on one
 * thread or on all, whichever is faster at the time (every count gives the
 * same bits; on a busy machine, threads that wait for a core at every pass
 * are slower than one). */
int dem_threads(const dem_t *d);
int dem_threads_available(void);
double dem_threads_share(const dem_t *d);
bool dem_threads_automatic(const dem_t *d); /* threads 0, with more than one core */
void dem_particle(const dem_t *d, size_t id, dem_particle_t *p);
/* Bonds: k < bonds_made; intact ones first, then the broken in order of breaking. */
void dem_bond(const dem_t *d, size_t k, dem_bond_info_t *b);

/* Cheap reads for walks over every bond after a step (a specimen's connectivity
 * and crack searches): a few loads each, no forces, no allocation. Bond k as
 * for dem_bond; dem_bond_ends and dem_bond_geometry leave their outputs alone
 * for k >= bonds_made. */
size_t dem_intact_bonds(const dem_t *d);
size_t dem_broken_bonds(const dem_t *d);
double dem_time(const dem_t *d);                           /* model time, s */
int dem_particle_group(const dem_t *d, size_t id);         /* DEM_FREE or its group */
void dem_bond_ends(const dem_t *d, size_t k, uint32_t *i, uint32_t *j); /* particle ids */
void dem_bond_geometry(const dem_t *d, size_t k, dem_bond_geom_t *g);

/* Sum over every particle, grips included, of the last step's forces and of
 * their moments about the origin (x cross F + torque), taken where the forces
 * were computed: zero to round-off by Newton's third law. */
void dem_force_balance(const dem_t *d, double f[3], double m[3]);

#endif /* DEM_H */
