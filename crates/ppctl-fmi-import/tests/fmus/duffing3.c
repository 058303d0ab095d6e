/* The Duffing oscillator of duffing.c as an FMI 3.0 FMU for both model exchange and
 * co-simulation, written for the tests of ppctl-fmi-import against the standard's headers
 * (../../include):
 *
 *     x1' = x2
 *     x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d
 *
 * Co-simulation: fmi3DoStep(t, H) holds u and d and takes n = max(1, round(H/h)) classical RK4
 * steps of H/n. Model exchange: the derivatives above, and one time event if t_kick > 0: at
 * t_kick, x2 jumps by +1 (co-simulation ignores t_kick). The value references are those of
 * duffing.c; `time` is the independent variable FMI 3.0 asks for.
 *
 * The parameter `fault` injects failures for the tests:
 *   1  the derivatives (ME) and the states after fmi3DoStep (CS) are NaN
 *   2  fmi3GetContinuousStateDerivatives and fmi3DoStep return fmi3Error, with a log message
 *   3  fmi3GetContinuousStateDerivatives returns fmi3Fatal
 *   4  fmi3DoStep returns fmi3Discard
 *   5  fmi3CompletedIntegratorStep and fmi3DoStep ask to terminate
 *   6  fmi3DoStep returns early, half-way
 *
 * Compile with -DOMIT_DO_STEP to leave fmi3DoStep out (the missing-function test). Only the
 * functions ppctl-fmi-import calls are defined. Every message goes through the logger the
 * instance was given. No global state: two instances are independent. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fmi3Functions.h"

#define TOKEN "{d0ff1e5a-ppct-4fmi-import-duffing30036}"

enum {
    VR_U, VR_D, VR_X1, VR_X2, VR_DELTA, VR_ALPHA, VR_BETA, VR_H, VR_DER_X1, VR_DER_X2,
    VR_FAULT, VR_T_KICK, VR_TIME, N_VR
};

typedef struct {
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback logger;
    int co_simulation;
    int initialized;
    int kicked;
    double time;
    double x[2];
    double u, d, delta, alpha, beta, h, fault, t_kick;
} Model;

/* FMI 3.0's logger takes the finished message, so the FMU formats it. */
static void logf_(const Model *m, fmi3Status status, const char *category, const char *fmt, ...) {
    char text[512];
    va_list args;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    m->logger(m->environment, status, category, text);
}

static void derivatives(const Model *m, const double x[2], double dx[2]) {
    dx[0] = x[1];
    dx[1] = -m->delta * x[1] - m->alpha * x[0] - m->beta * x[0] * x[0] * x[0] + m->u + m->d;
}

