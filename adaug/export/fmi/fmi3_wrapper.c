/* FMI 3.0 Co-Simulation interface of an adaug FMU (see adaug_fmu_core.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "adaug_fmu_core.h"

typedef struct {
    adaug_core core; /* first member */
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    char name[256];
    int logging;
} Instance;

#define CORE(i) (&((Instance *)(i))->core)

static void log_fmi3(adaug_core *core, int is_error, const char *message) {
    Instance *inst = (Instance *)core;
    if (!inst->logger) return;
    if (!is_error && !inst->logging) return;
    inst->logger(inst->env, is_error ? fmi3Error : fmi3OK,
                 is_error ? "logStatusError" : "logAll", message);
}

static fmi3Status status(int rc) { return rc ? fmi3Error : fmi3OK; }

/* The FMI 3.0 Co-Simulation state machine without Event Mode (the standard's allowed calls
 * per state; a failed step leaves the instance as it was, in Step Mode). */
static const char *const MODES[4] = {"Instantiated", "Initialization Mode", "Step Mode",
                                     "Terminated"};
#define ANY (ADAUG_IN(ADAUG_INSTANTIATED) | ADAUG_IN(ADAUG_INITIALIZATION) \
             | ADAUG_IN(ADAUG_STEP) | ADAUG_IN(ADAUG_TERMINATED))
#define M_INST ADAUG_IN(ADAUG_INSTANTIATED)
#define M_INIT ADAUG_IN(ADAUG_INITIALIZATION)
#define M_STEP ADAUG_IN(ADAUG_STEP)
#define M_TERM ADAUG_IN(ADAUG_TERMINATED)
#define M_GET (M_INST | M_INIT | M_STEP | M_TERM)
#define M_SET (M_INST | M_INIT | M_STEP)
/* a call in a mode the state machine does not allow is an error, logged, and changes nothing */
#define BEGIN(i, modes, name)                                                     \
    do {                                                                          \
        if (!(i)) return fmi3Error;                                               \
        if (adaug_core_allowed(CORE(i), (modes), (name), MODES)) return fmi3Error; \
    } while (0)

