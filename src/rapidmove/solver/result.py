"""What a simulated movement reports: metrics, a status, and optionally its trajectory."""

import enum
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model import Command, Plant
from ..model.columns import is_paper_model
from ..model.parameters import PAPER_PARAMETERS, PARAMETERS
from . import kernel

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["Status", "Movement", "Trajectory", "PARAMETER_COLUMNS", "RESULT_COLUMNS"]

#: The eight parameters of a movement of the paper's model, by their column (and argument)
#: names; other laws and shapes have theirs (:func:`rapidmove.model.columns.model_parameters`).
PARAMETER_COLUMNS = PAPER_PARAMETERS

#: The result columns of a movement, in table order.
RESULT_COLUMNS = (
    "peak_velocity",
    "termination_time",
    "termination_position",
    "amplitude",
    "duration",
    "reversals",
    "terminated",
    "status",
    "grazing",
    "primary_end_time",
    "primary_amplitude",
    "primary_duration",
    "primary_end_reason",
    "primary_grazing",
    "primary_time_to_peak_fraction",
    "duration_threshold",
)

#: Units of the parameter and result columns (SI).
UNITS = {name: spec.unit for name, spec in PARAMETERS.items()}
UNITS.update({
    "peak_velocity": "m/s",
    "peak_time": "s",
    "termination_time": "s",
    "termination_position": "m",
    "amplitude": "m",
    "duration": "s",
    "reversals": "1",
    "primary_end_time": "s",
    "primary_amplitude": "m",
    "primary_duration": "s",
    "primary_time_to_peak_fraction": "1",
    "duration_threshold": "m/s",
})


class Status(enum.Enum):
    """How a movement ended; ``.message`` says it in words.

    Examples
    --------
    >>> from rapidmove import PulseStep, simulate
    >>> simulate(PulseStep(0.1, 0.1, 0.02)).status
    <Status.TERMINATED: 'terminated'>
    >>> Status.NOT_SETTLED.message
    'not settled: termination could not be proven within the horizon'
    """

    TERMINATED = "terminated"
    BELOW_THRESHOLD = "below_threshold"
    NOT_SETTLED = "not_settled"
    STEP_LIMIT = "step_limit"

    @property
    def message(self) -> str:
        """The status in words, one line."""
        return _MESSAGES[self]

    @classmethod
    def from_code(cls, code: int) -> "Status":
        """The status of a kernel's status code.

        Parameters
        ----------
        code : int
            One of the kernel's codes (:mod:`rapidmove.solver.kernel`: ``TERMINATED``,
            ``BELOW_THRESHOLD``, ``NOT_SETTLED``, ``STEP_LIMIT``).

        Returns
        -------
        Status
            The member for ``code``; KeyError for any other code.
        """
        return _BY_CODE[int(code)]


_MESSAGES = {
    Status.TERMINATED: "terminated: |v| fell below the threshold and provably stays below",
    Status.BELOW_THRESHOLD: "not started: |v| never exceeded the threshold",
    Status.NOT_SETTLED: "not settled: termination could not be proven within the horizon",
    Status.STEP_LIMIT: "not settled: the step limit was reached before termination was proven",
}
_BY_CODE = {
    kernel.TERMINATED: Status.TERMINATED,
    kernel.BELOW_THRESHOLD: Status.BELOW_THRESHOLD,
    kernel.NOT_SETTLED: Status.NOT_SETTLED,
    kernel.STEP_LIMIT: Status.STEP_LIMIT,
}


