"""The main-sequence fits: peak velocity linear in amplitude, duration logarithmic in it.

Both are ordinary least-squares lines, on the absolute amplitude of the usable rows of a movement
table (terminated, non-zero finite amplitude); simulated and measured tables alike.
"""

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._checks import check_int
from ..errors import DataError
from ..model.measures import measured_table
from ..solver.simulate import MAX_STEPS_LIMIT

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["LineFit", "fit_line", "fit_main_sequence", "usable_rows", "require_rows",
           "message_head"]

MIN_ROWS = 3


@dataclass(frozen=True)
class LineFit:
    """An ordinary least-squares line ``y = slope * x + intercept``.

    Standard errors are the usual OLS ones (residual variance with n - 2 degrees of freedom);
    the 95% intervals use Student's t with n - 2 degrees of freedom.

    Attributes
    ----------
    slope : float
        In units of y per unit of x.
    intercept : float
        In units of y.
    slope_stderr, intercept_stderr : float
        Their standard errors.
    slope_ci95, intercept_ci95 : tuple of (float, float)
        Their 95% confidence intervals.
    r2 : float
        The coefficient of determination, <= 1.
    n : int
        The number of points fitted.

    Examples
    --------
    >>> fit = fit_line([1.0, 2.0, 3.0], [2.0, 4.1, 5.9])
    >>> round(fit.slope, 6), fit.n
    (1.95, 3)
    >>> fit.predict([4.0]).round(6).tolist()
    [7.9]
    """

    slope: float
    intercept: float
    slope_stderr: float
    intercept_stderr: float
    slope_ci95: tuple[float, float]
    intercept_ci95: tuple[float, float]
    r2: float
    n: int

    def to_dict(self) -> dict[str, Any]:
        """The fit as JSON-ready values.

        Returns
        -------
        dict
            The attributes by name, the intervals as lists of two floats.
        """
        out = asdict(self)
        out["slope_ci95"] = list(self.slope_ci95)
        out["intercept_ci95"] = list(self.intercept_ci95)
        return out

    def predict(self, x: ArrayLike) -> np.ndarray:
        """The line's values.

        Parameters
        ----------
        x : array_like of float
            Abscissae, any shape, in the unit of the x fitted.

        Returns
        -------
        numpy.ndarray
            ``slope * x + intercept``, the shape of ``x``.
        """
        return self.slope * np.asarray(x, dtype=float) + self.intercept


def fit_line(x: ArrayLike, y: ArrayLike) -> LineFit:
    """Least-squares line through the points (x, y).

    Parameters
    ----------
    x, y : array_like of float
        The points' coordinates, shape (n,) with n >= 3, in any units.

    Returns
    -------
    LineFit
        The line, its standard errors, 95% intervals and r2; a DataError if n < 3 or all x
        are equal.

    Examples
    --------
    >>> f = fit_line([1.0, 2.0, 3.0, 4.0], [3.0, 5.0, 7.0, 9.0])
    >>> f.slope, f.intercept, f.r2
    (2.0, 1.0, 1.0)
    """
    from scipy import stats

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = x.size
    if n < MIN_ROWS:
        raise DataError(f"fit: {n} usable rows; at least {MIN_ROWS} are needed for a line")
    xm, ym = x.mean(), y.mean()
    sxx = float(np.sum((x - xm) ** 2))
    if sxx == 0.0:
        raise DataError("fit: all usable rows have the same amplitude; a line cannot be fitted")
    slope = float(np.sum((x - xm) * (y - ym)) / sxx)
    intercept = float(ym - slope * xm)
    resid = y - (slope * x + intercept)
    sse = float(np.sum(resid**2))
    syy = float(np.sum((y - ym) ** 2))
    r2 = 1.0 - sse / syy if syy > 0 else 1.0
    dof = n - 2
    s2 = sse / dof if dof > 0 else math.nan
    slope_se = math.sqrt(s2 / sxx)
    intercept_se = math.sqrt(s2 * (1.0 / n + xm**2 / sxx))
    tq = float(stats.t.ppf(0.975, dof)) if dof > 0 else math.nan
    return LineFit(
        slope=slope,
        intercept=intercept,
        slope_stderr=slope_se,
        intercept_stderr=intercept_se,
        slope_ci95=(slope - tq * slope_se, slope + tq * slope_se),
        intercept_ci95=(intercept - tq * intercept_se, intercept + tq * intercept_se),
        r2=float(r2),
        n=int(n),
    )


def _check_table(table: object) -> None:
    import pandas as pd

    if not isinstance(table, pd.DataFrame):
        raise TypeError(f"table: expected a pandas DataFrame (a movement table), got "
                        f"{type(table).__name__}")


def message_head(table: Any) -> str:
    """``'fit: FILE'`` when the table knows its file (``table.attrs['source']``), else ``'fit'``."""
    source = table.attrs.get("source") if hasattr(table, "attrs") else None
    return f"fit: {source}" if source else "fit"


def numeric_column(table: "pd.DataFrame", column: str) -> np.ndarray:
    """A column of a movement table as floats; a DataError names the column, the first row
    that is not a number and (if known) the file."""
    import pandas as pd

    values = table[column]
    if values.dtype == bool or pd.api.types.is_bool_dtype(values.dtype):
        return np.asarray(values, dtype=float)
    numbers = pd.to_numeric(values, errors="coerce")
    bad = np.asarray(numbers.isna() & values.notna())
    if bad.any():
        row = int(np.argmax(bad))
        raise DataError(f"{message_head(table)}: column {column!r} is not numeric (row {row}: "
                        f"{values.iloc[row]!r})")
    return np.asarray(numbers, dtype=float)


