/* The Duffing plant shared by the FMI 2.0 and FMI 3.0 model-exchange FMUs:
 *
 *     x1' = x2
 *     x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d
 *
 * The same equation as duffing.py (the pythonfmu co-simulation FMU), with the same names and
 * value references for u, d, x1, x2, delta, alpha, beta. No events. */
#ifndef DUFFING_MODEL_H
#define DUFFING_MODEL_H

/* The GUID (FMI 2.0) and instantiation token (FMI 3.0) that modelDescription.xml must name;
 * build_me.py checks that both XML files carry it. */
#define DUFFING_TOKEN "{5f0c8a4e-3b7d-4e61-9a2f-d0ff1e5a0036}"

enum {
    VR_U = 0,
    VR_D = 1,
    VR_X1 = 2,
    VR_X2 = 3,
    VR_DELTA = 4,
    VR_ALPHA = 5,
    VR_BETA = 6,
    VR_DER_X1 = 7,
    VR_DER_X2 = 8,
    VR_TIME = 9,
    N_VR = 10
};

#define N_STATES 2

typedef struct {
    double time;
    double x[N_STATES];
    double u, d;
    double delta, alpha, beta;
} DuffingModel;

static void duffing_defaults(DuffingModel *m) {
    m->time = 0.0;
    m->x[0] = 1.0;
    m->x[1] = 0.0;
    m->u = 0.0;
    m->d = 0.0;
    m->delta = 0.3;
    m->alpha = -1.0;
    m->beta = 1.0;
}

static void duffing_derivatives(const DuffingModel *m, double dx[N_STATES]) {
    double x1 = m->x[0], x2 = m->x[1];
    dx[0] = x2;
    dx[1] = -m->delta * x2 - m->alpha * x1 - m->beta * x1 * x1 * x1 + m->u + m->d;
}

/* The value of a variable, 0 on success, -1 for an unknown value reference. */
static int duffing_get(const DuffingModel *m, unsigned vr, double *value) {
    double dx[N_STATES];
    switch (vr) {
    case VR_U: *value = m->u; return 0;
    case VR_D: *value = m->d; return 0;
    case VR_X1: *value = m->x[0]; return 0;
    case VR_X2: *value = m->x[1]; return 0;
    case VR_DELTA: *value = m->delta; return 0;
    case VR_ALPHA: *value = m->alpha; return 0;
    case VR_BETA: *value = m->beta; return 0;
    case VR_DER_X1: duffing_derivatives(m, dx); *value = dx[0]; return 0;
    case VR_DER_X2: duffing_derivatives(m, dx); *value = dx[1]; return 0;
    case VR_TIME: *value = m->time; return 0;
    default: return -1;
    }
}

/* Sets a variable, 0 on success, -1 for an unknown value reference, -2 for one that cannot be
 * set (a derivative or the time). */
static int duffing_set(DuffingModel *m, unsigned vr, double value) {
    switch (vr) {
    case VR_U: m->u = value; return 0;
    case VR_D: m->d = value; return 0;
    case VR_X1: m->x[0] = value; return 0;
    case VR_X2: m->x[1] = value; return 0;
    case VR_DELTA: m->delta = value; return 0;
    case VR_ALPHA: m->alpha = value; return 0;
    case VR_BETA: m->beta = value; return 0;
    case VR_DER_X1:
    case VR_DER_X2:
    case VR_TIME: return -2;
    default: return -1;
    }
}

#endif
