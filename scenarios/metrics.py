"""Metrics of a push-recovery run. Definitions (world frame; each along x, the thesis's, and
along y, with the suffix ``_y``):

* ``cop_peak_m`` / ``com_peak_m``: largest |CoP_x − ankle_x| / |CoM_x − ankle_x|,
  ankle_x being the mean ankle-axis x at start (the thesis measures both from
  the ankle; its forward CoP limit is 0.18 m). CoP from the ankle F/T sensors, over
  the samples where the feet carry at least a quarter of the run's median normal
  force (``cop_unloaded_steps`` counts the others: a bouncing foot's CoP is no CoP).
* baseline: mean CoM_x and CoP_x over the 0.2 s before the first push.
* ``recovery_time_s``: from the onset of the last push to the first instant
  after which |CoM_x − baseline| ≤ 2 mm and |CoP_x − baseline| ≤ 5 mm hold
  until the end of the run; ``None`` if that never happens.
* ``steady_state_cop_error_m`` / ``steady_state_com_error_m``: mean
  |x − baseline| over the last 0.5 s.
* along y: ``cop_peak_y_m``, ``com_peak_y_m`` (from the baseline, not the ankle),
  ``recovery_time_y_s`` and the steady-state errors, by the same rules; and
  ``cop_excursion_m`` / ``com_excursion_m``: the largest horizontal distance from
  the baseline (x and y together).
* A fallen run (``fell``, with ``fall_reason`` and ``fell_at_s``) has ``None`` for
  all of these: what a fallen robot's sensors read is no result (μ = 0.1 read a
  CoP peak of 4.87 m). A run with no sample at all has ``None`` everywhere.
* ``peak_torque_nm``: max |τ| per joint.
* ``chattering_index``: rms of the torques' second difference over rms of the
  torques (all joints, whole run): about 0 for smooth torques, about 1 or more
  when they switch sign from step to step.
* ``cop_at_edge_s``: time the CoP from pybullet's contact points spends within
  2 mm of the soles' front or back edge (heels or toes lifting: the feet rock).
* ``sole_tilt_m``: the largest height difference between the corners of a sole the simulator
  has on the ground (the corners placed by the measured configuration, as the controller sees
  it): a sole rolling onto an edge or a toe (the box soles of HURON and Talos read 0 when flat).
  It sees what ``cop_at_edge_s`` does not: a far foot rolling on its side edge, or a rounded
  sole lifting its heel with the contact CoP short of the edge (Talos's former mesh soles: 35 mm
  at 80 N, the CoP 4 mm short). None without the soles' corners in the log (the planar model).
* ``qp_fallbacks`` / ``qp_relaxed_steps`` / ``qp_partial_steps``: control steps whose QP failed /
  of those, the ones solved again with some hard rows given up (the solvers' ``on_failure``
  ``"release"`` or ``"relax"``; the others held the previous solution) / control steps that kept
  only the levels above a failed one.
* ``sensor_substituted_steps``: control steps on which a failed F/T sensor's foot was given its
  last good reading (:class:`wbc.sensor_monitor.SensorMonitor`).
* ``step_time_us`` / ``step_time_p99_us``: median / 99th percentile wall time
  per control step of reading the state and sensors, of the controller (of
  which ``solve``, the QP or projection) and of the simulator's step.
* ``cop_estimate_error_m``: largest |CoP from sensors − CoP from pybullet's
  contact points| (a check of the estimator), during the run.

The metrics that hold when the feet move, per axis, are :mod:`.step_metrics`'s.

The first 100 ms (or, if earlier, until the first push) are left out of all of them:
after the reset, pybullet's contacts settle (the CoP swings by 3 cm for about 60 ms
on HURON).
"""

from __future__ import annotations

import numpy as np

from .step_metrics import compute_step_metrics

COM_BAND = 0.002
COP_BAND = 0.005


def _baseline(t: np.ndarray, x: np.ndarray, start: float) -> float:
    window = (t >= start - 0.2) & (t < start)
    return float(np.mean(x[window])) if window.any() else float(x[0])