static fmi3Status unsupported(fmi3Instance instance, const char *what) {
    if (instance) adaug_core_logf(CORE(instance), 1, "%s is not supported by this FMU", what);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    (void)nCategories;
    (void)categories;
    BEGIN(instance, ANY, "fmi3SetDebugLogging");
    ((Instance *)instance)->logging = loggingOn ? 1 : 0;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String token,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instanceName;
    (void)token;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "this FMU supports Co-Simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    Instance *inst;
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    if (eventModeUsed) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       "event mode is not supported (hasEventMode = false)");
        return NULL;
    }
    if (!instantiationToken || strcmp(instantiationToken, ADAUG_TOKEN) != 0) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       "instantiationToken does not match this FMU");
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->env = instanceEnvironment;
    inst->logger = logMessage;
    strncpy(inst->name, instanceName ? instanceName : ADAUG_MODEL_IDENTIFIER,
            sizeof inst->name - 1);
    inst->logging = loggingOn ? 1 : 0;
    inst->core.log = log_fmi3;
    inst->core.owner = inst;
    adaug_core_init(&inst->core);
    return inst;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String token, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName;
    (void)token;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "this FMU supports Co-Simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    BEGIN(instance, M_INST, "fmi3EnterInitializationMode");
    if (!isfinite(startTime)) {
        adaug_core_logf(CORE(instance), 1, "fmi3EnterInitializationMode: startTime = %g s is "
                        "not a finite number", startTime);
        return fmi3Error;
    }
    adaug_core_start(CORE(instance), startTime);
    CORE(instance)->d.phase = ADAUG_INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    BEGIN(instance, M_INIT, "fmi3ExitInitializationMode");
    if (adaug_core_enter_step(CORE(instance))) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    return unsupported(instance, "event mode");
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    BEGIN(instance, M_STEP, "fmi3Terminate");
    CORE(instance)->d.phase = ADAUG_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    BEGIN(instance, ANY, "fmi3Reset");
    adaug_core_init(CORE(instance));
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t nValues) {
    size_t i;
    BEGIN(instance, M_GET, "fmi3GetFloat64");
    if (nValues < nvr) return unsupported(instance, "an array variable");
    for (i = 0; i < nvr; i++)
        if (adaug_core_get_real(CORE(instance), vr[i], &values[i])) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    size_t i;
    BEGIN(instance, M_SET, "fmi3SetFloat64");
    if (nValues < nvr) return unsupported(instance, "an array variable");
    for (i = 0; i < nvr; i++)
        if (adaug_core_set_real(CORE(instance), vr[i], values[i])) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Boolean values[], size_t nValues) {
    size_t i;
    int b;
    BEGIN(instance, M_GET, "fmi3GetBoolean");
    if (nValues < nvr) return unsupported(instance, "an array variable");
    for (i = 0; i < nvr; i++) {
        if (adaug_core_get_boolean(CORE(instance), vr[i], &b)) return fmi3Error;
        values[i] = b ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    size_t i;
    BEGIN(instance, M_SET, "fmi3SetBoolean");
    if (nValues < nvr) return unsupported(instance, "an array variable");
    for (i = 0; i < nvr; i++)
        if (adaug_core_set_boolean(CORE(instance), vr[i], values[i])) return fmi3Error;
    return fmi3OK;
}

static fmi3Status no_such(fmi3Instance instance, size_t nvr, const char *type,
                          unsigned modes, const char *name) {
    BEGIN(instance, modes, name);
    if (nvr == 0) return fmi3OK;
    adaug_core_logf(CORE(instance), 1, "this FMU has no %s variables", type);
    return fmi3Error;
}

/* The variable types this FMU does not have: any value reference is an error. */
#define ADAUG_NO_TYPE(T, label)                                                               \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,   \
                          fmi3##T values[], size_t nValues) {                                 \
        (void)vr;                                                                             \
        (void)values;                                                                         \
        (void)nValues;                                                                        \
        return no_such(instance, nvr, label, M_GET, "fmi3Get" #T);                          \
    }                                                                                         \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,   \
                          const fmi3##T values[], size_t nValues) {                           \
        (void)vr;                                                                             \
        (void)values;                                                                         \
        (void)nValues;                                                                        \
        return no_such(instance, nvr, label, M_SET, "fmi3Set" #T);                          \
    }

ADAUG_NO_TYPE(Float32, "Float32")
ADAUG_NO_TYPE(Int8, "Int8")
ADAUG_NO_TYPE(UInt8, "UInt8")
ADAUG_NO_TYPE(Int16, "Int16")
ADAUG_NO_TYPE(UInt16, "UInt16")
ADAUG_NO_TYPE(Int32, "Int32")
ADAUG_NO_TYPE(UInt32, "UInt32")
ADAUG_NO_TYPE(Int64, "Int64")
ADAUG_NO_TYPE(UInt64, "UInt64")
ADAUG_NO_TYPE(String, "String")

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    (void)vr;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return no_such(instance, nvr, "Binary", M_GET, "fmi3GetBinary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    (void)vr;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return no_such(instance, nvr, "Binary", M_SET, "fmi3SetBinary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock values[]) {
    (void)vr;
    (void)values;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock values[]) {
    (void)vr;
    (void)values;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference vr,
                                               size_t *nDependencies) {
    (void)vr;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies (see the "
                                 "ModelStructure of modelDescription.xml)");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetVariableDependencies (see the ModelStructure of "
                                 "modelDescription.xml)");
}

/* ---------------------------------------------------------------- FMU state */
/* A copy of the instance's data stamped with its checksum; restoring or deserializing one
 * checks its tag, FMI version, design fingerprint, checksum and ranges first. */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    adaug_data *d;
    BEGIN(instance, ANY, "fmi3GetFMUState");
    if (!FMUState) return fmi3Error;
    d = (adaug_data *)(*FMUState ? *FMUState : malloc(sizeof(adaug_data)));
    if (!d) return fmi3Error;
    *d = CORE(instance)->d;
    adaug_core_stamp(d);
    *FMUState = d;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    long long phase;
    BEGIN(instance, ANY, "fmi3SetFMUState");
    if (!FMUState) return fmi3Error;
    if (adaug_core_check_state(CORE(instance), (const adaug_data *)FMUState)) return fmi3Error;
    phase = CORE(instance)->d.phase;  /* restoring a state does not change the mode */
    CORE(instance)->d = *(const adaug_data *)FMUState;
    CORE(instance)->d.phase = phase;
    CORE(instance)->out_valid = 0;
    CORE(instance)->next_valid = 0;
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN(instance, ANY, "fmi3FreeFMUState");
    if (FMUState) {
        free(*FMUState);
        *FMUState = NULL;
    }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size) {
    (void)FMUState;
    BEGIN(instance, ANY, "fmi3SerializedFMUStateSize");
    if (!size) return fmi3Error;
    *size = sizeof(adaug_data);
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size) {
    BEGIN(instance, ANY, "fmi3SerializeFMUState");
    if (!FMUState) return fmi3Error;
    if (size < sizeof(adaug_data)) {
        adaug_core_logf(CORE(instance), 1, "serialization buffer of %u bytes is too small "
                        "(%u needed)", (unsigned)size, (unsigned)sizeof(adaug_data));
        return fmi3Error;
    }
    if (adaug_core_check_state(CORE(instance), (const adaug_data *)FMUState)) return fmi3Error;
    memcpy(serializedState, FMUState, sizeof(adaug_data));
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState) {
    adaug_data tmp;
    BEGIN(instance, ANY, "fmi3DeserializeFMUState");
    if (!FMUState || !serializedState) return fmi3Error;
    if (size != sizeof(adaug_data)) {
        adaug_core_logf(CORE(instance), 1, "serialized FMU state has %u bytes, expected %u: it "
                        "is not a state of this FMU", (unsigned)size,
                        (unsigned)sizeof(adaug_data));
        return fmi3Error;
    }
    memcpy(&tmp, serializedState, sizeof tmp);
    if (adaug_core_check_state(CORE(instance), &tmp)) return fmi3Error;
    if (!*FMUState) *FMUState = malloc(sizeof(adaug_data));
    if (!*FMUState) return fmi3Error;
    memcpy(*FMUState, &tmp, sizeof tmp);
    return fmi3OK;
}

