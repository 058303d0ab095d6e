"""ppctl: prescribed-performance control of uncertain nonlinear systems, from Python.

The simulator is ppctl's Rust core; a scenario (a TOML file, TOML text or a dict, in the format
of ``docs/scenarios.md``) runs exactly as ``ppctl run`` runs it, with the GIL released, and comes
back as a :class:`Run` of float64 numpy arrays::

    import ppctl
    run = ppctl.run("scenarios/paper-proposed.toml", set={"controller.ts": 3})
    run.t, run.e, run.lower, run.upper, run.u
    run.metrics["max_abs_error_after_ts"]

Bad input raises :class:`ScenarioError`; a run that leaves its funnel has an ``outcome`` other
than ``"kept"`` (``"left"``, ``"stopped"``, ``"failed"``, as in ``metrics.json``), or raises
:class:`FunnelViolated` with ``raise_on_violation=True``.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Iterator, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _ppctl
from ._errors import FunnelViolated, Problem, ScenarioError, SimulationError

__all__ = [
    "Run",
    "run",
    "check",
    "to_toml",
    "compare",
    "study",
    "certify",
    "tune",
    "falsify",
    "reproduce",
    "ScenarioError",
    "FunnelViolated",
    "SimulationError",
    "Problem",
    "METRICS",
    "__version__",
]

__version__: str = _ppctl.__version__

#: The names of the metrics, in the order of ``metrics.json``.
METRICS: Tuple[str, ...] = tuple(_ppctl.metric_names())

Scenario = Union[str, "os.PathLike[str]", Mapping[str, Any]]
Overrides = Union[None, Mapping[str, Any], List[str], str]


def _source(scenario: Scenario) -> Tuple[str, Any]:
    """What a scenario argument is: ``("dict", d)``, ``("path", p)`` or ``("text", s)``."""
    if isinstance(scenario, Mapping):
        return "dict", dict(scenario)
    if isinstance(scenario, os.PathLike):
        return "path", os.fspath(scenario)
    if isinstance(scenario, str):
        # A file that exists is a path; text with a newline or an `=` is TOML; anything else
        # is taken as a path, so that a misspelt file name is reported as a missing file.
        if os.path.exists(scenario) or ("\n" not in scenario and "=" not in scenario):
            return "path", scenario
        return "text", scenario
    raise TypeError(
        f"scenario is a {type(scenario).__name__}; expected a path, TOML text or a dict"
    )


def _integrator(integrator: Optional[str]) -> Optional[Dict[str, Any]]:
    return None if integrator is None else {"simulation.integrator": integrator}


class Run:
    """One simulated run: every recorded signal as a float64 numpy array, the metrics, and how
    it ended.

    The arrays are those of ``trajectory.csv`` (a row per ``simulation.record_interval``):
    ``t``, ``x`` (samples × n: $\\xi_1 \\ldots \\xi_n$), ``yd``, ``e``, ``lower``, ``upper``,
    ``mu`` ($u_\\mu$, the controller's output), ``u`` (after the actuator), ``fbar``
    ($\\bar f$), ``fhat`` ($\\hat f$, None for a law without an observer); every other
    column by name, ``run["sigma"]``, listed in ``columns``.
    """

    __slots__ = (
        "_data",
        "_x",
        "columns",
        "metrics",
        "outcome",
        "reason",
        "funnel_left_at",
        "ended_at",
        "stage",
        "provenance",
        "scenario",
        "ts",
        "final_band",
        "steps",
        "origin",
        "_violation",
    )

    def __init__(self, result: Dict[str, Any]) -> None:
        self.columns: List[str] = list(result["names"])
        self._data: Dict[str, np.ndarray] = dict(zip(self.columns, result["columns"]))
        for a in self._data.values():
            a.flags.writeable = False
        self._x: Optional[np.ndarray] = None
        #: The metrics of ``metrics.json`` by name (None where undefined); None if fewer
        #: than two samples were recorded.
        self.metrics: Optional[Dict[str, Optional[float]]] = result["metrics"]
        #: ``"kept"`` (complete, inside the funnel throughout: the only success),
        #: ``"left"`` (complete, outside the funnel at some sample), ``"stopped"`` (a law that
        #: needs the funnel could not go on) or ``"failed"`` (a non-finite value, a step
        #: limit), as ``metrics.json`` says.
        self.outcome: str = result["outcome"]
        #: Why the run stopped early, if it did.
        self.reason: Optional[str] = result["reason"]
        #: When $e$ first left its funnel, or None.
        self.funnel_left_at: Optional[float] = result["funnel_left_at"]
        #: When a run that did not reach its end stopped, or None.
        self.ended_at: Optional[float] = result["ended_at"]
        #: For ``"stopped"``: the stage whose funnel was left (1 = the tracking error).
        self.stage: Optional[int] = result["stage"]
        #: The overrides, integrator, sampling and noise that produced the run.
        self.provenance: Dict[str, Any] = result["provenance"]
        #: The resolved scenario, every default filled in.
        self.scenario: Dict[str, Any] = result["scenario"]
        #: The funnel's preset time $t_s$ (None if not finite).
        self.ts: Optional[float] = result["ts"]
        #: The funnel's final band (lower, upper).
        self.final_band: Tuple[float, float] = tuple(result["final_band"])
        #: Accepted integrator steps.
        self.steps: int = result["steps"]
        #: Where the scenario came from (a path, ``<string>``, ``<dict>``).
        self.origin: str = result["origin"]
        self._violation: Optional[Dict[str, float]] = result["violation"]

    # -- columns -----------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._data[name]
        except KeyError:
            raise KeyError(
                f"no column {name!r}; recorded: {', '.join(self.columns)}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._data

    def __len__(self) -> int:
        """The number of samples."""
        return len(self._data["t"])

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __repr__(self) -> str:
        return (
            f"<ppctl.Run {self.origin}: {self.outcome}, {len(self)} samples, "
            f"t in [{self.t[0] if len(self) else float('nan')}, "
            f"{self.t[-1] if len(self) else float('nan')}]>"
        )

    @property
    def n(self) -> int:
        """The order of the plant."""
        return sum(1 for c in self.columns if c[:1] == "x" and c[1:].isdigit())

    @property
    def complete(self) -> bool:
        """Whether the run reached its end time (``"kept"`` or ``"left"``)."""
        return self.outcome in ("kept", "left")

    @property
    def kept(self) -> bool:
        """Whether the run kept its funnel: complete and inside it throughout."""
        return self.outcome == "kept"

    @property
    def t(self) -> np.ndarray:
        """Sample times."""
        return self._data["t"]

    @property
    def x(self) -> np.ndarray:
        """The plant's state, samples × n (column i is $\\xi_{i+1}$)."""
        if self._x is None:
            x = np.column_stack([self._data[f"x{i}"] for i in range(1, self.n + 1)])
            x.flags.writeable = False
            self._x = x
        return self._x

    @property
    def yd(self) -> np.ndarray:
        """The reference $\\xi_d$."""
        return self._data["yd"]

    @property
    def e(self) -> np.ndarray:
        """The tracking error $e = \\xi_1 - \\xi_d$."""
        return self._data["e"]

    @property
    def lower(self) -> np.ndarray:
        """The funnel's lower bound."""
        return self._data["lower"]

    @property
    def upper(self) -> np.ndarray:
        """The funnel's upper bound."""
        return self._data["upper"]

    @property
    def mu(self) -> np.ndarray:
        """The controller's output $u_\\mu$ (before the actuator)."""
        return self._data["mu"]

    @property
    def u(self) -> np.ndarray:
        """The actuator's output $u$ (after the dead-zone or saturation)."""
        return self._data["u"]

    @property
    def fbar(self) -> np.ndarray:
        """The mixed disturbance $\\bar f = f + \\Delta\\mu + d$."""
        return self._data["fbar"]

    @property
    def fhat(self) -> Optional[np.ndarray]:
        """The observer's estimate $\\hat f$, or None for a law without one."""
        return self._data.get("fhat")

    # -- conversions -------------------------------------------------------------------
    def to_dict(self) -> Dict[str, np.ndarray]:
        """Every column by name (the arrays themselves, read-only)."""
        return dict(self._data)

    def to_pandas(self) -> "Any":
        """The trajectory as a pandas DataFrame, a column per signal (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self._data, columns=self.columns)

    def to_polars(self) -> "Any":
        """The trajectory as a polars DataFrame, a column per signal (needs polars)."""
        import polars as pl

        return pl.DataFrame({c: self._data[c] for c in self.columns})

    def plot(self, path: Optional[Union[str, "os.PathLike[str]"]] = None) -> "Any":
        """Draws e(t) in its funnel and u(t) (needs matplotlib); returns the figure, and
        writes it to ``path`` if given (the format from its extension)."""
        import matplotlib.pyplot as plt

        fig, (ax_e, ax_u) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
        ax_e.fill_between(self.t, self.lower, self.upper, color="0.9", label="funnel")
        ax_e.plot(self.t, self.lower, color="0.4", lw=0.8)
        ax_e.plot(self.t, self.upper, color="0.4", lw=0.8)
        ax_e.plot(self.t, self.e, color="C0", lw=1.2, label="e(t)")
        if self.ts is not None:
            ax_e.axvline(self.ts, color="0.6", ls="--", lw=0.8, label="$t_s$")
        ax_e.set_ylabel("e")
        ax_e.legend(loc="upper right")
        ax_u.plot(self.t, self.u, color="C1", lw=0.8, label="u(t)")
        ax_u.set_ylabel("u")
        ax_u.set_xlabel("t (s)")
        ax_u.legend(loc="upper right")
        title = self.scenario.get("name") or self.origin
        fig.suptitle(f"{title}: {self.outcome}")
        fig.tight_layout()
        if path is not None:
            fig.savefig(os.fspath(path), dpi=120)
        return fig

    def _violated(self) -> FunnelViolated:
        v = self._violation
        t = self.funnel_left_at
        if v is None and t is not None:
            # A law judged by the funnel ran on: the first sample outside it.
            k = int(np.searchsorted(self.t, t))
            v = {"t": t, "stage": 1, "error": self.e[k], "lower": self.lower[k],
                 "upper": self.upper[k]}
        v = v or {"t": t}
        text = self.reason or (
            f"{self.origin}: funnel left at t = {t}: e = {v.get('error')} is not inside "
            f"({v.get('lower')}, {v.get('upper')})"
        )
        return FunnelViolated(text, run=self, **v)


def run(
    scenario: Scenario,
    set: Overrides = None,
    integrator: Optional[str] = None,
    raise_on_violation: bool = False,
) -> Run:
    """Runs a scenario, as ``ppctl run`` does, and returns the :class:`Run`.

    Parameters
    ----------
    scenario:
        A path to a TOML file, TOML text, or a dict of the same tree
        (``{"plant": {"kind": "one-link", ...}, "controller": {...}}``).
    set:
        Overrides, as ``--set`` does: a dict ``{"controller.ts": 3, "controller.k.1": 4}``
        (a value of None removes the key, restoring its default), or a list of
        ``"key=value"`` strings.
    integrator:
        Shorthand for ``set={"simulation.integrator": ...}``: ``"rk4"``, ``"euler"`` or
        ``"dopri5"``; applied after ``set``.
    raise_on_violation:
        Raise :class:`FunnelViolated` if $e$ left its funnel, instead of returning a run
        whose ``outcome`` is ``"stopped"`` (or, for a law that runs on outside it,
        ``"left"``).

    Raises
    ------
    ScenarioError
        The scenario or an override is wrong (names the key, the value and what is allowed).
    FunnelViolated
        $e(0)$ is outside the funnel, or the run left it with ``raise_on_violation=True``.
    SimulationError
        The run could not start for another reason.
    """
    kind, source = _source(scenario)
    result = _ppctl.run(kind, source, set, _integrator(integrator))
    r = Run(result)
    if raise_on_violation and (r.funnel_left_at is not None or r.outcome == "stopped"):
        raise r._violated()
    return r


def check(scenario: Scenario, set: Overrides = None) -> Dict[str, Any]:
    """Reads, overrides and validates a scenario without running it (``ppctl check``);
    returns the resolved scenario as a dict, every default filled in. Raises
    :class:`ScenarioError`."""
    kind, source = _source(scenario)
    tree, _toml = _ppctl.check(kind, source, set, None)
    return tree


def to_toml(scenario: Scenario, set: Overrides = None) -> str:
    """The resolved scenario as TOML text, every default written out (what ``ppctl check``
    prints). Raises :class:`ScenarioError`."""
    kind, source = _source(scenario)
    _tree, text = _ppctl.check(kind, source, set, None)
    return text


def _as_file(scenario: Scenario, folder: str) -> str:
    """A scenario as a file the commands can read: a path as it is; text or a dict written
    into ``folder``."""
    kind, source = _source(scenario)
    if kind == "path":
        return source
    text = source if kind == "text" else _ppctl.tree_to_toml(source)
    path = os.path.join(folder, "scenario.toml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


def _read_csv(path: "Any") -> "Any":
    import pandas as pd

    # Rust writes the shortest form that reads back to the same double. pandas before 3 reads
    # it back exactly only with float_precision="round_trip"; from 3 on that is the default.
    if int(pd.__version__.split(".")[0]) < 3:
        return pd.read_csv(path, float_precision="round_trip")
    return pd.read_csv(path)


def compare(
    scenario: Scenario,
    controllers: Optional[List[str]] = None,
    set: Overrides = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    plots: bool = False,
    tune: Optional[int] = None,
) -> "Any":
    """Runs one scenario with several controllers, each judged by the same funnel, as
    ``ppctl compare`` does (``docs/comparison.md``); returns ``comparison.csv`` as a pandas
    DataFrame, one row a controller (needs pandas). With ``tune`` every controller is first
    tuned over its main gains with that many evaluations, as ``--tune`` does.

    ``controllers`` are kinds or ``[compare.NAME]`` tables (None: the scenario's
    ``[compare]`` list, else every kind that fits the plant). ``set`` overrides keys for every
    controller (``"KEY"``) or one (``"NAME:KEY"``), as ``--set`` does. The files
    (``comparison.csv/md/json`` and a folder a controller with its ``trajectory.csv``) go to
    ``out`` if given (``plots`` draws the figures too); without it nothing is written.
    A controller that leaves the funnel is a row (``funnel_kept`` False), not an exception.
    Raises :class:`ScenarioError` for bad input.
    """
    names = list(controllers) if controllers else None
    if out is None:
        import io

        kind, source = _source(scenario)
        return _read_csv(io.StringIO(_ppctl.compare_table(kind, source, names, set, tune)))
    import tempfile

    with tempfile.TemporaryDirectory(prefix="ppctl-compare-") as tmp:
        path = _as_file(scenario, tmp)
        folder = os.fspath(out)
        _ppctl.compare(path, folder, names, set, plots, tune)
        return _read_csv(os.path.join(folder, "comparison.csv"))


def study(
    study: Union[str, "os.PathLike[str]"],
    threads: Optional[int] = None,
    set: Overrides = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    plots: bool = False,
    client: Optional["Any"] = None,
    shards: Optional[int] = None,
) -> Tuple["Any", Dict[str, Any]]:
    """Runs a study file, as ``ppctl study`` does (``docs/studies.md``): the scenario over grids
    of its keys and random draws, on ``threads`` worker threads (None: every core), with the
    GIL released. Returns ``(runs, summary)``: ``runs.csv`` as a pandas DataFrame (a row a
    run: the varied keys, outcome, the metrics) and ``summary.json`` as a dict (needs pandas).

    ``set`` overrides keys: ``study.…`` keys change the study, others every run's scenario.
    With ``out`` the study's files go there as ``ppctl study`` writes them (``plots`` draws the
    figures too); without it nothing is written. Raises :class:`ScenarioError` for bad input.

    With a Dask ``client`` (``dask.distributed.Client``), the study runs as ``shards`` shares
    (default: one a worker), each on a worker in-process (the workers need the ``ppctl``
    package and the study's files at the same paths), and the parts merge into exactly the
    files one process writes.
    """
    import json

    if client is not None:
        import tempfile

        with tempfile.TemporaryDirectory() as scratch:
            folder = os.fspath(out) if out is not None else os.path.join(scratch, "study")
            parts = _on_cluster(client, "study", study, set, shards, threads, scratch)
            _ppctl.study_merge(parts, folder, plots)
            runs = _read_csv(os.path.join(folder, "runs.csv"))
            with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
                return runs, json.load(f)
    if out is None:
        import io

        runs_csv, summary_json = _ppctl.study_tables(os.fspath(study), threads, set)
        return _read_csv(io.StringIO(runs_csv)), json.loads(summary_json)
    folder = os.fspath(out)
    _ppctl.study(os.fspath(study), folder, threads, set, plots)
    runs = _read_csv(os.path.join(folder, "runs.csv"))
    with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    return runs, summary


def certify(
    file: Union[str, "os.PathLike[str]"],
    threads: Optional[int] = None,
    set: Overrides = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    plots: bool = False,
    client: Optional["Any"] = None,
    shards: Optional[int] = None,
) -> Tuple[Dict[str, Any], "Any"]:
    """Certifies as ``ppctl certify`` does (``docs/certify.md``): N fresh samples of the
    certify file's study, on ``threads`` worker threads (None: every core) with the GIL
    released, then "with confidence 1 − β, a run leaves its funnel with probability at most ε"
    issued or refused. Returns ``(certificate, runs)``: ``certificate.json`` as a dict
    (``holds``, ``statement`` or ``refused``, ``samples``, ``violations``,
    ``violation_interval``, ``smallest_margin``, ``check``, …) and ``runs.csv`` as a pandas
    DataFrame.

    A refused statement is a result (``certificate["holds"]`` is False), not an exception.
    ``set`` overrides keys: ``certify.…`` the certify file, ``study.…`` the study, others every
    run's scenario. With ``out`` the files of ``ppctl certify`` go there (``plots`` draws the
    margins' figure); without it nothing is kept. With a Dask ``client`` the samples run as
    ``shards`` shares on the cluster's workers, as for :func:`study`, and merge into exactly the
    single process's certificate. Raises :class:`ScenarioError` for bad input.
    """
    import json
    import tempfile

    with tempfile.TemporaryDirectory() as scratch:
        folder = os.fspath(out) if out is not None else os.path.join(scratch, "certify")
        if client is not None:
            parts = _on_cluster(client, "certify", file, set, shards, threads, scratch)
            text = _ppctl.certify_merge(parts, folder, plots)
        else:
            text = _ppctl.certify(os.fspath(file), folder, threads, set, plots, None)
        runs = _read_csv(os.path.join(folder, "runs.csv"))
        return json.loads(text), runs


def _part_files(
    kind: str, file: str, set: Overrides, share: Tuple[int, int], threads: Optional[int]
) -> Dict[str, bytes]:
    """On a worker: share ``share`` of a study or a certification, run in-process into a
    scratch folder; its files, by name, to send back."""
    import tempfile

    from ppctl import _ppctl as lib

    with tempfile.TemporaryDirectory() as scratch:
        part = os.path.join(scratch, "part")
        if kind == "certify":
            lib.certify(file, part, threads, set, False, share)
        else:
            lib.study_part(file, part, share, threads, set)
        files = {}
        for name in sorted(os.listdir(part)):
            path = os.path.join(part, name)
            if os.path.isfile(path):
                with open(path, "rb") as f:
                    files[name] = f.read()
        return files


def _on_cluster(
    client: "Any",
    kind: str,
    file: Union[str, "os.PathLike[str]"],
    set: Overrides,
    shards: Optional[int],
    threads: Optional[int],
    into: str,
) -> List[str]:
    """Runs ``shards`` shares (default: one a worker) of ``file`` on ``client``'s workers and
    writes each one's files into a part folder under ``into``; the part folders, in order."""
    n = shards if shards is not None else max(1, len(client.scheduler_info()["workers"]))
    if n < 1:
        raise ScenarioError(
            f"shards = {n}: must be at least 1",
            problems=[Problem("shards", str(n), "must be at least 1")],
        )
    path = os.path.abspath(os.fspath(file))
    futures = client.map(
        _part_files,
        [kind] * n,
        [path] * n,
        [set] * n,
        [(k, n) for k in range(1, n + 1)],
        [threads] * n,
        pure=False,
    )
    parts = []
    for (k, files) in zip(range(1, n + 1), client.gather(futures)):
        part = os.path.join(into, f"part-{k}-of-{n}")
        os.makedirs(part, exist_ok=True)
        for name, data in files.items():
            with open(os.path.join(part, name), "wb") as f:
                f.write(data)
        parts.append(part)
    return parts


def _search(
    mode: str,
    file: Union[str, "os.PathLike[str]"],
    budget: Optional[int],
    threads: Optional[int],
    set: Overrides,
    out: Optional[Union[str, "os.PathLike[str]"]],
    plots: bool,
    seed: Optional[int],
) -> Tuple["Any", Dict[str, Any]]:
    import json

    if out is None:
        import io

        table, summary = _ppctl.search_tables(mode, os.fspath(file), budget, threads, set, seed)
        return _read_csv(io.StringIO(table)), json.loads(summary)
    folder = os.fspath(out)
    summary = _ppctl.search(mode, os.fspath(file), folder, budget, threads, set, plots, seed)
    return _read_csv(os.path.join(folder, "evaluations.csv")), json.loads(summary)


def tune(
    file: Union[str, "os.PathLike[str]"],
    budget: Optional[int] = None,
    threads: Optional[int] = None,
    set: Overrides = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    plots: bool = False,
    seed: Optional[int] = None,
) -> Tuple["Any", Dict[str, Any]]:
    """Tunes a scenario's keys, as ``ppctl tune`` does (``docs/tuning.md``): CMA-ES over the
    tune file's ``[tune.parameters]``, minimising its objective under its constraints (given a
    scenario instead of a tune file, over its controller's main gains, the funnel kept, the IAE
    with the peak |u| weighed in, from the scenario's own values), on
    ``threads`` worker threads (None: every core) with the GIL released. ``budget`` replaces
    the file's, ``seed`` its seed; ``set`` overrides the scenario's keys. Returns ``(evaluations, summary)``:
    ``evaluations.csv`` as a pandas DataFrame (a row a candidate, in the optimiser's order:
    its values, objective, feasible, each constraint's margin, outcome) and ``summary.json`` as
    a dict (``feasible_found``, ``best``, ``values``, ``objective``, ``constraints``, …).

    Finding nothing feasible is a result (``summary["feasible_found"]`` is False), not an
    exception. With ``out`` the files of ``ppctl tune`` go there (``best.toml``, ``best/``,
    ``plots`` for the figures); without it nothing is written. Raises :class:`ScenarioError`
    for bad input, :class:`SimulationError` if not one candidate could run.
    """
    return _search("tune", file, budget, threads, set, out, plots, seed)


def falsify(
    file: Union[str, "os.PathLike[str]"],
    budget: Optional[int] = None,
    threads: Optional[int] = None,
    set: Overrides = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    plots: bool = False,
    seed: Optional[int] = None,
) -> Tuple["Any", Dict[str, Any]]:
    """Searches a box of uncertain keys for a case that makes the controller leave its funnel,
    as ``ppctl falsify`` does (``docs/tuning.md``). Arguments and the returned
    ``(evaluations, summary)`` as for :func:`tune`; the objective is the smallest distance to a
    bound (``min_funnel_distance``), so ``summary["outcome"]`` other than ``"kept"`` is a
    violation found, and ``summary["values"]`` the case. With ``out``, ``worst.toml`` runs it
    with ``ppctl run``.
    """
    return _search("falsify", file, budget, threads, set, out, plots, seed)


def reproduce(out: Union[str, "os.PathLike[str]"] = "figures") -> str:
    """Reproduces the paper's Section 4 into ``out``, as ``ppctl reproduce`` does: each case's
    ``trajectory.csv``, ``metrics.json`` and ``overview.png``, Figures 1–2 and 4–9,
    ``summary.md``. Returns the text of ``summary.md``.

    Raises :class:`SimulationError` (after writing the files) if a case stopped early or a
    claim of the paper does not hold.
    """
    folder = os.fspath(out)
    _ppctl.reproduce(folder)
    with open(os.path.join(folder, "summary.md"), encoding="utf-8") as f:
        return f.read()