@dataclass(frozen=True)
class Trajectory:
    """A sampled movement: time ``t`` (s), position ``x`` (m), velocity ``v`` (m/s) and the
    commanded equilibrium ``x_eq`` (m), arrays of shape (n,). The samples include the exact
    event points (pulse end, peak, termination).

    Attributes
    ----------
    t : numpy.ndarray
        Sample times, s from the onset, increasing, shape (n,).
    x : numpy.ndarray
        Position, m, shape (n,).
    v : numpy.ndarray
        Velocity, m/s, shape (n,).
    x_eq : numpy.ndarray
        The command's equilibrium position, m, shape (n,).

    Examples
    --------
    >>> from rapidmove import PulseStep, simulate
    >>> trajectory = simulate(PulseStep(0.1, 0.1, 0.02), sample_interval=0.01).trajectory
    >>> float(trajectory.t[0]), float(trajectory.x_eq[0])
    (0.0, 0.1)
    >>> trajectory.to_frame().columns.tolist()
    ['t_s', 'x_m', 'v_m_per_s', 'x_eq_m']
    """

    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    x_eq: np.ndarray

    def to_frame(self) -> "pd.DataFrame":
        """The trajectory as a table.

        Returns
        -------
        pandas.DataFrame
            Columns ``t_s``, ``x_m``, ``v_m_per_s`` and ``x_eq_m`` (unit-suffixed names), one
            row per sample.
        """
        import pandas as pd

        return pd.DataFrame({"t_s": self.t, "x_m": self.x, "v_m_per_s": self.v, "x_eq_m": self.x_eq})


def _none_if_nan(value: Any) -> Any:
    return None if value is None or (isinstance(value, float) and math.isnan(value)) else value