/* ---------------------------------------------------------------- not provided */
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference u[],
                                        size_t nu, const fmi3ValueReference k[], size_t nk,
                                        const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)u;
    (void)nu;
    (void)k;
    (void)nk;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference u[],
                                    size_t nu, const fmi3ValueReference k[], size_t nk,
                                    const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)u;
    (void)nu;
    (void)k;
    (void)nk;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    return unsupported(instance, "configuration mode (there are no structural parameters)");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    return unsupported(instance, "configuration mode (there are no structural parameters)");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                  size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    (void)vr;
    (void)intervals;
    (void)qualifiers;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    (void)vr;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[]) {
    (void)vr;
    (void)shifts;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)vr;
    (void)counters;
    (void)resolutions;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                  size_t nvr, const fmi3Float64 intervals[]) {
    (void)vr;
    (void)intervals;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    (void)vr;
    (void)counters;
    (void)resolutions;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[]) {
    (void)vr;
    (void)shifts;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr;
    (void)counters;
    (void)resolutions;
    return no_such(instance, nvr, "Clock", ANY, "a clock function");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return unsupported(instance, "event mode");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    return unsupported(instance, "event mode");
}

/* Model Exchange: this FMU is Co-Simulation only. */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    return unsupported(instance, "Model Exchange");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePrior,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePrior;
    (void)enterEventMode;
    (void)terminateSimulation;
    return unsupported(instance, "Model Exchange");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    (void)time;
    return unsupported(instance, "Model Exchange");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t nx) {
    (void)x;
    (void)nx;
    return unsupported(instance, "Model Exchange");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 dx[], size_t nx) {
    (void)dx;
    (void)nx;
    return unsupported(instance, "Model Exchange");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 z[], size_t nz) {
    (void)z;
    (void)nz;
    return unsupported(instance, "Model Exchange");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx) {
    (void)x;
    (void)nx;
    return unsupported(instance, "Model Exchange");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 n[], size_t nx) {
    (void)n;
    (void)nx;
    return unsupported(instance, "Model Exchange");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nz) {
    if (!instance || !nz) return fmi3Error;
    *nz = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nx) {
    if (!instance || !nx) return fmi3Error;
    *nx = 0;
    return fmi3OK;
}

/* ---------------------------------------------------------------- co-simulation */
fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    return unsupported(instance, "event mode (fmi3EnterStepMode)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[],
                                    size_t nvr, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    (void)vr;
    (void)orders;
    (void)values;
    (void)nValues;
    BEGIN(instance, M_STEP | M_TERM, "fmi3GetOutputDerivatives");
    if (nvr == 0) return fmi3OK;
    return unsupported(instance, "output derivatives (maxOutputDerivativeOrder = 0)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    int rc;
    (void)noSetFMUStatePriorToCurrentPoint;
    BEGIN(instance, M_STEP, "fmi3DoStep");
    rc = adaug_core_do_step(CORE(instance), currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = CORE(instance)->d.time;
    return status(rc);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference;
    (void)activationTime;
    return unsupported(instance, "Scheduled Execution");
}