static Model *instantiate(fmi3String token, fmi3String resourcePath, fmi3Boolean loggingOn,
                          fmi3InstanceEnvironment environment, fmi3LogMessageCallback logger,
                          int co_simulation) {
    Model *m;
    struct stat st;
    size_t n;
    if (logger == NULL) {
        return NULL;
    }
    if (token == NULL || strcmp(token, TOKEN) != 0) {
        char text[256];
        snprintf(text, sizeof text, "instantiation token %s does not match the model's %s",
                 token ? token : "(null)", TOKEN);
        logger(environment, fmi3Error, "logStatusError", text);
        return NULL;
    }
    n = resourcePath ? strlen(resourcePath) : 0;
    if (n == 0 || resourcePath[n - 1] != '/' || stat(resourcePath, &st) != 0 || !S_ISDIR(st.st_mode)) {
        char text[512];
        snprintf(text, sizeof text, "resource path %s is no folder ending in /",
                 resourcePath ? resourcePath : "(null)");
        logger(environment, fmi3Error, "logStatusError", text);
        return NULL;
    }
    m = (Model *)calloc(1, sizeof(Model));
    if (m == NULL) {
        return NULL;
    }
    m->environment = environment;
    m->logger = logger;
    m->co_simulation = co_simulation;
    m->x[0] = 1.0;
    m->x[1] = 0.0;
    m->delta = 0.3;
    m->alpha = -1.0;
    m->beta = 1.0;
    m->h = 1e-4;
    if (loggingOn) {
        logf_(m, fmi3OK, "logEvents", "instantiated as %s", co_simulation ? "co-simulation" : "model exchange");
    }
    return m;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instanceName;
    (void)visible;
    return instantiate(instantiationToken, resourcePath, loggingOn, instanceEnvironment, logMessage, 0);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)instanceName;
    (void)visible;
    (void)requiredIntermediateVariables;
    if (eventModeUsed || earlyReturnAllowed || nRequiredIntermediateVariables != 0 || intermediateUpdate != NULL) {
        if (logMessage) {
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       "this FMU has no event mode, no early return and no intermediate update");
        }
        return NULL;
    }
    return instantiate(instantiationToken, resourcePath, loggingOn, instanceEnvironment, logMessage, 1);
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    ((Model *)instance)->time = startTime;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    ((Model *)instance)->initialized = 1;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 value[], size_t nValues) {
    Model *m = (Model *)instance;
    double dx[2];
    size_t i;
    if (nValues != nvr) {
        logf_(m, fmi3Error, "logStatusError", "fmi3GetFloat64: %zu values for %zu variables", nValues, nvr);
        return fmi3Error;
    }
    derivatives(m, m->x, dx);
    if (m->fault == 1.0) {
        dx[1] = NAN;
    }
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_U: value[i] = m->u; break;
        case VR_D: value[i] = m->d; break;
        case VR_X1: value[i] = m->x[0]; break;
        case VR_X2: value[i] = m->x[1]; break;
        case VR_DELTA: value[i] = m->delta; break;
        case VR_ALPHA: value[i] = m->alpha; break;
        case VR_BETA: value[i] = m->beta; break;
        case VR_H: value[i] = m->h; break;
        case VR_DER_X1: value[i] = dx[0]; break;
        case VR_DER_X2: value[i] = dx[1]; break;
        case VR_FAULT: value[i] = m->fault; break;
        case VR_T_KICK: value[i] = m->t_kick; break;
        case VR_TIME: value[i] = m->time; break;
        default:
            logf_(m, fmi3Error, "logStatusError", "fmi3GetFloat64: unknown value reference %u", vr[i]);
            return fmi3Error;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 value[], size_t nValues) {
    Model *m = (Model *)instance;
    size_t i;
    if (nValues != nvr) {
        logf_(m, fmi3Error, "logStatusError", "fmi3SetFloat64: %zu values for %zu variables", nValues, nvr);
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_U: m->u = value[i]; break;
        case VR_D: m->d = value[i]; break;
        case VR_X1: m->x[0] = value[i]; break;
        case VR_X2: m->x[1] = value[i]; break;
        case VR_DELTA: m->delta = value[i]; break;
        case VR_ALPHA: m->alpha = value[i]; break;
        case VR_BETA: m->beta = value[i]; break;
        case VR_FAULT: m->fault = value[i]; break;
        case VR_H:
        case VR_T_KICK:
            if (m->initialized) {
                logf_(m, fmi3Error, "logStatusError",
                      "fmi3SetFloat64: value reference %u is a fixed parameter, settable only before initialization",
                      vr[i]);
                return fmi3Error;
            }
            if (vr[i] == VR_H) {
                m->h = value[i];
            } else {
                m->t_kick = value[i];
            }
            break;
        default:
            logf_(m, fmi3Error, "logStatusError", "fmi3SetFloat64: value reference %u cannot be set", vr[i]);
            return fmi3Error;
        }
    }
    return fmi3OK;
}