def recovery_time(t, com_x, cop_x, com0, cop0, onset) -> float | None:
    inside = (np.abs(com_x - com0) <= COM_BAND) & (np.abs(cop_x - cop0) <= COP_BAND)
    outside = np.flatnonzero(~inside)
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if last + 1 >= t.size:
        return None
    return float(max(0.0, t[last + 1] - onset))


def chattering_index(tau: np.ndarray) -> float:
    if tau.shape[0] < 3:
        return 0.0
    second = tau[2:] - 2 * tau[1:-1] + tau[:-2]
    scale = np.sqrt(np.mean(tau**2))
    return float(np.sqrt(np.mean(second**2)) / scale) if scale > 0 else 0.0


STEP_PARTS = ("read_sensors", "controller", "solve", "sim_step")


def _step_times(times: np.ndarray, q: float = 50.0) -> dict:
    """Wall time per control step [µs] of each part of the loop, at percentile q (50: the median)."""
    if not times.size:
        return {}
    values = np.percentile(times.reshape(-1, 4), q, axis=0)
    return {name: round(float(value), 1) for name, value in zip(STEP_PARTS, values)}


def _edge_time(log: dict) -> float:
    """Seconds with the contact-point CoP within ``EDGE_BAND`` of the soles' x extent (``log["sole_x"]``)."""
    t, x = log["t"], log["cop_contacts"][:, 0]
    if t.size < 2:
        return 0.0
    back, front = log["sole_x"]
    near = np.isfinite(x) & ((x >= front - EDGE_BAND) | (x <= back + EDGE_BAND))
    return float(np.sum(near) * (t[1] - t[0]))


EDGE_BAND = 0.002
SETTLE = 0.1  # s: the first samples, before the contacts have settled, are left out


LOADED = 0.25  # the fraction of the median normal force below which a sample's CoP is left out

RESULT_KEYS = ("cop_peak_m", "com_peak_m", "recovery_time_s", "steady_state_cop_error_m", "steady_state_com_error_m",
               "cop_peak_y_m", "com_peak_y_m", "recovery_time_y_s", "steady_state_cop_error_y_m",
               "steady_state_com_error_y_m", "cop_excursion_m", "com_excursion_m", "cop_unloaded_steps")


def _per_axis(log: dict, t: np.ndarray, first: float, onset: float, tail: np.ndarray) -> dict:
    """The peaks, recovery and steady-state errors along x (the thesis's, from the ankle) and y
    (from the baseline), and the horizontal excursions from the baseline."""
    out = {}
    ankle = float(log["ankle_x"])
    base = {}
    loaded = _loaded(log)
    for k, axis in enumerate("xy"):
        com, cop = log["com"][:, k], log["cop"][:, k]
        com0, cop0 = _baseline(t, com, first), _baseline(t, cop, first)
        base[axis] = (com0, cop0)
        origin_com, origin_cop = (ankle, ankle) if axis == "x" else (com0, cop0)
        suffix = "_m" if axis == "x" else "_y_m"
        out["cop_peak" + suffix] = float(np.max(np.abs(cop[loaded] - origin_cop)))
        out["com_peak" + suffix] = float(np.max(np.abs(com - origin_com)))
        out["recovery_time_s" if axis == "x" else "recovery_time_y_s"] = recovery_time(t, com, cop, com0, cop0, onset)
        out["steady_state_cop_error" + suffix] = float(np.mean(np.abs(cop[tail] - cop0)))
        out["steady_state_com_error" + suffix] = float(np.mean(np.abs(com[tail] - com0)))
    for name, index, rows in (("cop", 1, loaded), ("com", 0, slice(None))):
        xy = log[name][rows, :2] - [base["x"][index], base["y"][index]]
        out[f"{name}_excursion_m"] = float(np.max(np.linalg.norm(xy, axis=1)))
    out["cop_unloaded_steps"] = int(np.sum(~loaded))
    return out


