"""The flexible-joint arm of benchmarks/flexible-joint.toml as an FMI 2.0 co-simulation FMU
(pythonfmu), in normal form of order 4:

    x1' = x2,  x2' = x3,  x3' = x4,
    x4' = f + u + d,  f = a*sin(x1)*x2^2 - a*cos(x1)*x3 - (k_j + k_i)*x3 - k_j*a*sin(x1)

with a = MgL/I = 10, k_i = k/I = 100, k_j = k/J = 100 (the benchmark's
f = 10*sin(x1)*x2^2 - 10*cos(x1)*x3 - 200*x3 - 1000*sin(x1)). u is the torque after ppctl's
actuator (the benchmark's dead-zone of slope 100 is the input gain). u and d are held over each
communication step; do_step integrates with classical RK4 at the internal step h, shortened to
step_size/n with n = max(1, round(step_size/h)). x1..x4 are outputs whose start values
(initial = exact) are the initial state, [0.4, 0, 0, 0] as in the benchmark.

Build: ``pythonfmu build -f flexible_joint.py -d OUT`` (or ``python build.py OUT``) gives
OUT/FlexibleJoint.fmu.
"""

import math

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real


class FlexibleJoint(Fmi2Slave):
    author = "ppctl tests"
    description = "Flexible-joint arm in normal form (order 4), RK4 at h"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.d = 0.0
        self.x1 = 0.4
        self.x2 = 0.0
        self.x3 = 0.0
        self.x4 = 0.0
        self.a = 10.0
        self.k_i = 100.0
        self.k_j = 100.0
        self.h = 1e-4
        # Value references in registration order: u 0, d 1, x1..x4 2..5, a 6, k_i 7, k_j 8, h 9.
        self.register_variable(Real("u", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                    description="torque after the actuator, held over the step"))
        self.register_variable(Real("d", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                    description="disturbance, held over the step"))
        for i, what in enumerate(["link angle y", "y'", "y''", "y'''"], start=1):
            self.register_variable(Real(f"x{i}", causality=Fmi2Causality.output,
                                        variability=Fmi2Variability.continuous, initial=Fmi2Initial.exact,
                                        description=f"{what}; its start is x{i}(0)"))
        self.register_variable(Real("a", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable,
                                    description="MgL/I (1/s^2)"))
        self.register_variable(Real("k_i", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable,
                                    description="k/I, joint stiffness over link inertia (1/s^2)"))
        self.register_variable(Real("k_j", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable,
                                    description="k/J, joint stiffness over motor inertia (1/s^2)"))
        self.register_variable(Real("h", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                    description="internal RK4 step (s)"))

    def rhs(self, x, u, d):
        x1, x2, x3, x4 = x
        s = math.sin(x1)
        f = self.a * s * x2 * x2 - self.a * math.cos(x1) * x3 - (self.k_j + self.k_i) * x3 - self.k_j * self.a * s
        return (x2, x3, x4, f + u + d)

    def do_step(self, current_time, step_size):
        n = max(1, round(step_size / self.h))
        h = step_size / n
        u, d = self.u, self.d
        x = (self.x1, self.x2, self.x3, self.x4)
        for _ in range(n):
            k1 = self.rhs(x, u, d)
            k2 = self.rhs(tuple(a + h / 2 * b for a, b in zip(x, k1)), u, d)
            k3 = self.rhs(tuple(a + h / 2 * b for a, b in zip(x, k2)), u, d)
            k4 = self.rhs(tuple(a + h * b for a, b in zip(x, k3)), u, d)
            x = tuple(a + h / 6 * (p + 2 * q + 2 * r + s) for a, p, q, r, s in zip(x, k1, k2, k3, k4))
        self.x1, self.x2, self.x3, self.x4 = x
        return True