@dataclass(frozen=True)
class Movement:
    """The result of :func:`rapidmove.simulate`.

    Attributes
    ----------
    plant, command, threshold
        What was simulated (threshold in m/s).
    peak_velocity : float
        V_m, max ``|v|`` (m/s) located on the continuous solution; NaN if the movement never started.
    peak_time : float
        When the peak occurs (s).
    termination_time : float
        T_t (s from onset): last downward crossing of ``|v|`` = threshold; NaN unless terminated.
    termination_position : float
        X_t, x at T_t (m); NaN unless terminated.
    amplitude, duration : float
        X_t minus the start (m) and T_t (s); NaN unless terminated.
    reversals : int or None
        Sign changes of v before T_t; None unless terminated.
    status : Status
        How it ended. ``terminated`` is ``status is Status.TERMINATED``.
    grazing : bool
        True if a swing only grazes the threshold: a local peak of ``|v|`` within
        :data:`rapidmove.solver.guarantee.GRAZE` (1e-6, relative) of it, on either side. There
        T_t, the reversal count and the status jump with the parameters, and the accuracy
        guarantee of :func:`rapidmove.simulate` does not hold for them.
    stop_time : float
        When integration stopped (entry into the invariant set, or the horizon), s.
    steps : int
        Integration steps taken (accepted and rejected).
    primary_end_time : float
        The primary end (s from onset): the first downward crossing of ``|v|`` = the duration
        level (:mod:`rapidmove.model.measures`); NaN if ``|v|`` never fell below it.
    primary_amplitude : float
        x there (m). ``primary_duration`` is the same time as a duration from the onset.
    primary_end_reason : str or None
        ``stop``, ``reversal`` or ``re-acceleration`` (what follows the primary end); None
        where the integration ended before it was decided.
    primary_grazing : bool
        True if a local extremum of ``|v|`` lies within GRAZE of the level while the primary
        end or its reason is undecided (they jump with the parameters there), or ``grazing``.
    duration_threshold : float
        The level the termination and primary end were measured at (m/s): ``threshold``
        (the absolute duration measure) or a fraction of the peak velocity (relative); NaN
        where a relative level is undefined (the first integration, at ``threshold``, did not
        terminate), and the primary movement with it.
    trajectory : Trajectory or None
        The sampled trajectory, when asked for.
    primary_peak_time : float
        When the primary movement's own speed peaked (s): the largest ``|v|`` before the
        primary end (``peak_time`` unless a later swing is faster); NaN with no primary end.

    Examples
    --------
    >>> from rapidmove import PulseStep, simulate
    >>> movement = simulate(PulseStep(0.1, 0.1, 0.02))
    >>> movement.terminated, round(movement.peak_velocity, 4), round(movement.amplitude, 4)
    (True, 0.2947, 0.0308)
    >>> movement.metrics()["status"]
    'terminated'
    """

    plant: Plant
    command: Command
    threshold: float
    peak_velocity: float
    peak_time: float
    termination_time: float
    termination_position: float
    reversals: int | None
    status: Status
    stop_time: float
    steps: int
    grazing: bool = False
    primary_end_time: float = math.nan
    primary_amplitude: float = math.nan
    primary_end_reason: str | None = None
    primary_grazing: bool = False
    duration_threshold: float = math.nan
    trajectory: Trajectory | None = field(default=None, repr=False)
    primary_peak_time: float = math.nan

    @property
    def terminated(self) -> bool:
        """True when the movement terminated (``status is Status.TERMINATED``)."""
        return self.status is Status.TERMINATED

    @property
    def amplitude(self) -> float:
        """A = X_t, m: the termination position (the object starts at x = 0); NaN unless
        terminated."""
        return self.termination_position  # the object starts at x = 0

    @property
    def duration(self) -> float:
        """D = T_t, s from the command onset; NaN unless terminated."""
        return self.termination_time  # measured from command onset

    @property
    def primary_duration(self) -> float:
        """The primary movement's duration, s from the command onset (``primary_end_time``)."""
        return self.primary_end_time  # measured from command onset

    @property
    def primary_time_to_peak_fraction(self) -> float:
        """``primary_peak_time / primary_duration``: where in the primary movement its own
        peak lies (the largest speed before the primary end; V_m may come later, in a
        re-acceleration or after a reversal)."""
        return self.primary_peak_time / self.primary_duration

    def parameters(self) -> dict[str, Any]:
        """The parameters simulated, as the columns of a movement table.

        Returns
        -------
        dict
            By column name: the plant's (its law's, SI), the command's (m, s) and the threshold
            (m/s); for a model other than the paper's, first ``damping_law`` and ``command``
            (the shape), and for a piecewise command its ``breakpoints`` (text).
        """
        out = {}
        if not is_paper_model(self.plant.damping_law, self.command.shape):
            out = {"damping_law": self.plant.damping_law, "command": self.command.shape}
        values = {**self.plant.parameters(), **self.command.parameters(),
                  "threshold": self.threshold}
        out.update({name: values[name] for name in PARAMETERS if name in values})
        if "command" in values:  # a piecewise command: its breakpoints
            out["breakpoints"] = values["command"]
        return out

    def metrics(self) -> dict[str, Any]:
        """The result columns of the movement.

        Returns
        -------
        dict
            :data:`RESULT_COLUMNS` by name (units: :data:`UNITS`), None where undefined, the
            status as its text: JSON-ready.
        """
        return {
            "peak_velocity": _none_if_nan(self.peak_velocity),
            "termination_time": _none_if_nan(self.termination_time),
            "termination_position": _none_if_nan(self.termination_position),
            "amplitude": _none_if_nan(self.amplitude),
            "duration": _none_if_nan(self.duration),
            "reversals": self.reversals,
            "terminated": self.terminated,
            "status": self.status.value,
            "grazing": self.grazing,
            "primary_end_time": _none_if_nan(self.primary_end_time),
            "primary_amplitude": _none_if_nan(self.primary_amplitude),
            "primary_duration": _none_if_nan(self.primary_duration),
            "primary_end_reason": self.primary_end_reason,
            "primary_grazing": self.primary_grazing,
            "primary_time_to_peak_fraction": _none_if_nan(self.primary_time_to_peak_fraction),
            "duration_threshold": _none_if_nan(self.duration_threshold),
        }

    def to_dict(self) -> dict[str, Any]:
        """The movement as one JSON-ready record.

        Returns
        -------
        dict
            :meth:`metrics` plus ``status_message``, ``peak_time`` (s) and ``parameters``
            (:meth:`parameters`).
        """
        out = self.metrics()
        out["status_message"] = self.status.message
        out["peak_time"] = _none_if_nan(self.peak_time)
        out["parameters"] = self.parameters()
        return out
