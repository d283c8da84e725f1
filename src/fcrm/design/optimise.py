"""The design loop: a grid first look per discrete combination, scipy SLSQP refinement for
one objective, pymoo's NSGA-II for two, every returned design verified by the full analyses."""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.design.evaluate import FEASIBLE, margins, report, requirement_values
from fcrm.design.spec import REQUIREMENTS, DesignError, DesignSpec

OPT_TOL = 1e-12   # SLSQP's ftol on the scaled objective: optimum to ~1e-7 relative
EXCHANGE_ROUNDS = 4  # ripple margin: solves per combination with refined points added
NEAR = 0.1        # ripple margins within 10 % of the limit are refined after a solve
SEED_LEVELS = 3   # NSGA-II's first generation: a grid of 3 points a continuous variable
SEED_MAX = 81     # (up to 4 variables) besides its Latin hypercube


# the setup the Examples of DesignResult's methods share: a result of one design built by hand
_doc = docfill(design_result="""\
--------
>>> from fcrm.design import DesignResult
>>> d = {"variables": {"beam.thickness": 0.003}, "requirements": {
...      "min_frequency_hz": {"active": True}}, "objectives": {
...      "mass_kg": 0.0164, "cycle_time_s": 0.42}}""")


@_doc
@dataclass
class DesignResult:
    """Designs found by `optimise_design` (sorted by the first objective) and the best one.

    Parameters
    ----------
    designs : list of dict
        Each design: its ``variables`` (config key: value, SI units), ``requirements`` (each
        one's value, limit and whether it binds: ``active``) and ``objectives``
        (``mass_kg`` [kg], ``cycle_time_s`` [s]).
    best : dict
        The best design (the first of `designs`).
    evaluations : int
        Number of designs evaluated.
    method : str
        The search used.
    elapsed_s : float, default 0.0
        Wall time of the search [s].
    spec : DesignSpec, optional
        The spec searched.

    Examples
    --------
    >>> from fcrm.design import optimise_design, parse_design_spec
    >>> spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01]},
    ...                           "requirements": {"min_frequency_hz": 8.0}})
    >>> res = optimise_design(spec)
    >>> print(f"{1e3 * res.best['variables']['beam.thickness']:.5f} mm")
    2.25792 mm
    """

    designs: list[dict]
    best: dict
    evaluations: int
    method: str
    elapsed_s: float = 0.0
    spec: Any = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """The JSON form: designs, best, evaluations, method.

        Returns
        -------
        dict
            The keys designs, best, evaluations, method and elapsed_s [s].

        Examples
        %(design_result)s
        >>> res = DesignResult(designs=[d], best=d, evaluations=12, method="grid")
        >>> sorted(res.to_dict())
        ['best', 'designs', 'elapsed_s', 'evaluations', 'method']
        """
        return {"designs": self.designs, "best": self.best, "evaluations": self.evaluations,
                "method": self.method, "elapsed_s": self.elapsed_s}

    def to_xarray(self) -> Any:
        """The designs' objectives as an xarray Dataset over the design index.

        Returns
        -------
        xarray.Dataset
            Variables mass [kg] and cycle_time [s] over ``design``.

        Examples
        %(design_result)s
        >>> res = DesignResult(designs=[d], best=d, evaluations=12, method="grid")
        >>> float(res.to_xarray().mass[0])
        0.0164
        """
        import xarray as xr

        n = len(self.designs)
        return xr.Dataset({
            "mass": ("design", [d["objectives"]["mass_kg"] for d in self.designs],
                     {"units": "kg"}),
            "cycle_time": ("design", [d["objectives"]["cycle_time_s"] for d in self.designs],
                           {"units": "s"})}, coords={"design": np.arange(n)})

    def plot(self, ax: Any = None) -> Any:
        """The Pareto front: mass [kg] against cycle time [s].

        Each design is labelled with the requirements that bind there.

        %(plot_ax)s

        Examples
        %(design_result)s
        >>> res = DesignResult(designs=[d], best=d, evaluations=12, method="grid")
        >>> res.plot().get_xlabel()
        'arm mass [kg]'
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.figure().add_subplot()
        m = [d["objectives"]["mass_kg"] for d in self.designs]
        t = [d["objectives"]["cycle_time_s"] for d in self.designs]
        ax.plot(m, t, "o-")
        for d, x, y in zip(self.designs, m, t, strict=True):
            act = [k for k, r in d["requirements"].items() if r["active"]]
            if act:
                ax.annotate(", ".join(act), (x, y), fontsize=7, xytext=(3, 3),
                            textcoords="offset points")
        ax.set_xlabel("arm mass [kg]")
        ax.set_ylabel("cycle time [s]")
        return ax


def evaluate_point(task: tuple) -> dict:
    """One design's requirement values and margins (an executor's task: (spec, values,
    extra ripple points[, lazy])); a geometry the config refuses (wall > half the width) is
    marked invalid. lazy: the costly requirements of a design that already misses one are
    not computed (`requirement_values`); their margins count 0 (the design is infeasible by
    the others)."""
    spec, values, extra = task[:3]
    lazy = bool(task[3]) if len(task) > 3 else False
    try:
        ev = requirement_values(spec, spec.config(values), extra=extra, lazy=lazy)
        # finite for the optimiser's differences (an unbounded margin: far from binding)
        ev["margins"] = {k: 0.0 if v is None else float(np.clip(v, -1e6, 1e6)) for k, v in
                         margins(spec, ev["values"]).items()}
    except DesignError:
        raise
    except ValueError:
        ev = {"margins": {k: -1.0 for k in spec.requirements}, "mass_kg": math.inf,
              "cycle_time_s": math.inf, "invalid": True}
    return ev


class _Problem:
    """Evaluations of one discrete combination over its scaled continuous variables; batches
    go through the executor (serial, processes or dask: fcrm.sweep.executors)."""

    def __init__(self, spec: DesignSpec, fixed: dict[str, Any], executor: Any = None,
                 lazy: bool = False):
        self.spec, self.fixed, self.executor, self.lazy = spec, fixed, executor, lazy
        self.archive: dict[tuple, np.ndarray] = {}  # every point evaluated (all rounds)
        self.cont = spec.continuous
        self.lo = np.array([v.bounds[0] for v in self.cont])
        self.hi = np.array([v.bounds[1] for v in self.cont])
        self.count = 0
        self._cache: dict[tuple, dict] = {}
        self.extra: tuple[tuple[float, float], ...] = ()  # ripple points added by exchange

    def values(self, u: np.ndarray) -> dict[str, Any]:
        return {**self.fixed, **{v.key: float(x) for v, x in
                                 zip(self.cont, self.lo + (self.hi - self.lo) * u, strict=True)}}

    @staticmethod
    def _key(u) -> tuple:
        return tuple(np.round(np.asarray(u, float), 15))

    def batch(self, us) -> list[dict]:
        """The evaluations of many points (the new ones at once through the executor)."""
        us = [np.asarray(u, float) for u in us]
        todo: dict[tuple, np.ndarray] = {}
        for u in us:
            key = self._key(u)
            if key not in self._cache:
                todo.setdefault(key, u)
        if todo:
            keys = list(todo)
            tasks = [(i, (self.spec, self.values(todo[key]), self.extra, self.lazy))
                     for i, key in enumerate(keys)]
            self.archive.update(todo)
            if self.executor is None or len(tasks) == 1:
                results = [(i, evaluate_point(t)) for i, t in tasks]
            else:
                try:
                    results = list(self.executor.imap_unordered(_indexed, tasks))
                except AttributeError as exc:  # the executor's record of a dead worker
                    if "shape" not in str(exc):
                        raise
                    raise DesignError("executor: a worker process died repeatedly on a "
                                      "design's evaluation (out of memory?)") from None
            for i, ev in results:
                self._cache[keys[i]] = ev
            self.count += len(keys)
        return [self._cache[self._key(u)] for u in us]

    def __call__(self, u) -> dict:
        return self.batch([u])[0]

    def worst(self, u) -> float:
        m = self(u)["margins"]
        return min(m.values()) if m else 0.0


def _indexed(task: tuple) -> tuple[int, dict]:
    i, t = task
    return i, evaluate_point(t)


def _objective(ev: dict, name: str) -> float:
    v = ev["mass_kg"] if name == "mass" else ev["cycle_time_s"]
    return math.inf if v is None else v


def _grid(d: int, budget: int = 200) -> np.ndarray:
    n = max(3, min(41, int(round(budget ** (1.0 / max(d, 1))))))  # per variable
    axes = [np.linspace(0.0, 1.0, n)] * d
    return np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=-1)


def _single(prob: _Problem, name: str, start: np.ndarray | None = None,
            first_look: int = 200) -> np.ndarray | None:
    """Lightest feasible point of one combination: grid, then SLSQP from the best (or from
    `start`, the previous solution, when the exchange added points)."""
    from scipy.optimize import minimize

    d = len(prob.cont)
    if d == 0:
        return np.zeros(0)
    if start is None:
        pts = _grid(d, first_look)
        evs = prob.batch(pts)
        worst = np.array([min(e["margins"].values()) if e["margins"] else 0.0 for e in evs])
        obj = np.array([_objective(e, name) for e in evs])
        feas = worst >= FEASIBLE
        start = pts[np.argmin(np.where(feas, obj, np.inf))] if feas.any() else \
            pts[np.argmax(worst)]
    scale = max(abs(_objective(prob(start), name)), 1e-300)
    names = list(prob.spec.requirements)
    cons = [{"type": "ineq", "fun": (lambda u, k=k: prob(np.clip(u, 0, 1))["margins"][k])}
            for k in names]
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        res = minimize(lambda u: _objective(prob(np.clip(u, 0, 1)), name) / scale, start,
                       method="SLSQP", bounds=[(0.0, 1.0)] * d, constraints=cons,
                       options={"ftol": OPT_TOL, "maxiter": 200})
    cand = [np.clip(res.x, 0, 1), start] if np.all(np.isfinite(res.x)) else [start]
    best = None
    for u in cand:
        if prob.worst(u) >= FEASIBLE and (best is None or _objective(prob(u), name)
                                          < _objective(prob(best), name)):
            best = u
    return best if best is not None else start


def _front(prob: _Problem, names: tuple[str, ...], pop: int, gens: int) -> list[np.ndarray]:
    """NSGA-II over one combination's continuous variables (pymoo), constraints as g <= 0,
    from a grid and a Latin hypercube; the final population (the caller takes the front of
    every point evaluated, prob.archive)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.operators.sampling.lhs import LHS
    from pymoo.optimize import minimize

    d = len(prob.cont)
    nreq = max(len(prob.spec.requirements), 1)

    class P(Problem):
        def __init__(self):
            super().__init__(n_var=d, n_obj=len(names), n_ieq_constr=nreq, xl=0.0, xu=1.0)

        def _evaluate(self, x, out, *args, **kwargs):
            evs = prob.batch(x)
            out["F"] = np.array([[min(_objective(e, n), 1e30) for n in names] for e in evs])
            out["G"] = np.array([[-max(e["margins"].get(k, 0.0), -1e30)
                                  for k in prob.spec.requirements] or [0.0] for e in evs])

    # the first generation: the corners, faces and centre of the box (3 points a variable,
    # where the lightest and fastest designs of a monotone problem lie) and a Latin hypercube
    start = np.vstack([_grid(d, SEED_LEVELS ** d), LHS().do(P(), pop, seed=1).get("X")]) \
        if SEED_LEVELS ** d <= SEED_MAX else LHS()
    res = minimize(P(), NSGA2(pop_size=pop, sampling=start), ("n_gen", gens), seed=1,
                   verbose=False)
    return [np.atleast_1d(x) for x in np.atleast_2d(res.pop.get("X"))]


