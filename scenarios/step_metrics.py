"""Metrics that hold when the feet move, per axis (x and y, world frame):

* ``support_margin_min_m``: the smallest signed distance of the measured CoP to the support
  polygon of the moment (the soles on the ground; positive inside), after the first push, where
  the ankle sensors and the ground agree on which feet are down, no foot has landed or lifted
  in the last ``MIN_CONTACT`` (at an impact the landing foot's sensor reads its own deceleration:
  in ``step-forward-150N`` a sensor CoP 37 cm outside the one sole pybullet had on the ground,
  while the landing foot bounced) and the feet carry at least ``MIN_LOAD`` of the weight they
  carried before the push (a CoP from a few newtons is the sensors' error over a small force).
  ``com_outside_support_s``: time the CoM's ground projection spent outside that polygon.
* ``settled_x_s`` / ``settled_y_s``: from the onset of the last push to the first instant after
  which the CoM stays inside the support polygon and its speed along that axis stays below
  ``SETTLED_SPEED`` until the end of the run (the feet may have moved); ``None`` if that never
  happens (or the robot fell).
* ``com_travel_x_m`` / ``com_travel_y_m``: the CoM's displacement from its position at the
  first push to the end of the run.
* ``steps_taken``; ``steps``: per step the swing side, ``length_x_m`` / ``length_y_m`` (the
  swing sole's displacement, lift-off to touchdown), ``duration_s`` (from the step's decision,
  the lift-off ramp included, to touchdown), ``touchdown_error_x_m`` / ``touchdown_error_y_m``
  (where the sole landed minus the last planned foothold).
* ``controller_time_by_phase_us``: the controller's wall time per control step [µs], median and
  99th percentile, in each of the stepping controller's phases (``log["phase"]``: standing,
  single support from the step's decision to touchdown, double support until the standing
  controller's return), for the phases the run went through.
* ``foot_slip_m``: the largest horizontal displacement of a sole frame within one interval of
  continuous contact (intervals shorter than ``MIN_CONTACT`` left out): sliding, and
  the sole frame moving when the foot rocks on an edge.

"On the ground" is the simulator's contact (``log["foot_on_ground"]``), not the ankle sensors'
reading above 10 N (``log["foot_contact"]``, what the controller sees): a swinging foot's inertia
reads as 12–15 N there, and a swing read as contact counted 104 mm of "slip" in
``step-forward-150N``.
"""

from __future__ import annotations

import numpy as np

from wbc.balance import polygon_margin, support_polygon

SETTLED_SPEED = 0.01  # m/s
MIN_CONTACT = 0.02  # s
MIN_LOAD = 0.2  # of the weight: below it the measured CoP is left out of the support margin
PHASE_NAMES = ("standing", "single_support", "double_support")  # the stepping controller's log["phase"] 0, 1, 2


def support_margins(log: dict) -> tuple[np.ndarray, np.ndarray]:
    """Per sample, the CoP's and the CoM's signed distance [m] to the polygon of the soles on the
    ground (``log["sole_corners"]``: samples x feet x 4 x 3); NaN with no foot on the ground."""
    corners, contact = log["sole_corners"], log["foot_on_ground"] > 0.5
    cop, com = log["cop"], log["com"]
    cop_margin = np.full(len(cop), np.nan)
    com_margin = np.full(len(cop), np.nan)
    cache: dict = {}
    for i in range(len(cop)):
        if not contact[i].any():
            continue
        points = corners[i][contact[i]].reshape(-1, 3)
        key = (contact[i].tobytes(), np.round(points[:, :2], 4).tobytes())
        polygon = cache.get(key)
        if polygon is None:
            polygon = cache[key] = support_polygon(points)
        cop_margin[i] = polygon_margin(cop[i], polygon)
        com_margin[i] = polygon_margin(com[i], polygon)
    return cop_margin, com_margin


def steady_contacts(t: np.ndarray, on_ground: np.ndarray, sensed: np.ndarray) -> np.ndarray:
    """Per sample, whether the sensors' contact flags equal the ground's and no foot's ground contact
    changed in the last ``MIN_CONTACT`` seconds (samples x feet flags)."""
    ground, contact = on_ground > 0.5, sensed > 0.5
    changed = np.zeros(len(t), bool)
    changed[1:] = np.any(ground[1:] != ground[:-1], axis=1)
    last_change = np.maximum.accumulate(np.where(changed, t, -np.inf))
    return np.all(ground == contact, axis=1) & (t - last_change >= MIN_CONTACT - 1e-9)  # 20 samples at 1 kHz


