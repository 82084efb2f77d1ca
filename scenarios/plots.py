"""Plots of a run, like the thesis's Fig. 20-23: torques, joint angles, CoP and CoM
against time, the push interval shaded."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SAGITTAL = ("ankle_pitch", "knee", "hip_pitch")


def _shade(ax, t, push):
    active = push > 0.5
    if not active.any():
        return
    edges = np.flatnonzero(np.diff(np.r_[0, active.astype(int), 0]))
    for start, stop in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[start], t[stop - 1], color="tab:red", alpha=0.15, label="push" if start == edges[0] else None)


def _sagittal_joints(joint_names):
    """Left-leg ankle, knee and hip pitch (by name for HURON, by order for other robots)."""
    left = [i for i, n in enumerate(joint_names) if n.startswith(("l_", "leg_left"))]
    picked = []
    for key in SAGITTAL:
        match = [i for i in left if joint_names[i].endswith(key)]
        picked.append(match[0] if match else None)
    if None in picked and len(left) >= 5:  # Talos: leg_left_{5,4,3}_joint are ankle, knee, hip pitch
        picked = [left[4], left[3], left[2]]
    return [(i, key.replace("_", " ")) for i, key in zip(picked, SAGITTAL) if i is not None]


def write_plots(log: dict, joint_names, out_dir: str, title: str) -> list[str]:
    os.makedirs(out_dir, exist_ok=True)
    t = log["t"]
    joints = _sagittal_joints(joint_names)
    ankle = float(log["ankle_x"])
    figures = {
        "torques.png": ("joint torque [N m]", [(log["tau"][:, i], name) for i, name in joints]),
        "joint_angles.png": ("joint angle [rad]", [(log["q"][:, i], name) for i, name in joints]),
        "cop.png": ("CoP x from the ankle [m]", [(log["cop"][:, 0] - ankle, "CoP (F/T sensors)"),
                                                 (log["cop_contacts"][:, 0] - ankle, "CoP (contact points)")]),
        "com.png": ("CoM x from the ankle [m]", [(log["com"][:, 0] - ankle, "CoM")]),
    }
    paths = []
    for filename, (label, series) in figures.items():
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for values, name in series:
            ax.plot(t, values, label=name, lw=1.2)
        _shade(ax, t, log["push"])
        ax.set_xlabel("time [s]")
        ax.set_ylabel(label)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = os.path.join(out_dir, filename)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
