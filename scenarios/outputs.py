"""Writing a run to disk: metrics.json, log.npz and the PNG plots."""

from __future__ import annotations

import json
import os

import numpy as np

from .plots import write_plots
from .scenario import RunResult


def save_run(result: RunResult, out: str) -> str:
    """Write ``OUT/<scenario>[-<robot>]/{metrics.json, log.npz, *.png}``; returns the directory."""
    m = result.metrics
    name = result.scenario.name if m["robot"] == "huron" else f"{result.scenario.name}-{m['robot']}"
    out_dir = os.path.join(out, name)
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "metrics.json"), "w") as f:
        json.dump(m, f, indent=2)
    np.savez_compressed(os.path.join(out_dir, "log.npz"), joint_names=np.array(result.joint_names), **result.log)
    title = f"{result.scenario.name}: {m['robot']}, approach {m['approach']}, {m['solver']}"
    write_plots(result.log, result.joint_names, out_dir, title)
    return out_dir
