"""The exceptions of ppctl: bad input, a funnel left, a run that could not start."""

from __future__ import annotations

from typing import List, NamedTuple, Optional


class Problem(NamedTuple):
    """One problem with one key of a scenario."""

    key: str
    """Dotted path of the key (``controller.k.1``, ``simulation.dt``, ``set``)."""
    value: str
    """The value as written (TOML), or ``(missing)``."""
    message: str
    """What is wrong and what is allowed."""


class ScenarioError(ValueError):
    """A scenario (or a study, or an override) that cannot be read: the file, the TOML, a key
    or a value.

    ``key``, ``value`` and ``message`` are those of the first problem (``key`` and ``value``
    are None for a file that cannot be read or is not TOML); ``problems`` lists every problem.
    ``str(error)`` is the full message, one line a problem, as ``ppctl check`` prints it.
    """

    def __init__(
        self,
        text: str,
        *,
        file: Optional[str] = None,
        problems: Optional[list] = None,
        detail: Optional[str] = None,
        line: Optional[int] = None,
        column: Optional[int] = None,
    ) -> None:
        super().__init__(text)
        self.file: Optional[str] = file
        self.problems: List[Problem] = [Problem(*p) for p in (problems or [])]
        self.line: Optional[int] = line
        self.column: Optional[int] = column
        first = self.problems[0] if self.problems else None
        self.key: Optional[str] = first.key if first else None
        self.value: Optional[str] = first.value if first else None
        self.message: str = first.message if first else (detail or text)


class FunnelViolated(Exception):
    """The tracking error left its funnel (raised with ``raise_on_violation=True``, and when
    $e(0)$ is outside the funnel so that no run can start).

    ``t`` is when; ``stage`` whose funnel (1 = the tracking error's, $i \\ge 2$ an inner
    stage's of ppc-lc or funnel control); ``error``, ``lower`` and ``upper`` are the quantity that
    funnel holds and its bounds then (None where not known); ``run`` is the run up to then (None
    if it could not start).
    """

    def __init__(
        self,
        text: str,
        *,
        t: Optional[float] = None,
        stage: Optional[int] = None,
        error: Optional[float] = None,
        lower: Optional[float] = None,
        upper: Optional[float] = None,
        run: object = None,
    ) -> None:
        super().__init__(text)
        self.t = t
        self.stage = stage
        self.error = error
        self.lower = lower
        self.upper = upper
        self.run = run


class SimulationError(RuntimeError):
    """A run that could not start for another reason than the funnel (a non-finite initial
    state, an integrator setting out of range)."""

    def __init__(self, text: str) -> None:
        super().__init__(text)


for _cls in (Problem, ScenarioError, FunnelViolated, SimulationError):
    _cls.__module__ = "ppctl"