def settling_times(t: np.ndarray, com_velocity: np.ndarray, com_margin: np.ndarray, onset: float) -> dict:
    """Per axis, the time from ``onset`` after which the CoM stays inside the support and slower
    than ``SETTLED_SPEED`` along that axis (None if never)."""
    out = {}
    for k, axis in enumerate("xy"):
        settled = (com_margin >= 0) & (np.abs(com_velocity[:, k]) < SETTLED_SPEED) & (t >= onset)
        unsettled = np.flatnonzero(~settled)
        if unsettled.size == 0:
            out[f"settled_{axis}_s"] = 0.0
        elif unsettled[-1] + 1 >= t.size:
            out[f"settled_{axis}_s"] = None
        else:
            out[f"settled_{axis}_s"] = float(t[unsettled[-1] + 1] - onset)
    return out


def foot_slip(t: np.ndarray, soles: np.ndarray, contact: np.ndarray) -> float:
    """The largest horizontal displacement of a sole within one interval of continuous contact."""
    dt = t[1] - t[0] if t.size > 1 else 0.0
    worst = 0.0
    for foot in range(soles.shape[1]):
        on = contact[:, foot] > 0.5
        edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
        for begin, end in zip(edges[::2], edges[1::2]):
            if (end - begin) * dt < MIN_CONTACT:
                continue
            xy = soles[begin:end, foot, :2]
            worst = max(worst, float(np.max(np.linalg.norm(xy - xy[0], axis=1))))
    return worst


def step_records(steps: list[dict]) -> list[dict]:
    """Each step's side, length, duration and touchdown error (landed steps only)."""
    out = []
    for step in steps:
        if "landed" not in step:
            continue
        length = step["landed"] - step["start"]
        error = step["landed"] - step["planned"]
        out.append({"swing": step["swing"], "t": float(step["t"]), "length_x_m": float(length[0]),
                    "length_y_m": float(length[1]), "duration_s": float(step["touchdown_t"] - step["t"]),
                    "touchdown_error_x_m": float(error[0]), "touchdown_error_y_m": float(error[1])})
    return out


def compute_step_metrics(log: dict, steps: list[dict], first: float, onset: float, fell: bool) -> dict:
    """The metrics of the module docstring from a run's log (after the settling time is cut)."""
    t = log["t"]
    cop_margin, com_margin = support_margins(log)
    load = np.sum(log["foot_fz"] * (log["foot_contact"] > 0.5), axis=1)
    weight = float(np.median(load[t < first])) if (t < first).any() else float(np.max(load, initial=0.0))
    after = ((t >= first) & np.isfinite(cop_margin) & (load >= MIN_LOAD * weight)
             & steady_contacts(t, log["foot_on_ground"], log["foot_contact"]))
    dt = t[1] - t[0] if t.size > 1 else 0.0
    start = np.argmax(t >= first) if (t >= first).any() else 0
    out = {
        "support_margin_min_m": float(np.min(cop_margin[after])) if after.any() else None,
        "com_outside_support_s": float(np.sum(com_margin[t >= first] < 0) * dt),
        "com_travel_x_m": float(log["com"][-1, 0] - log["com"][start, 0]),
        "com_travel_y_m": float(log["com"][-1, 1] - log["com"][start, 1]),
    }
    if fell:
        out.update({"settled_x_s": None, "settled_y_s": None})
    else:
        out.update(settling_times(t, log["com_velocity"], com_margin, onset))
    records = step_records(steps)
    out.update({"steps_taken": len(steps), "steps": records,
                "foot_slip_m": foot_slip(t, log["soles"], log["foot_on_ground"])})
    if "phase" in log:
        out["controller_time_by_phase_us"] = phase_times(log["phase"], log["time_us"].reshape(-1, 4)[:, 1])
    return out


def phase_masks(phase: np.ndarray) -> dict[str, np.ndarray]:
    """Per phase of :data:`PHASE_NAMES` the run went through, which control steps were in it."""
    codes = np.round(phase)
    masks = {name: codes == code for code, name in enumerate(PHASE_NAMES)}
    return {name: mask for name, mask in masks.items() if mask.any()}


def phase_times(phase: np.ndarray, controller_us: np.ndarray) -> dict:
    """Median and 99th percentile [µs] of the controller's time per control step in each phase."""
    return {name: {"median": round(float(np.median(controller_us[mask])), 1),
                   "p99": round(float(np.percentile(controller_us[mask], 99)), 1), "steps": int(mask.sum())}
            for name, mask in phase_masks(phase).items()}
