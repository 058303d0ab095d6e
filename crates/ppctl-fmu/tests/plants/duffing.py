"""A Duffing oscillator as an FMI 2.0 co-simulation FMU, written as a user of pythonfmu writes one.

    x1' = x2
    x2' = f(x1, x2) + u + d,    f = -delta*x2 - alpha*x1 - beta*x1^3

u (after ppctl's actuator) and d are inputs held over each communication step. do_step
integrates with classical RK4 at the internal step h, shortened to step_size/n with
n = max(1, round(step_size/h)) so that a whole number of steps covers the communication step.
x1 and x2 are outputs whose start values (initial = exact) are the initial state.

Build: ``pythonfmu build -f duffing.py -d OUT`` (or ``python build.py OUT``) gives OUT/Duffing.fmu.
"""

from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real


class Duffing(Fmi2Slave):
    author = "ppctl tests"
    description = "Duffing oscillator x1' = x2, x2' = -delta*x2 - alpha*x1 - beta*x1^3 + u + d (RK4 at h)"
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
        # Registration order is the value reference: u 0, d 1, x1 2, x2 3, delta 4, alpha 5, beta 6, h 7.
        self.register_variable(Real("u", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                    description="control input (after the actuator), held over the step"))
        self.register_variable(Real("d", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                    description="disturbance, held over the step"))
        self.register_variable(Real("x1", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                                    initial=Fmi2Initial.exact, description="position; its start is x1(0)"))
        self.register_variable(Real("x2", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                                    initial=Fmi2Initial.exact, description="velocity; its start is x2(0)"))
        self.register_variable(Real("delta", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable,
                                    description="damping"))
        self.register_variable(Real("alpha", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable,
                                    description="linear stiffness"))
        self.register_variable(Real("beta", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable,
                                    description="cubic stiffness"))
        self.register_variable(Real("h", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                                    description="internal RK4 step (s)"))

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
        return True
