"""Push-survival sweeps (issue 11, items 2–3): controllers × robots × push directions × heights ×
durations × forces × faults, every trial an independent simulation, the results in a table that a
rerun resumes.

A trial is one push (from 1 s, at ``height`` above the hip) on one controller and robot, run 2 s
past the push. Its row holds the trial's fields, whether it fell and how it survived (feet flat,
rocked, a step), the peaks, the chattering index, and ``status`` ("ok", or "failed" with the error
after one retry).
The table (Parquet) is sorted by the trial's key, so it is the same whatever the number of
workers: the trials are deterministic (no noise) and share nothing; only ``wall_s`` differs.

Executors: in-process (``workers=0``), an embedded ``dask.distributed.LocalCluster`` (one worker
process per core), or an existing scheduler (``scheduler="tcp://HOST:8786"``).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import asdict, dataclass
from typing import Callable, Iterable

from wbc.errors import ParameterError
from wbc.sim import Faults, Push

from .controllers import StandingGains
from .maxpush import outcome_of
from .scenario import Scenario, run

#: The controllers a sweep knows: name → the Scenario options that make it (``approach*`` the thesis's
#: Table 3; ``momentum-capture`` is a Scenario's default, :attr:`Scenario.standing_gains`).
CONTROLLERS = {
    "approach2": {"approach": 2, "solver": "hqp", "gains": StandingGains()},
    "approach1": {"approach": 1, "solver": "hqp", "gains": StandingGains()},
    "approach2-nullspace": {"approach": 2, "solver": "nullspace", "gains": StandingGains()},
    "abdallah-goswami": {"approach": 1, "gains": StandingGains.abdallah_goswami()},
    "capture": {"approach": 2, "gains": StandingGains.capture()},
    "momentum-capture": {"gains": StandingGains.momentum_capture()},
    "quiet": {"approach": 2, "gains": StandingGains.quiet()},
    "lqr": {"controller": "lqr"},
    "stephens": {"controller": "stephens"},
    "stepping": {"controller": "stepping"},
}

#: The faults a sweep knows, by name (the Reliability issue's, :class:`wbc.sim.Faults`).
FAULTS = {
    "none": Faults(),
    "mass+10%": Faults(mass_scale=1.1),
    "mass-10%": Faults(mass_scale=0.9),
    "delay2": Faults(sensor_delay=2),
    "friction0.5": Faults(joint_friction=0.5),
}

SETTLE = 2.0  # s of simulation after the push
SETTLE_STEPPING = 4.0  # s after the push for the stepping controller: 2 s after a touchdown ~0.35 s later, and more
KEY = ("controller", "robot", "fault", "direction_deg", "height_m", "duration_s", "force_n")


@dataclass(frozen=True)
class Trial:
    controller: str
    robot: str
    fault: str
    direction_deg: float
    height_m: float
    duration_s: float
    force_n: float

    @property
    def key(self) -> tuple:
        return tuple(getattr(self, name) for name in KEY)

    def scenario(self) -> Scenario:
        if self.controller not in CONTROLLERS:
            raise ParameterError(f"unknown controller {self.controller!r}; a sweep knows {sorted(CONTROLLERS)}")
        if self.fault not in FAULTS:
            raise ParameterError(f"unknown fault {self.fault!r}; a sweep knows {sorted(FAULTS)}")
        angle = math.radians(self.direction_deg)
        push = Push((self.force_n * math.cos(angle), self.force_n * math.sin(angle), 0.0), 1.0, self.duration_s,
                    height=self.height_m)
        settle = SETTLE_STEPPING if CONTROLLERS[self.controller].get("controller") == "stepping" else SETTLE
        return Scenario("sweep", robot=self.robot, pushes=(push,), duration=1.0 + self.duration_s + settle,
                        faults=FAULTS[self.fault], **CONTROLLERS[self.controller])


def grid(controllers: Iterable[str], robots: Iterable[str], directions: int | Iterable[float],
         forces: Iterable[float], heights: Iterable[float] = (0.1,), durations: Iterable[float] = (0.1,),
         faults: Iterable[str] = ("none",)) -> list[Trial]:
    """Every combination; ``directions`` a count of evenly spaced horizontal directions (16 by
    default in the CLI, 0° forward, 90° to the left) or the angles themselves [deg]."""
    angles = ([360.0 * k / directions for k in range(directions)] if isinstance(directions, int)
              else [float(a) for a in directions])
    return [Trial(c, r, f, a, float(h), float(d), float(force)) for c in controllers for r in robots for f in faults
            for a in angles for h in heights for d in durations for force in forces]


def run_trial(trial: Trial, timeout_s: float | None = None) -> dict:
    """One trial's row (raises on a bad trial or a timeout: :func:`attempt` retries and records)."""
    started = time.perf_counter()

    def guard(t: float) -> None:
        if timeout_s is not None and time.perf_counter() - started > timeout_s:
            raise TimeoutError(f"trial ran over {timeout_s} s of wall time at t = {t:.2f} s")

    m = run(trial.scenario(), on_step=guard).metrics
    return {**asdict(trial), "status": "ok", "error": "", "fell": bool(m["fell"]), "outcome": outcome_of(m),
            "cop_peak_m": m["cop_peak_m"], "cop_peak_y_m": m["cop_peak_y_m"], "recovery_time_s": m["recovery_time_s"],
            "chattering_index": m["chattering_index"], "sole_tilt_m": m["sole_tilt_m"],
            "steps_taken": int(m.get("steps_taken") or 0), "attempts": 1,
            "wall_s": time.perf_counter() - started}


