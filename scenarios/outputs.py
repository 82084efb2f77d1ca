"""Writing a run to disk: metrics.json, log.npz and the PNG plots."""

from __future__ import annotations

import json
import os

import numpy as np

from .plots import write_plots
from .scenario import RunResult


def run_folder(out: str, scenario: str, robot: str) -> str:
    """``OUT/<scenario>[-<robot>]`` (no suffix for HURON), created if missing."""
    folder = os.path.join(out, scenario if robot == "huron" else f"{scenario}-{robot}")
    os.makedirs(folder, exist_ok=True)
    return folder


def save_run(result: RunResult, out: str) -> str:
    """Write ``OUT/<scenario>[-<robot>]/{metrics.json, log.npz, *.png}``; returns the directory."""
    m = result.metrics
    out_dir = run_folder(out, result.scenario.name, m["robot"])
    with open(os.path.join(out_dir, "metrics.json"), "w") as f:
        json.dump(m, f, indent=2)
    np.savez_compressed(os.path.join(out_dir, "log.npz"), joint_names=np.array(result.joint_names), **result.log)
    title = f"{result.scenario.name}: {m['robot']}, {result.scenario.label()}"
    write_plots(result.log, result.joint_names, out_dir, title)
    return out_dir