def _design_dict(spec: DesignSpec, prob: _Problem, u: np.ndarray) -> dict:
    ev = prob(u)
    return {"variables": prob.values(u),
            "objectives": {"mass_kg": ev["mass_kg"], "cycle_time_s": ev["cycle_time_s"]},
            "requirements": report(spec, ev["values"]), "shaper": ev.get("shaper")}


def _dominates(a: dict, b: dict, names) -> bool:
    ka = [a["objectives"][n + ("_kg" if n == "mass" else "_s")] for n in names]
    kb = [b["objectives"][n + ("_kg" if n == "mass" else "_s")] for n in names]
    return all(x <= y for x, y in zip(ka, kb, strict=True)) and ka != kb


def optimise_design(spec: DesignSpec, verify: bool = True, pop: int = 24,
                    gens: int = 25, first_look: int = 200, executor: Any = None
                    ) -> DesignResult:
    """Find the lightest design (one objective) or the Pareto front (two) of the spec.

    Parameters
    ----------
    spec : DesignSpec
        The problem (`parse_design_spec`).
    verify : bool, default True
        Verify every returned design with the full analyses (flag ``verified``).
    pop, gens : int
        NSGA-II population and generations per discrete combination (two objectives).
    first_look : int
        Points of the grid first look per discrete combination (one objective), at least 3
        per continuous variable.
    executor : optional
        Where batches of evaluations run (a generation, the first look's grid, the
        verifications): an executor of fcrm.sweep.executors (``SerialExecutor``,
        ``ProcessExecutor``, ``DaskExecutor``: a LocalCluster or an external scheduler),
        entered here; default: in this process. The result does not depend on it.

    Returns
    -------
    DesignResult
        The designs (sorted by the first objective), best, evaluations, method.

    Raises
    ------
    DesignError
        The problem is infeasible: the requirement that cannot be met and by how much at
        the best design found.

    Examples
    --------
    >>> from fcrm.design import optimise_design, parse_design_spec
    >>> spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01],
    ...                                         "beam.material": ["steel", "cfrp_ud"]},
    ...                           "requirements": {"min_frequency_hz": 8.0}})
    >>> optimise_design(spec, verify=False).best["variables"]["beam.material"]
    'cfrp_ud'
    """
    t0 = time.perf_counter()
    if executor is None:
        return _optimise(spec, verify, pop, gens, first_look, None, t0)
    with executor as ex:
        return _optimise(spec, verify, pop, gens, first_look, ex, t0)