def _rules(table: "pd.DataFrame", max_reversals: int | None) -> list[tuple[str, np.ndarray]]:
    """Each rule of :func:`usable_rows` in words, with the mask of the rows it drops."""
    _check_table(table)
    for column in ("amplitude", "peak_velocity", "duration"):
        if column not in table.columns:
            raise DataError(f"{message_head(table)}: the table has no column {column!r}")
    amp = numeric_column(table, "amplitude")
    vel = numeric_column(table, "peak_velocity")
    dur = numeric_column(table, "duration")
    rules = []
    if "terminated" in table.columns:
        rules.append(("not terminated",
                      ~np.asarray(table["terminated"].fillna(False), dtype=bool)))
    rules += [("with the amplitude missing, zero or not finite", ~(np.isfinite(amp) & (amp != 0))),
              ("with the peak velocity missing or not finite", ~np.isfinite(vel)),
              ("with the duration missing, not finite or not > 0", ~(np.isfinite(dur) & (dur > 0)))]
    if max_reversals is not None:
        # a movement has fewer reversals than steps: no count can exceed the largest step limit
        max_reversals = check_int("max_reversals", max_reversals, low=0, high=MAX_STEPS_LIMIT)
        if "reversals" not in table.columns:
            raise DataError(f"{message_head(table)}: max_reversals given but the table has no column "
                            "'reversals'")
        rev = numeric_column(table, "reversals")
        rules += [(f"with more than {max_reversals} reversals", rev > max_reversals),
                  ("with no reversal count", np.isnan(rev))]
    return rules


def usable_rows(table: "pd.DataFrame", *, max_reversals: int | None = None) -> np.ndarray:
    """Boolean mask of the rows a fit uses: terminated, finite non-zero amplitude, finite
    peak velocity and positive duration, and (if given) at most ``max_reversals`` reversals."""
    keep = np.ones(len(table), dtype=bool)
    for _rule, dropped in _rules(table, max_reversals):
        keep &= ~dropped
    return keep


def require_rows(table: "pd.DataFrame", need: int, *, max_reversals: int | None = None,
                 purpose: str = "") -> tuple[np.ndarray, int]:
    """:func:`usable_rows` and their count, or a DataError when fewer than ``need`` are usable.

    The message names the file (``table.attrs["source"]``), the rows in the table and how many
    each rule dropped, e.g. ``fit: moves.csv: 0 usable rows of 40 (dropped: 40 not
    terminated); at least 3 are needed``; ``purpose`` ends it (e.g. ``" to compare forms by
    AICc"``).
    """
    rules = _rules(table, max_reversals)
    keep = np.ones(len(table), dtype=bool)
    for _rule, dropped in rules:
        keep &= ~dropped
    n = int(keep.sum())
    if n < need:
        needed = f"at least {need} {'is' if need == 1 else 'are'} needed{purpose}"
        if len(table) == 0:
            raise DataError(f"{message_head(table)}: the table has no rows; {needed}")
        why = ", ".join(f"{int(dropped.sum())} {rule}" for rule, dropped in rules if dropped.any())
        raise DataError(f"{message_head(table)}: {n} usable rows of {len(table)}"
                        + (f" (dropped: {why})" if why else "") + f"; {needed}")
    return keep, n


def fit_main_sequence(table: "pd.DataFrame", *, max_reversals: int | None = None,
                      amplitude_measure: str = "net") -> dict[str, Any]:
    """Fit both main-sequence relations to a movement table.

    Parameters
    ----------
    table : pandas.DataFrame
        Columns ``amplitude``, ``peak_velocity``, ``duration`` (any consistent units) and,
        optionally, ``terminated`` and ``reversals``.
    max_reversals : int, optional
        Keep only rows with at most this many reversals.
    amplitude_measure : {"net", "primary"}
        Fit the net amplitude and duration (the paper's, default) or the primary movement's
        (``primary_amplitude`` and ``primary_duration``;
        :func:`rapidmove.model.measures.measured_table`).

    Returns
    -------
    dict
        ``{"n": n, "linear": {...}, "logarithmic": {...}}``: ``linear`` fits
        peak_velocity = slope * ``|amplitude|`` + intercept, ``logarithmic`` fits
        duration = slope * ln|amplitude| + intercept; each with slope, intercept, their standard
        errors and 95% intervals, r2 and n.

    Raises
    ------
    TypeError
        ``table`` is not a DataFrame.
    DataError
        Fewer than 3 usable rows, all at one amplitude, or a column that is not numeric (the
        message names it, and the file when ``table.attrs["source"]`` holds it).
    """
    _check_table(table)
    table = measured_table(table, amplitude_measure)
    keep, n = require_rows(table, MIN_ROWS, max_reversals=max_reversals)
    amp = np.abs(numeric_column(table, "amplitude")[keep])
    vel = numeric_column(table, "peak_velocity")[keep]
    dur = numeric_column(table, "duration")[keep]
    if np.ptp(amp) == 0:
        raise DataError(f"{message_head(table)}: all {n} usable rows have the same amplitude "
                        f"|A| = {amp[0]:g}; a line cannot be fitted")
    return {
        "n": n,
        "linear": fit_line(amp, vel).to_dict(),
        "logarithmic": fit_line(np.log(amp), dur).to_dict(),
    }
