"""Physics-simulated grasp labels (MuJoCo; extra ``sim``): see :mod:`.mujoco_grasp`."""

from .mujoco_grasp import (
    SimResult,
    SimSettings,
    simulate_grasp,
    simulate_labels,
    simulate_trials,
)

__all__ = ["SimResult", "SimSettings", "simulate_grasp", "simulate_labels", "simulate_trials"]
