"""What the kernel takes: :class:`KernelInputs`, for one movement or a batch of one law.

Both engines and every caller (``simulate``, ``sample_movement``, the batch engine, the fits to
samples) hand the kernel its arguments through this one type, so that the order of the
kernel's twelve arguments is written in one place: :meth:`KernelInputs.arguments`.
"""

from typing import NamedTuple

import numpy as np

from ..laws import LAWS, RECORD_SIZE
from ..model import Command, Plant

__all__ = ["KernelInputs", "movement_inputs", "pulse_step_inputs", "plant_record"]


class KernelInputs(NamedTuple):
    """The kernel's inputs for n movements of one damping law."""

    damping_law: str
    prm: np.ndarray  # (n, RECORD_SIZE) parameter records (rapidmove.laws.roles)
    seg_t: np.ndarray  # (n, K) segment start times, s
    seg_c: np.ndarray  # (n, K) x_eq at the segment starts, m
    seg_s: np.ndarray  # (n, K) slopes, m/s
    n_seg: np.ndarray  # (n,) int64
    threshold: np.ndarray  # (n,) m/s

    @property
    def n(self) -> int:
        """The number of movements."""
        return int(self.threshold.shape[0])

    def row(self, i: int) -> "KernelInputs":
        """Movement ``i`` alone (n = 1)."""
        return KernelInputs(self.damping_law, *(a[i:i + 1] for a in self[1:]))

    def take(self, rows: np.ndarray, threshold: np.ndarray | None = None) -> "KernelInputs":
        """The movements ``rows`` (indices), at other thresholds (m/s) if given."""
        return KernelInputs(self.damping_law, self.prm[rows], self.seg_t[rows], self.seg_c[rows],
                            self.seg_s[rows], self.n_seg[rows],
                            self.threshold[rows] if threshold is None
                            else np.ascontiguousarray(threshold, dtype=np.float64))

    def arguments(self, i: int, rtol: float, horizon: float, max_steps: int, grid: np.ndarray,
                  grid_x: np.ndarray, grid_v: np.ndarray, *, as_tuple: bool = True) -> tuple:
        """The kernel's twelve arguments for movement ``i``: ``(prm, seg_t, seg_c, seg_s,
        n_seg, threshold, rtol, horizon, max_steps, grid, grid_x, grid_v)``; the record as a
        tuple of floats (the plain kernel) or as the array row (``as_tuple=False``, the
        compiled one)."""
        k = int(self.n_seg[i])
        prm = tuple(self.prm[i].tolist()) if as_tuple else self.prm[i]
        return (prm, self.seg_t[i, :k], self.seg_c[i, :k], self.seg_s[i, :k], k,
                float(self.threshold[i]), float(rtol), float(horizon), int(max_steps), grid,
                grid_x, grid_v)


def plant_record(plant: Plant) -> tuple:
    """The kernel's parameter record of ``plant`` (:data:`~rapidmove.laws.RECORD_SIZE` floats)."""
    return LAWS[plant.damping_law].record(**plant.parameters())


def _one(law: str, record: object, seg_t: np.ndarray, seg_c: np.ndarray, seg_s: np.ndarray,
         threshold: float) -> KernelInputs:
    prm = np.asarray(record, dtype=np.float64).reshape(1, RECORD_SIZE)
    return KernelInputs(law, prm, np.ascontiguousarray(seg_t, dtype=np.float64)[None, :],
                        np.ascontiguousarray(seg_c, dtype=np.float64)[None, :],
                        np.ascontiguousarray(seg_s, dtype=np.float64)[None, :],
                        np.array([seg_t.size], dtype=np.int64),
                        np.array([threshold], dtype=np.float64))


def movement_inputs(plant: Plant, command: Command, threshold: float) -> KernelInputs:
    """The kernel's inputs for one movement of ``plant`` under ``command`` (n = 1)."""
    seg_t, seg_c, seg_s = command.segments()
    return _one(plant.damping_law, plant_record(plant), seg_t, seg_c, seg_s, threshold)


def pulse_step_inputs(damping_law: str, record: object, pulse_amplitude: float,
                      pulse_duration: float, step_amplitude: float,
                      threshold: float) -> KernelInputs:
    """The kernel's inputs for one pulse-step from a ready record, without building a Plant
    and a Command (for the fits to samples, which call the kernel thousands of times; a
    negative ``pulse_duration`` is the caller's to refuse)."""
    if pulse_duration > 0:
        seg = (np.array([0.0, pulse_duration]), np.array([pulse_amplitude, step_amplitude]),
               np.zeros(2))
    else:
        seg = (np.zeros(1), np.array([float(step_amplitude)]), np.zeros(1))
    return _one(damping_law, record, *seg, threshold)
