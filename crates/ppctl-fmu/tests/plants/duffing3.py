"""The Duffing oscillator of duffing.py as an FMI 3.0 co-simulation FMU, written as a user of
pythonfmu3 (PyPI) writes one.

    x1' = x2
    x2' = f(x1, x2) + u + d,    f = -delta*x2 - alpha*x1 - beta*x1^3

u (after ppctl's actuator) and d are inputs held over each communication step. do_step
integrates with classical RK4 at the internal step h, shortened to step_size/n with
n = max(1, round(step_size/h)) so that a whole number of steps covers the communication step.
x1 and x2 are outputs whose start values (initial = exact) are the initial state. FMI 3.0 asks
for an independent variable: `time`, registered last so that the other value references are
those of duffing.py.

Build: ``python -m pythonfmu3 build -f duffing3.py -d OUT`` (or ``python build.py OUT Duffing3``)
gives OUT/Duffing3.fmu.
"""

from pythonfmu3 import DefaultExperiment, Fmi3Causality, Fmi3Initial, Fmi3Slave, Fmi3Variability, Float64


class Duffing3(Fmi3Slave):
    author = "ppctl tests"
    description = "Duffing oscillator x1' = x2, x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d (RK4 at h), FMI 3.0"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=20.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.d = 0.0
        self.x1 = 1.0
        self.x2 = 0.0
        self.delta = 0.3
        self.alpha = -1.0
        self.beta = 1.0
        self.h = 1e-4
        self.time = 0.0
        # Registration order is the value reference: u 0, d 1, x1 2, x2 3, delta 4, alpha 5, beta 6, h 7, time 8.
        self.register_variable(Float64("u", causality=Fmi3Causality.input, variability=Fmi3Variability.continuous,
                                       start=0.0, description="control input (after the actuator), held over the step"))
        self.register_variable(Float64("d", causality=Fmi3Causality.input, variability=Fmi3Variability.continuous,
                                       start=0.0, description="disturbance, held over the step"))
        self.register_variable(Float64("x1", causality=Fmi3Causality.output, variability=Fmi3Variability.continuous,
                                       initial=Fmi3Initial.exact, description="position; its start is x1(0)"))
        self.register_variable(Float64("x2", causality=Fmi3Causality.output, variability=Fmi3Variability.continuous,
                                       initial=Fmi3Initial.exact, description="velocity; its start is x2(0)"))
        self.register_variable(Float64("delta", causality=Fmi3Causality.parameter, variability=Fmi3Variability.tunable,
                                       description="damping"))
        self.register_variable(Float64("alpha", causality=Fmi3Causality.parameter, variability=Fmi3Variability.tunable,
                                       description="linear stiffness"))
        self.register_variable(Float64("beta", causality=Fmi3Causality.parameter, variability=Fmi3Variability.tunable,
                                       description="cubic stiffness"))
        self.register_variable(Float64("h", causality=Fmi3Causality.parameter, variability=Fmi3Variability.fixed,
                                       description="internal RK4 step (s)"))
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous, description="time"))

    def rhs(self, x1, x2, u, d):
        return x2, -self.delta * x2 - self.alpha * x1 - self.beta * x1 ** 3 + u + d

    def do_step(self, current_time, step_size):
        n = max(1, round(step_size / self.h))
        h = step_size / n
        u, d = self.u, self.d
        x1, x2 = self.x1, self.x2
        for _ in range(n):
            a1, b1 = self.rhs(x1, x2, u, d)
            a2, b2 = self.rhs(x1 + h / 2 * a1, x2 + h / 2 * b1, u, d)
            a3, b3 = self.rhs(x1 + h / 2 * a2, x2 + h / 2 * b2, u, d)
            a4, b4 = self.rhs(x1 + h * a3, x2 + h * b3, u, d)
            x1 += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
            x2 += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
        self.x1, self.x2 = x1, x2
        self.time = current_time + step_size
        return True