def _optimise(spec: DesignSpec, verify: bool, pop: int, gens: int, first_look: int,
              executor: Any, t0: float) -> DesignResult:
    names = spec.objectives
    found: list[dict] = []
    evaluations = 0
    least: tuple[float, dict] | None = None
    for combo in spec.combinations():
        prob = _Problem(spec, combo, executor)
        if len(names) == 1 or not prob.cont:
            pts: list = []
            for _ in range(EXCHANGE_ROUNDS):
                pts = [_single(prob, names[0], pts[0] if pts and pts[0] is not None
                               else None, first_look)]
                if not _exchange(spec, prob, pts):
                    break
        else:  # NSGA-II once, lazily; the front of every point it evaluated (its archive),
            # re-checked by the exchange
            prob.lazy = True
            last = _front(prob, names, pop, gens)
            pts = _nondominated(prob, list(prob.archive.values()), names) or last
            for _ in range(EXCHANGE_ROUNDS):
                if not _exchange(spec, prob, _nondominated(prob, pts, names)):
                    break
                prob.batch(pts)
        for u in pts:
            if u is None:
                continue
            d = _design_dict(spec, prob, u)
            d["_extra"] = prob.extra
            w = prob.worst(u)
            if w >= FEASIBLE:
                found.append(d)
            elif least is None or w > least[0]:
                least = (w, d)
        evaluations += prob.count
    if not found:
        _infeasible(least)
    if len(names) == 2:
        found = [d for d in found if not any(_dominates(o, d, names) for o in found)]
    key = "mass_kg" if names[0] == "mass" else "cycle_time_s"
    found.sort(key=lambda d: d["objectives"][key])
    if len(names) == 1:
        found = found[:1]
    if verify:
        tasks = [(i, (spec, d["variables"], d.get("_extra", ()))) for i, d in enumerate(found)]
        fulls = dict(executor.imap_unordered(_verify_task, tasks) if executor is not None
                     and len(tasks) > 1 else map(_verify_task, tasks))
    for i, d in enumerate(found):
        d.pop("_extra", None)
        d["verified"] = _verify(spec, d, fulls[i]) if verify else None
    method = ("grid first look + scipy SLSQP (ftol 1e-12) per discrete combination"
              if len(names) == 1 else
              f"pymoo NSGA-II (population {pop}, {gens} generations, grid and Latin "
              "hypercube start, lazy constraints) per discrete combination, non-dominated "
              "merge of every evaluated design")
    return DesignResult(found, found[0], evaluations, method,
                        time.perf_counter() - t0, spec)


