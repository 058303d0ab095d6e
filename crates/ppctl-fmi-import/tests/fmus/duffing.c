/* A Duffing oscillator as an FMI 2.0 FMU for both model exchange and co-simulation, written
 * for the tests of ppctl-fmi-import against the standard's headers (../../include):
 *
 *     x1' = x2
 *     x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d
 *
 * Co-simulation: fmi2DoStep(t, H) holds u and d and takes n = max(1, round(H/h)) classical RK4
 * steps of H/n. Model exchange: the derivatives above, and one time event if t_kick > 0: at
 * t_kick, x2 jumps by +1 (co-simulation ignores t_kick).
 *
 * The parameter `fault` injects failures for the tests:
 *   1  the derivatives (ME) and the states after fmi2DoStep (CS) are NaN
 *   2  fmi2GetDerivatives and fmi2DoStep return fmi2Error, with a log message longer than 1024
 *      bytes (the logger shim's heap path)
 *   3  fmi2GetDerivatives returns fmi2Fatal
 *   4  fmi2DoStep returns fmi2Discard
 *   5  fmi2CompletedIntegratorStep asks to terminate
 *
 * Compile with -DOMIT_DO_STEP to leave fmi2DoStep out (the missing-function test). Memory comes
 * from the environment's allocateMemory and goes back through freeMemory, and every message
 * goes through its logger, so the callbacks are exercised. No global state: two instances are
 * independent. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "fmi2Functions.h"

#define GUID "{d0ff1e5a-ppct-4fmi-import-duffing00036}"

enum {
    VR_U, VR_D, VR_X1, VR_X2, VR_DELTA, VR_ALPHA, VR_BETA, VR_H, VR_DER_X1, VR_DER_X2,
    VR_FAULT, VR_T_KICK, VR_TIME, N_VR
};

typedef struct {
    const fmi2CallbackFunctions *functions;
    char name[128];
    fmi2Type type;
    int initialized;
    int kicked;
    double time;
    double x[2];
    double u, d, delta, alpha, beta, h, fault, t_kick;
} Model;

#define LOG(m, status, category, ...) \
    (m)->functions->logger((m)->functions->componentEnvironment, (m)->name, (status), (category), __VA_ARGS__)

static void derivatives(const Model *m, const double x[2], double dx[2]) {
    dx[0] = x[1];
    dx[1] = -m->delta * x[1] - m->alpha * x[0] - m->beta * x[0] * x[0] * x[0] + m->u + m->d;
}

static const char *long_text(void) {
    static char text[2001];
    if (text[0] == 0) {
        memset(text, 'x', 2000);
        text[2000] = 0;
    }
    return text;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Model *m;
    struct stat st;
    (void)visible;
    if (functions == NULL || functions->logger == NULL || functions->allocateMemory == NULL) {
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, GUID) != 0) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", "GUID %s does not match the model's %s",
                          fmuGUID ? fmuGUID : "(null)", GUID);
        return NULL;
    }
    if (fmuResourceLocation == NULL || strncmp(fmuResourceLocation, "file://", 7) != 0 ||
        stat(fmuResourceLocation + 7, &st) != 0 || !S_ISDIR(st.st_mode)) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", "resource location %s is no file:// URI of a folder",
                          fmuResourceLocation ? fmuResourceLocation : "(null)");
        return NULL;
    }
    m = (Model *)functions->allocateMemory(1, sizeof(Model));
    if (m == NULL) {
        return NULL;
    }
    m->functions = functions;
    snprintf(m->name, sizeof m->name, "%s", instanceName ? instanceName : "");
    m->type = fmuType;
    m->x[0] = 1.0;
    m->x[1] = 0.0;
    m->delta = 0.3;
    m->alpha = -1.0;
    m->beta = 1.0;
    m->h = 1e-4;
    if (loggingOn) {
        LOG(m, fmi2OK, "logEvents", "instantiated %s as %s", m->name,
            fmuType == fmi2ModelExchange ? "model exchange" : "co-simulation");
    }
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Model *m = (Model *)c;
    if (m != NULL) {
        m->functions->freeMemory(m);
    }
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Model *m = (Model *)c;
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    m->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    ((Model *)c)->initialized = 1;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Model *m = (Model *)c;
    double dx[2];
    size_t i;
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
            LOG(m, fmi2Error, "logStatusError", "fmi2GetReal: unknown value reference %u", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Model *m = (Model *)c;
    size_t i;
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
                LOG(m, fmi2Error, "logStatusError",
                    "fmi2SetReal: value reference %u is a fixed parameter, settable only before initialization",
                    vr[i]);
                return fmi2Error;
            }
            if (vr[i] == VR_H) {
                m->h = value[i];
            } else {
                m->t_kick = value[i];
            }
            break;
        default:
            LOG(m, fmi2Error, "logStatusError", "fmi2SetReal: value reference %u cannot be set", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* Model exchange. */

fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Model *m = (Model *)c;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    if (m->t_kick > 0 && !m->kicked && m->time >= m->t_kick) {
        m->x[1] += 1.0;
        m->kicked = 1;
        info->valuesOfContinuousStatesChanged = fmi2True;
    }
    info->nextEventTimeDefined = (m->t_kick > 0 && !m->kicked) ? fmi2True : fmi2False;
    info->nextEventTime = m->t_kick;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    Model *m = (Model *)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    *enterEventMode = fmi2False;
    *terminateSimulation = m->fault == 5.0 ? fmi2True : fmi2False;
    if (*terminateSimulation) {
        LOG(m, fmi2OK, "logEvents", "terminating at t = %g as asked", m->time);
    }
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    ((Model *)c)->time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    Model *m = (Model *)c;
    if (nx != 2) {
        LOG(m, fmi2Error, "logStatusError", "fmi2SetContinuousStates: nx = %zu, 2 expected", nx);
        return fmi2Error;
    }
    m->x[0] = x[0];
    m->x[1] = x[1];
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    Model *m = (Model *)c;
    if (nx != 2) {
        LOG(m, fmi2Error, "logStatusError", "fmi2GetDerivatives: nx = %zu, 2 expected", nx);
        return fmi2Error;
    }
    if (m->fault == 2.0) {
        LOG(m, fmi2Error, "logStatusError", "fault injected in fmi2GetDerivatives at t = %g: %s",
            m->time, long_text());
        return fmi2Error;
    }
    if (m->fault == 3.0) {
        LOG(m, fmi2Fatal, "logStatusFatal", "fatal fault injected at t = %g", m->time);
        return fmi2Fatal;
    }
    derivatives(m, m->x, dx);
    if (m->fault == 1.0) {
        dx[1] = NAN;
    }
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t ni) {
    (void)c; (void)z;
    return ni == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    Model *m = (Model *)c;
    if (nx != 2) {
        return fmi2Error;
    }
    x[0] = m->x[0];
    x[1] = m->x[1];
    return fmi2OK;
}

/* Co-simulation. */

#ifndef OMIT_DO_STEP
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real step, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Model *m = (Model *)c;
    double n_real = round(step / m->h);
    long n = n_real < 1.0 ? 1 : (long)n_real;
    double hh = step / (double)n;
    long k;
    int i;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (m->fault == 2.0) {
        LOG(m, fmi2Error, "logStatusError", "fault injected in fmi2DoStep at t = %g: %s", t, long_text());
        return fmi2Error;
    }
    if (m->fault == 4.0) {
        LOG(m, fmi2Discard, "logStatusDiscard", "step of %g from t = %g discarded", step, t);
        return fmi2Discard;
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
    m->time = t + step;
    return fmi2OK;
}
#endif
