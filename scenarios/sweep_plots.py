"""The sweep's pictures (issue 11, item 4): a polar plot of the robust maximum impulse per push
direction, one curve per controller, beside the linear inverted pendulum's ankle-strategy bound
in that direction (its one-step bound too where the stepping controller ran); a survival map (direction × force) per controller; the maxima table with the
bounds of :mod:`.bounds` beside (:func:`with_bounds`)."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from wbc.errors import ParameterError  # noqa: E402

from .bounds import ankle_bound_ns, push_bound_ns, step_bound_ns, step_push_bound_ns  # noqa: E402
from .sweep import CONTROLLERS  # noqa: E402

OUTCOME_COLOURS = {"feet flat": 0, "feet rocked": 1, "stepped": 2, "fell": 3}


def with_bounds(maxima):
    """The maxima table with the impulses: the robust maximum's, the ankle bound's and their ratio
    (``of_bound``), the bound for the push as applied (:func:`push_bound_ns`) and that ratio
    (``of_push_bound``); for the stepping controller's rows the one-step bounds too
    (``step_bound_ns``, ``step_push_bound_ns``, their ratios ``of_step_bound``, ``of_step_push_bound``;
    empty for the other rows, and the second for a push longer than the step)."""
    out = maxima.copy()
    out["robust_impulse_ns"] = [None if m is None else m * d for m, d in zip(out["robust_maximum_n"], out["duration_s"])]
    out["ankle_bound_ns"] = [ankle_bound_ns(r, a) for r, a in zip(out["robot"], out["direction_deg"])]
    out["of_bound"] = [None if i is None else i / b for i, b in zip(out["robust_impulse_ns"], out["ankle_bound_ns"])]
    out["push_bound_ns"] = [push_bound_ns(r, a, h, d) for r, a, h, d in
                            zip(out["robot"], out["direction_deg"], out["height_m"], out["duration_s"])]
    out["of_push_bound"] = [None if i is None else i / b for i, b in zip(out["robust_impulse_ns"], out["push_bound_ns"])]
    bounds = [_step_bounds(*row) for row in zip(out["controller"], out["robot"], out["direction_deg"],
                                                  out["height_m"], out["duration_s"])]
    out["step_bound_ns"] = [b[0] for b in bounds]
    out["step_push_bound_ns"] = [b[1] for b in bounds]
    for bound, ratio in (("step_bound_ns", "of_step_bound"), ("step_push_bound_ns", "of_step_push_bound")):
        out[ratio] = [None if i is None or b is None else i / b for i, b in zip(out["robust_impulse_ns"], out[bound])]
    return out


def _step_bounds(controller: str, robot: str, direction: float, height: float, duration: float) -> tuple:
    """The one-step bounds of a stepping controller's row (None, None for the other controllers; the
    second None for a push longer than the step)."""
    if CONTROLLERS.get(controller, {}).get("controller") != "stepping":
        return None, None
    bound = step_bound_ns(robot, direction)
    try:
        return bound, step_push_bound_ns(robot, direction, height, duration)
    except ParameterError:  # the push outlasts the step
        return bound, None


def polar_plot(maxima, path: str) -> str:
    """Robust maximum impulse per direction, a curve per (controller, robot, fault, height,
    duration), with each robot's ankle bound dashed and, where the stepping controller ran, its
    one-step bound dotted."""
    fig = plt.figure(figsize=(6.5, 6.5))
    ax = fig.add_subplot(projection="polar")
    group = ["controller", "robot", "fault", "height_m", "duration_s"]
    for key, rows in maxima.groupby(group, sort=True):
        rows = rows.sort_values("direction_deg")
        angles = np.radians(list(rows["direction_deg"]) + [rows["direction_deg"].iloc[0]])
        values = [0.0 if v is None else v for v in rows["robust_impulse_ns"]]
        ax.plot(angles, values + values[:1], marker="o", lw=1.4, label=f"{key[0]} ({key[1]}, {key[2]})")
    for robot, rows in maxima.groupby("robot", sort=True):
        rows = rows.drop_duplicates("direction_deg").sort_values("direction_deg")
        angles = np.radians(list(rows["direction_deg"]) + [rows["direction_deg"].iloc[0]])
        bound = list(rows["ankle_bound_ns"])
        ax.plot(angles, bound + bound[:1], "k--", lw=1.0, label=f"LIPM ankle bound, impulse on the CoM ({robot})")
        stepping = maxima[(maxima["robot"] == robot) & maxima["step_bound_ns"].notna()]
        if len(stepping):
            stepping = stepping.drop_duplicates("direction_deg").sort_values("direction_deg")
            angles = np.radians(list(stepping["direction_deg"]) + [stepping["direction_deg"].iloc[0]])
            bound = list(stepping["step_bound_ns"])
            ax.plot(angles, bound + bound[:1], "k:", lw=1.2, label=f"LIPM one-step bound, impulse on the CoM ({robot})")
    ax.set_theta_zero_location("N")  # forward up
    ax.set_title("robust maximum impulse [N s] per push direction (0° forward, 90° left)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(-0.1, -0.06))
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def survival_maps(table, folder: str) -> list[str]:
    """One map per (controller, robot, fault): push direction × force, coloured by outcome."""
    from matplotlib.colors import ListedColormap

    colours = ListedColormap(["tab:green", "gold", "tab:blue", "tab:red"])
    paths = []
    for (controller, robot, fault), rows in table[table["status"] == "ok"].groupby(["controller", "robot", "fault"]):
        directions = sorted(rows["direction_deg"].unique())
        forces = sorted(rows["force_n"].unique())
        grid = np.full((len(forces), len(directions)), np.nan)
        for d, f, outcome in zip(rows["direction_deg"], rows["force_n"], rows["outcome"]):
            grid[forces.index(f), directions.index(d)] = OUTCOME_COLOURS[outcome]
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.imshow(grid, origin="lower", aspect="auto", cmap=colours, vmin=-0.5, vmax=3.5,
                  extent=(-0.5, len(directions) - 0.5, -0.5, len(forces) - 0.5))
        ax.set_xticks(range(len(directions)), [f"{d:g}" for d in directions], fontsize=7)
        ax.set_yticks(range(len(forces)), [f"{f:g}" for f in forces], fontsize=7)
        ax.set_xlabel("push direction [deg] (0 forward, 90 left)")
        ax.set_ylabel("push force [N]")
        ax.set_title(f"{controller} on {robot}, fault {fault}: green flat, yellow rocked, blue stepped, red fell",
                     fontsize=8)
        fig.tight_layout()
        path = os.path.join(folder, f"survival-{controller}-{robot}-{fault}.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


#: The thesis's Fig. 41, forward on HURON: 117 N for its approach 2, and 52 %, 113 % and 134 %
#: above Abdallah–Goswami, the LQR and Stephens (Sec. 5.3.2) [N].
THESIS_FIG41 = {"approach2": 117.0, "abdallah-goswami": 117.0 / 1.52, "lqr": 117.0 / 2.13, "stephens": 117.0 / 2.34}


def fig41(maxima, path: str) -> str | None:
    """The thesis's Fig. 41 from a sweep: the forward robust maximum per controller (HURON, no
    fault, the first height and duration swept) beside the thesis's; None if the sweep has no
    forward HURON trials."""
    rows = maxima[(maxima["direction_deg"] == 0.0) & (maxima["robot"] == "huron") & (maxima["fault"] == "none")]
    if rows.empty:
        return None
    rows = rows[(rows["height_m"] == rows["height_m"].min()) & (rows["duration_s"] == rows["duration_s"].min())]
    names = list(rows["controller"])
    here = [0.0 if m is None else m for m in rows["robust_maximum_n"]]
    thesis = [THESIS_FIG41.get(name, np.nan) for name in names]
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(7, 3.8))
    ax.bar(x - 0.2, here, 0.4, label="here: robust maximum (sweep)")
    ax.bar(x + 0.2, thesis, 0.4, label="thesis, Fig. 41")
    ax.set_xticks(x, names, fontsize=8)
    ax.set_ylabel("largest forward push survived [N]")
    ax.set_title("HURON, 0.1 s push at 0.1 m above the hip, forward", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