def _infeasible(least: tuple[float, dict] | None) -> None:
    if least is None:
        raise DesignError("requirements: no design could be evaluated")
    _, d = least
    name, r = min(((k, r) for k, r in d["requirements"].items() if r["margin"] is not None),
                  key=lambda kv: kv[1]["margin"])
    unit = REQUIREMENTS[name][2]
    at = ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                   for k, v in d["variables"].items())
    raise DesignError(f"requirement {name} cannot be met: the best design found reaches "
                      f"{r['value']:.4g} {unit} against {r['limit']:g} {unit} (margin "
                      f"{100 * r['margin']:.3g} %) at {at}")


def _exchange(spec: DesignSpec, prob: _Problem, pts: list) -> bool:
    """The ripple margin's semi-infinite constraint by exchange: each returned point whose
    margin is within NEAR of its limit is re-evaluated with the binding point refined in the
    continuous payload and speed ranges; a refined point below the limit joins the
    evaluation points (True: the combination is solved again)."""
    if "min_ripple_margin" not in spec.requirements:
        return False
    from fcrm.design.ripple import ripple_margin_value

    k = spec.requirements["min_ripple_margin"]
    new = []
    for u in pts:
        if u is None or prob(u).get("invalid"):
            continue
        if prob(u)["margins"]["min_ripple_margin"] > NEAR:
            continue
        rm = ripple_margin_value(spec.config(prob.values(u)), spec.payloads_kg, spec.speeds_m_s,
                                 k, refine=True, extra=prob.extra)
        pt = (rm["payload_kg"], rm["speed_m_s"])
        if rm["margin"] / k - 1.0 < FEASIBLE and pt not in prob.extra and pt not in new:
            new.append(pt)
    if not new:
        return False
    prob.extra = (*prob.extra, *new)
    prob._cache.clear()
    return True