def sole_tilt(log: dict) -> float | None:
    """``sole_tilt_m`` of the module docstring (``log["sole_corners"]``: samples x feet x 4 x 3)."""
    corners = log.get("sole_corners")
    if corners is None or not corners.size:
        return None
    heights = corners[..., 2]
    spread = heights.max(axis=2) - heights.min(axis=2)
    on_ground = log["foot_on_ground"] > 0.5
    return float(spread[on_ground].max()) if on_ground.any() else 0.0


def _loaded(log: dict) -> np.ndarray:
    """The samples whose CoP means something: the feet carry at least ``LOADED`` of the run's
    median normal force (a CoP from 36 N on a 48 kg robot, a foot bouncing, read 0.25 m ahead
    of the ankle on Talos legs). All of them where the log has no per-foot forces."""
    if "foot_fz" not in log or not log["foot_fz"].size:
        return np.ones(log["t"].size, bool)
    total = log["foot_fz"].sum(axis=1)
    loaded = total >= LOADED * np.median(total)
    return loaded if loaded.any() else np.ones(total.size, bool)


def compute_metrics(log: dict, pushes, joint_names, fell: bool, reason: str | None, wall: float,
                    steps: list[dict] | None = None) -> dict:
    """The metrics of the module docstring, and those of :mod:`.step_metrics` (per axis, feet that move)
    where the log has the support polygons' corners."""
    sim_seconds = float(log["t"][-1] + (log["t"][1] - log["t"][0]) if log["t"].size > 1 else 0.0)
    keep = log["t"] >= min([SETTLE] + [p.start for p in pushes])  # a push is never left out
    if not keep.any():  # a run shorter than the settling time: keep it all
        keep[:] = True
    log = {k: (v[keep] if isinstance(v, np.ndarray) and v.ndim and v.shape[0] == keep.size else v) for k, v in log.items()}
    t = log["t"]
    if not t.size:  # nothing was measured (the controller failed at its first step)
        return {"fell": bool(fell), "fall_reason": reason, "fell_at_s": 0.0 if fell else None,
                **{key: None for key in RESULT_KEYS}, "sim_seconds": 0.0, "wall_seconds": float(wall),
                "real_time_factor": None, "steps_taken": len(steps or []), "steps": []}
    first = min((p.start for p in pushes), default=0.5)
    onset = max((p.start for p in pushes), default=0.0)
    tail = t >= t[-1] - 0.5
    finite = np.isfinite(log["cop_contacts"][:, 0])
    cop_x = log["cop"][:, 0]
    out = {"fell": bool(fell), "fall_reason": reason, "fell_at_s": float(t[-1]) if fell else None}
    if fell:  # what a fallen robot's sensors read is no result
        out.update({key: None for key in RESULT_KEYS})
    else:
        out.update(_per_axis(log, t, first, onset, tail))
    out.update({
        "peak_torque_nm": {name: float(np.max(np.abs(log["tau"][:, i]))) for i, name in enumerate(joint_names)},
        "chattering_index": chattering_index(log["tau"]),
        "cop_at_edge_s": _edge_time(log),
        "sole_tilt_m": sole_tilt(log),
        "cop_estimate_error_m": float(np.max(np.abs(cop_x[finite] - log["cop_contacts"][finite, 0]))) if finite.any() else None,
        "max_constraint_violation": float(np.max(log["violation"])) if log["violation"].size else 0.0,
        "qp_fallbacks": int(np.sum(log["qp_ok"] == 0.0)),
        "qp_relaxed_steps": int(np.sum(log["qp_relaxed"])),
        "qp_partial_steps": int(np.sum(log["qp_partial"])),
        "sensor_substituted_steps": int(np.sum(log["sensor_substituted"] > 0)) if "sensor_substituted" in log else 0,
        "sim_seconds": sim_seconds,
        "wall_seconds": float(wall),
        "real_time_factor": float(sim_seconds / wall) if wall > 0 else None,
        "step_time_us": _step_times(log["time_us"]),
        "step_time_p99_us": _step_times(log["time_us"], 99.0),
    })
    if "sole_corners" in log and log["sole_corners"].size:
        out.update(compute_step_metrics(log, steps or [], first, onset, fell))
    return out