def attempt(trial: Trial, runner: Callable = run_trial, timeout_s: float | None = None) -> dict:
    """``runner(trial, timeout_s)``, once more if it raises; a trial that fails twice is a row with
    status "failed" and its error, never lost."""
    error = None
    for tries in (1, 2):
        try:
            row = runner(trial, timeout_s)
            row["attempts"] = tries
            return row
        except Exception as exc:  # a crash or a timeout: retried once, then recorded
            error = f"{type(exc).__name__}: {exc}"
    return {**asdict(trial), "status": "failed", "error": error, "fell": None, "outcome": "", "cop_peak_m": None,
            "cop_peak_y_m": None, "recovery_time_s": None, "chattering_index": None, "sole_tilt_m": None,
            "steps_taken": 0, "attempts": 2,
            "wall_s": 0.0}


def _load(path: str):
    import pandas as pd

    return pd.read_parquet(path) if os.path.exists(path) else None


def sweep(trials: list[Trial], table: str, workers: int | None = None, scheduler: str | None = None,
          timeout_s: float | None = 300.0, runner: Callable | None = None, progress: bool = True):
    """Run the trials not in ``table`` yet (a Parquet file, resumed), add their rows, write it back
    sorted by the key, and return it (a pandas DataFrame). ``workers=0`` runs in this process;
    otherwise on ``scheduler``, or on an embedded LocalCluster of ``workers`` processes (default:
    one per core)."""
    import pandas as pd
    from tqdm import tqdm

    previous = _load(table)
    if previous is not None:  # failed trials are tried again: a timeout under load need not be final
        previous = previous[previous["status"] == "ok"]
    done = set() if previous is None else {tuple(row) for row in previous[list(KEY)].itertuples(index=False)}
    todo = [t for t in trials if t.key not in done]
    rows = []
    bar = tqdm(total=len(todo), desc="trials", unit="trial", disable=not progress)
    try:
        if todo and workers == 0 and scheduler is None:
            for trial in todo:
                rows.append(attempt(trial, runner or run_trial, timeout_s))
                bar.update(1)
        elif todo:
            _on_dask(todo, rows, bar, workers, scheduler, runner or run_trial, timeout_s)
    finally:  # what finished is kept, whatever stopped the rest
        bar.close()
        out = _write(previous, rows, table)
    return out


def _on_dask(todo, rows, bar, workers, scheduler, runner, timeout_s) -> None:
    from contextlib import nullcontext

    from dask.distributed import Client, LocalCluster, as_completed

    local = (LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True,
                          dashboard_address=None) if scheduler is None else nullcontext())
    with local as cluster, Client(scheduler or cluster) as client:
        # attempt() retries a trial that raises; a worker that dies is resubmitted by dask (its
        # distributed.scheduler.allowed-failures), then the trial is recorded with the error
        futures = {client.submit(attempt, t, runner, timeout_s, pure=False): t for t in todo}
        for future in as_completed(futures):
            try:
                rows.append(future.result())
            except Exception as exc:
                rows.append({**attempt(futures[future], _lost(exc)), "attempts": 1})
            bar.update(1)


def _write(previous, rows, table: str):
    import pandas as pd

    frames = [frame for frame in (previous, pd.DataFrame(rows) if rows else None) if frame is not None and len(frame)]
    out = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(KEY) + ["status", "error"])
    out = out.sort_values(list(KEY)).reset_index(drop=True)
    os.makedirs(os.path.dirname(os.path.abspath(table)), exist_ok=True)
    out.to_parquet(table, index=False)
    return out


def _lost(exc: Exception) -> Callable:
    def runner(trial: Trial, timeout_s: float | None) -> dict:
        raise RuntimeError(f"lost on the cluster: {type(exc).__name__}: {exc}")

    return runner


#: Quality is read well inside what a controller survives: up to this share of its robust maximum.
QUALITY_SHARE = 0.6


def maxima(table):
    """Per controller, robot, fault, direction, height and duration: the robust maximum over the
    table's forces (the largest force below which every force of the grid survived; None if the
    smallest fell), the first fall (None: none in the grid, the maximum then only a lower bound),
    the first failed trial (unknown: it stops the count; None: none), and ``chattering_max``, the
    largest chattering index of the pushes up to ``QUALITY_SHARE`` of the robust maximum (None:
    no such push, or a table from before the column)."""
    import pandas as pd

    group = [name for name in KEY if name != "force_n"]
    rows = []
    for key, trials in table.sort_values("force_n").groupby(group, sort=True):
        maximum, first_fall, first_failed = None, None, None
        for force, fell, status in zip(trials["force_n"], trials["fell"], trials["status"]):
            if status != "ok":  # unknown: the count stops, and says why
                first_failed = force
                break
            if fell:
                first_fall = force
                break
            maximum = force
        quality = None
        if maximum is not None and "chattering_index" in trials:
            inside = trials[trials["force_n"] <= QUALITY_SHARE * maximum]["chattering_index"].dropna()
            quality = float(inside.max()) if len(inside) else None
        rows.append({**dict(zip(group, key)), "robust_maximum_n": maximum, "first_fall_n": first_fall,
                     "first_failed_n": first_failed, "chattering_max": quality})
    return pd.DataFrame(rows).astype(object).where(lambda frame: frame.notna(), None)
