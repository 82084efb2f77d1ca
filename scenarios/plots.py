"""Plots of a run, like the thesis's Fig. 20-23: torques, joint angles, CoP and CoM
against time, the push interval shaded; for a stepping run (a log with ``phase``) also
``stepping.png``: the soles and the swing reference (x, z), the CoM, the capture point, the CoP its
reference asks for and the CMP of the QP's contact forces (x, y; the capture point diverges from the
CMP), and each foot's normal force, the swing and landing phases shaded."""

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


PHASE_SHADES = {1.0: ("tab:blue", "single support"), 2.0: ("tab:green", "touchdown to standing")}


def _shade_phases(ax, t, phase):
    for value, (colour, label) in PHASE_SHADES.items():
        on = phase == value
        edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2]):
            ax.axvspan(t[start], t[stop - 1], color=colour, alpha=0.12, label=label if start == edges[0] else None)


def _stepping_figure(log: dict, out_dir: str, title: str) -> str:
    t, phase = log["t"], log["phase"]
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for k, side in enumerate(log["feet"]):
        axes[0].plot(t, log["soles"][:, k, 0], lw=1.2, label=f"{side} sole x")
        axes[0].plot(t, log["soles"][:, k, 2], lw=1.2, label=f"{side} sole z")
        axes[2].plot(t, log["foot_fz"][:, k], lw=1.0, label=f"{side} foot")
    axes[0].plot(t, log["swing_ref_x"], "k--", lw=1.0, label="swing reference x")
    axes[0].plot(t, log["swing_ref_z"], "k:", lw=1.0, label="swing reference z")
    axes[0].set_ylabel("sole frame [m]")
    for k, axis in enumerate("xy"):
        axes[1].plot(t, log["com"][:, k], lw=1.2, label=f"CoM {axis}")
        axes[1].plot(t, log[f"capture_{axis}"], "--", lw=1.0, label=f"capture point {axis}")
        axes[1].plot(t, log[f"cop_target_{axis}"], ":", lw=1.2, label=f"CoP asked for {axis}")
        axes[1].plot(t, log[f"qp_cmp_{axis}"], "-.", lw=0.8, label=f"QP's CMP {axis}")
    axes[1].set_ylabel("[m]")
    shown = np.concatenate([log["com"][:, :2].ravel(), log["capture_x"], log["capture_y"]])
    shown = shown[np.isfinite(shown)]
    axes[1].set_ylim(shown.min() - 0.1, shown.max() + 0.1)  # the CMP swings far off when the ground force leans
    weight = float(np.median(log["foot_fz"].sum(axis=1)))
    axes[2].set_ylim(-0.2 * weight, 2.5 * weight)  # the touchdown impacts, 10x the weight for 1 ms, clipped
    axes[2].set_ylabel("normal force [N]")
    axes[2].set_xlabel("time [s]")
    axes[0].set_title(title, fontsize=9)
    for ax in axes:
        _shade_phases(ax, t, phase)
        _shade(ax, t, log["push"])
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = os.path.join(out_dir, "stepping.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_plots(log: dict, joint_names, out_dir: str, title: str) -> list[str]:
    os.makedirs(out_dir, exist_ok=True)
    t = log["t"]
    joints = _sagittal_joints(joint_names)
    ankle = float(log["ankle_x"])
    com0 = log["com"][0]
    figures = {
        "torques.png": [("joint torque [N m]", [(log["tau"][:, i], name) for i, name in joints])],
        "joint_angles.png": [("joint angle [rad]", [(log["q"][:, i], name) for i, name in joints])],
        "cop.png": [("CoP x from the ankle [m]", [(log["cop"][:, 0] - ankle, "CoP (F/T sensors)"),
                                                  (log["cop_contacts"][:, 0] - ankle, "CoP (contact points)")]),
                    ("CoP y from the start [m]", [(log["cop"][:, 1] - log["cop"][0, 1], "CoP (F/T sensors)"),
                                                  (log["cop_contacts"][:, 1] - log["cop"][0, 1], "CoP (contact points)")])],
        "com.png": [("CoM x from the ankle [m]", [(log["com"][:, 0] - ankle, "CoM")]),
                    ("CoM y from the start [m]", [(log["com"][:, 1] - com0[1], "CoM")])],
    }
    paths = []
    for filename, panels in figures.items():
        fig, axes = plt.subplots(len(panels), 1, figsize=(7, 3.5 * len(panels)), sharex=True, squeeze=False)
        for ax, (label, series) in zip(axes[:, 0], panels):
            for values, name in series:
                ax.plot(t, values, label=name, lw=1.2)
            _shade(ax, t, log["push"])
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        axes[-1, 0].set_xlabel("time [s]")
        axes[0, 0].set_title(title, fontsize=9)
        fig.tight_layout()
        path = os.path.join(out_dir, filename)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    if "phase" in log:
        paths.append(_stepping_figure(log, out_dir, title))
    return paths
