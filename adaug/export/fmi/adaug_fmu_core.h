/* The version-independent part of adaug's FMUs: variables, sampled step, state copy.
 *
 * A model is three CasADi-generated functions (named in adaug_fmu_config.h)
 *
 *     ADAUG_EVAL(s[ADAUG_NS], inp[ADAUG_NI]) -> (s_next[ADAUG_NS], out[ADAUG_NY])
 *     ADAUG_BETWEEN(s, inp, tau) -> out[ADAUG_NY]
 *     ADAUG_INIT(inp) -> s0[ADAUG_NS]   (the state at the start, from the parameters)
 *
 * The first advances the state s by one sample of ADAUG_T seconds with the inputs held, and
 * gives the outputs of that sample, inp = (inputs, adaptive, real parameters); the second
 * gives the outputs tau seconds (0 <= tau < T) after the sample instant of s, with the
 * inputs latched at that instant. The FMI wrappers (fmi2_wrapper.c, fmi3_wrapper.c)
 * check the calling sequence and translate FMI calls into the functions below.
 *
 * Time: the FMU's own clock is an integer sample count k from the start time t0 and the
 * seconds tau (0 <= tau < T) since the instant t0 + k T; a step of h adds h to tau (a small
 * number, so no rounding accumulates over any number of samples) and runs every sample
 * whose end it reaches. The end of a step is an instant when tau + h is within a relative
 * tolerance of a whole number of samples (1e-6 T, or a few units in the last place of the
 * communication time when those are larger: at epoch start times such as 1.7e9 s one unit
 * is 2.4e-7 s). The communication point the master passes is checked against the end of
 * the last step (the same tolerance): a jump ahead or back is an error.
 *
 * The controller samples the inputs at each instant (the value set at the last
 * communication point at or before it). A step that ends between two instants latches the
 * inputs of the instant before it (inside = 1) and leaves s there: the outputs then come
 * from ADAUG_BETWEEN, so the results at the instants do not depend on the master's steps.
 *
 * Every function here is ADAUG_INTERNAL (static in the unity build of the FMU).
 *
 * Value references: 0 = time, 1 .. ADAUG_NR = the Real variables in the order inputs,
 * parameters, outputs, ADAUG_NR + 1 = the Boolean parameter "adaptive".
 *
 * No heap allocation here: every array has a size fixed at generation time.
 */
#ifndef ADAUG_FMU_CORE_H
#define ADAUG_FMU_CORE_H

#include <stddef.h>
#include "adaug_fmu_config.h"

#define ADAUG_NR (ADAUG_NU + ADAUG_NP + ADAUG_NY)
#define ADAUG_NI (ADAUG_NU + 1 + ADAUG_NP)
#define ADAUG_VR_TIME 0u
#define ADAUG_VR_ADAPTIVE ((unsigned)(ADAUG_NR + 1))
#define ADAUG_STATE_MAGIC 0x61646175674d3033ULL /* "adaugM03": the layout below */
/* the relative tolerance (of one sample) within which a time is a sample instant */
#define ADAUG_INSTANT_TOL 1e-6
/* a single step may run at most this many samples (a larger one is refused, not hung) */
#define ADAUG_MAX_STEP_SAMPLES 1e9

#ifndef ADAUG_INTERNAL
#define ADAUG_INTERNAL
#endif

/* The modes of both state machines (FMI 2: Step Complete is ADAUG_STEP). */
typedef enum {
    ADAUG_INSTANTIATED = 0,
    ADAUG_INITIALIZATION,
    ADAUG_STEP,
    ADAUG_TERMINATED
} adaug_phase;

#define ADAUG_IN(p) (1u << (p))

/* Everything that makes up the FMU state (copied by get/set/serialize FMU state). Every
 * member is 8 bytes wide, so the struct has no padding and its bytes are all defined: the
 * checksum covers them. */
typedef struct {
    unsigned long long magic;       /* ADAUG_STATE_MAGIC */
    unsigned long long size;        /* sizeof(adaug_data) */
    unsigned long long fmi;         /* the FMI version of the interface that wrote it */
    unsigned long long fingerprint; /* hash of the instantiation token (the design) */
    unsigned long long checksum;    /* FNV-1a of the bytes after it (stamped on copies) */
    double s[ADAUG_NS];           /* the state at the sample instant t0 + k T */
    double v[ADAUG_NR];
    double inp_k[ADAUG_NI];       /* the inputs latched at that instant (inside = 1) */
    double t0;                    /* the start time */
    double time;                  /* the communication point reached (end of the last step) */
    double tau;                   /* seconds since the instant t0 + k T, 0 <= tau < T */
    long long k;                  /* samples run since the start */
    long long inside;             /* tau > 0: inputs latched */
    long long adaptive;
    long long phase;
} adaug_data;

typedef struct adaug_core adaug_core;
typedef void (*adaug_log_fn)(adaug_core *core, int is_error, const char *message);

struct adaug_core {
    adaug_data d;
    double out[ADAUG_NY];
    int out_valid;               /* out holds the outputs of the current data */
    int next_valid;              /* ... and s_tmp the state after the sample at this instant */
    adaug_log_fn log;
    void *owner;
    /* CasADi work arrays */
    const double *arg[ADAUG_SZ_ARG];
    double *res[ADAUG_SZ_RES];
    long long int iw[ADAUG_SZ_IW];
    double w[ADAUG_SZ_W];
    double s_tmp[ADAUG_NS];
};

ADAUG_INTERNAL void adaug_core_init(adaug_core *core);
ADAUG_INTERNAL void adaug_core_start(adaug_core *core, double start_time);
ADAUG_INTERNAL int adaug_core_enter_step(adaug_core *core);
ADAUG_INTERNAL int adaug_core_get_real(adaug_core *core, unsigned vr, double *value);
ADAUG_INTERNAL int adaug_core_set_real(adaug_core *core, unsigned vr, double value);
ADAUG_INTERNAL int adaug_core_get_boolean(adaug_core *core, unsigned vr, int *value);
ADAUG_INTERNAL int adaug_core_set_boolean(adaug_core *core, unsigned vr, int value);
ADAUG_INTERNAL int adaug_core_do_step(adaug_core *core, double t, double h);
ADAUG_INTERNAL void adaug_core_stamp(adaug_data *d);
ADAUG_INTERNAL int adaug_core_check_state(adaug_core *core, const adaug_data *d);
ADAUG_INTERNAL int adaug_core_allowed(adaug_core *core, unsigned modes, const char *function,
                                      const char *const mode_names[4]);
ADAUG_INTERNAL void adaug_core_logf(adaug_core *core, int is_error, const char *fmt, ...);

#endif