/* Model exchange. */

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { (void)instance; return fmi3OK; }

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    Model *m = (Model *)instance;
    *discreteStatesNeedUpdate = fmi3False;
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = fmi3False;
    if (m->t_kick > 0 && !m->kicked && m->time >= m->t_kick) {
        m->x[1] += 1.0;
        m->kicked = 1;
        *valuesOfContinuousStatesChanged = fmi3True;
    }
    *nextEventTimeDefined = (m->t_kick > 0 && !m->kicked) ? fmi3True : fmi3False;
    *nextEventTime = m->t_kick;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { (void)instance; return fmi3OK; }

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    Model *m = (Model *)instance;
    (void)noSetFMUStatePriorToCurrentPoint;
    *enterEventMode = fmi3False;
    *terminateSimulation = m->fault == 5.0 ? fmi3True : fmi3False;
    if (*terminateSimulation) {
        logf_(m, fmi3OK, "logEvents", "terminating at t = %g as asked", m->time);
    }
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    ((Model *)instance)->time = time;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t nx) {
    Model *m = (Model *)instance;
    if (nx != 2) {
        logf_(m, fmi3Error, "logStatusError", "fmi3SetContinuousStates: nx = %zu, 2 expected", nx);
        return fmi3Error;
    }
    m->x[0] = x[0];
    m->x[1] = x[1];
    return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 dx[], size_t nx) {
    Model *m = (Model *)instance;
    if (nx != 2) {
        logf_(m, fmi3Error, "logStatusError", "fmi3GetContinuousStateDerivatives: nx = %zu, 2 expected", nx);
        return fmi3Error;
    }
    if (m->fault == 2.0) {
        logf_(m, fmi3Error, "logStatusError", "fault injected in fmi3GetContinuousStateDerivatives at t = %g", m->time);
        return fmi3Error;
    }
    if (m->fault == 3.0) {
        logf_(m, fmi3Fatal, "logStatusFatal", "fatal fault injected at t = %g", m->time);
        return fmi3Fatal;
    }
    derivatives(m, m->x, dx);
    if (m->fault == 1.0) {
        dx[1] = NAN;
    }
    return fmi3OK;
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 z[], size_t ni) {
    (void)instance; (void)z;
    return ni == 0 ? fmi3OK : fmi3Error;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx) {
    Model *m = (Model *)instance;
    if (nx != 2) {
        return fmi3Error;
    }
    x[0] = m->x[0];
    x[1] = m->x[1];
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    (void)instance;
    *nContinuousStates = 2;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    (void)instance;
    *nEventIndicators = 0;
    return fmi3OK;
}

/* Co-simulation. */

#ifndef OMIT_DO_STEP
fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 step,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Model *m = (Model *)instance;
    double n_real = round(step / m->h);
    long n = n_real < 1.0 ? 1 : (long)n_real;
    double hh = step / (double)n;
    long k;
    int i;
    (void)noSetFMUStatePriorToCurrentPoint;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = t;
    if (m->fault == 2.0) {
        logf_(m, fmi3Error, "logStatusError", "fault injected in fmi3DoStep at t = %g", t);
        return fmi3Error;
    }
    if (m->fault == 4.0) {
        logf_(m, fmi3Discard, "logStatusDiscard", "step of %g from t = %g discarded", step, t);
        return fmi3Discard;
    }
    if (m->fault == 5.0) {
        logf_(m, fmi3OK, "logEvents", "terminating at t = %g as asked", t);
        *terminateSimulation = fmi3True;
        return fmi3OK;
    }
    if (m->fault == 6.0) {
        n = n / 2 > 0 ? n / 2 : 1;
        *earlyReturn = fmi3True;
    }
    for (k = 0; k < n; k++) {
        double k1[2], k2[2], k3[2], k4[2], y[2];
        derivatives(m, m->x, k1);
        for (i = 0; i < 2; i++) y[i] = m->x[i] + 0.5 * hh * k1[i];
        derivatives(m, y, k2);
        for (i = 0; i < 2; i++) y[i] = m->x[i] + 0.5 * hh * k2[i];
        derivatives(m, y, k3);
        for (i = 0; i < 2; i++) y[i] = m->x[i] + hh * k3[i];
        derivatives(m, y, k4);
        for (i = 0; i < 2; i++) m->x[i] += hh / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    if (m->fault == 1.0) {
        m->x[0] = NAN;
    }
    m->time = t + (double)n * hh;
    *lastSuccessfulTime = m->time;
    return fmi3OK;
}
#endif