def _verify_task(task: tuple) -> tuple[int, dict]:
    """(index, the full analyses' requirement values) of one design (an executor's task)."""
    i, (spec, variables, extra) = task
    return i, requirement_values(spec, spec.config(variables), full=True, extra=extra)["values"]


def _nondominated(prob: _Problem, pts: list, names: tuple[str, ...]) -> list:
    """The feasible, non-dominated points of a population."""
    ok = [u for u in pts if prob.worst(u) >= FEASIBLE]
    obj = [[_objective(prob(u), n) for n in names] for u in ok]
    return [u for u, a in zip(ok, obj, strict=True)
            if not any(all(x <= y for x, y in zip(b, a, strict=True)) and b != a for b in obj)]


def _verify(spec: DesignSpec, d: dict, full: dict) -> bool:
    """Every requirement met again by the full analyses (relative tolerance 1e-6 on the
    margin, the residual within 5 % of its limit: the cubic model against the linear one)."""
    m = margins(spec, full)
    tol = {"max_residual_mm": 0.05, "max_sag_mm": 2e-3}
    d["verification"] = {k: {"value": full[k], "margin": m[k]} for k in m}
    if "min_ripple_margin" in m:  # the refined margin, up to the envelope's cap
        d["requirements"]["min_ripple_margin"] = report(spec, full)["min_ripple_margin"]
    return all(m[k] >= -tol.get(k, 1e-6) for k in m)
