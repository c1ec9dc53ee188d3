"""Main-sequence fits per group (subject, condition, ...) and a test whether the slopes differ.

:func:`fit_groups` splits a movement table by one or more columns, compares the forms of
:mod:`.forms` within each group, tabulates the paper's two slopes per group and tests, for each of
the paper's relations, whether the slope differs between groups (ANCOVA F-test).
"""

import math
from typing import Any

import numpy as np

from ..errors import DataError, ParameterError
from .fits import MIN_ROWS, fit_line, message_head, require_rows
from .forms import fit_forms, min_rows

__all__ = ["fit_groups", "slope_test", "slopes_frame"]

#: The paper's relations: y column, x transform, name of x, prefix of the slope columns.
_PAPER = (("peak_velocity", np.asarray, "|amplitude|", "peak_velocity"),
          ("duration", np.log, "ln|amplitude|", "duration_log"))


def _scalar(value):
    """A group key as a plain Python value (JSON-ready)."""
    return value.item() if isinstance(value, np.generic) else value


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else None


def slope_test(x, y, group) -> dict:
    """ANCOVA F-test of "the slope of y on x differs between groups".

    Full model: a separate intercept and slope per group; reduced model: separate intercepts and
    one common slope. With G groups and N points, F = ((SSE_r - SSE_f) / (G - 1)) /
    (SSE_f / (N - 2G)) on (G - 1, N - 2G) degrees of freedom.

    Parameters
    ----------
    x, y : array_like, shape (N,)
    group : array_like, shape (N,)
        Group labels; every group needs at least 2 distinct x values.

    Returns
    -------
    dict
        ``F``, ``df_num``, ``df_den``, ``p_value``, ``common_slope`` (the reduced model's), ``groups``
        (G), ``n`` (N) and ``message``: empty, or why F and p_value are None (G < 2, N <= 2G,
        residuals all zero).

    Examples
    --------
    >>> r = slope_test([0, 1, 2, 0, 1, 2], [0, 1, 2, 1, 2, 3.5], ["a", "a", "a", "b", "b", "b"])
    >>> r["df_num"], r["df_den"], round(r["common_slope"], 6)
    (1, 2, 1.125)
    """
    from scipy import stats

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    labels, index = np.unique(np.asarray(group), return_inverse=True)
    g, n = labels.size, x.size
    sxx = syy = sxy = 0.0
    sse_full = 0.0
    for j in range(g):
        xs, ys = x[index == j], y[index == j]
        dx, dy = xs - xs.mean(), ys - ys.mean()
        gxx, gxy, gyy = float(dx @ dx), float(dx @ dy), float(dy @ dy)
        if not gxx > 0:
            raise DataError(f"fit: group {_scalar(labels[j])!r} has a single amplitude; no slope")
        sse_full += gyy - gxy * gxy / gxx
        sxx, sxy, syy = sxx + gxx, sxy + gxy, syy + gyy
    out = {"F": None, "df_num": g - 1, "df_den": n - 2 * g, "p_value": None,
           "common_slope": _finite(sxy / sxx) if g else None, "groups": int(g), "n": int(n),
           "message": ""}
    if g < 2 or n - 2 * g < 1:
        out.update(df_num=None, df_den=None, message=f"{g} group(s) with a slope and {n} points; "
                   "at least 2 groups and 2G + 1 points are needed")
        return out
    sse_full = max(sse_full, 0.0)
    sse_red = max(syy - sxy * sxy / sxx, sse_full)
    num = (sse_red - sse_full) / (g - 1)
    if sse_full > 0:
        f = num / (sse_full / (n - 2 * g))
        out["F"], out["p_value"] = float(f), float(stats.f.sf(f, g - 1, n - 2 * g))
    elif num > 0:  # every group exactly on its line, the lines not parallel
        out["p_value"], out["message"] = 0.0, "every group lies exactly on its line: F is infinite"
    else:
        out["message"] = "every group lies exactly on one common-slope line: F is undefined"
    return out


def _columns(table, by):
    cols = [by] if isinstance(by, str) else list(by)
    if not cols:
        raise ParameterError("by: got no column; expected one or more column names")
    for col in cols:
        if col not in table.columns:
            raise DataError(f"fit: the table has no column {col!r} to group by; "
                            f"its columns: {', '.join(map(str, table.columns))}")
    return cols


def fit_groups(table, by, *, forms="all", max_reversals=None) -> dict:
    """Fit the main sequence per group and test whether the paper's slopes differ.

    Parameters
    ----------
    table : pandas.DataFrame
        A movement table (see :func:`~.forms.fit_forms`), with the ``by`` columns.
    by : str or list of str
        The column(s) whose values define the groups; rows with a missing value are left out.
    forms : str or list of str
        The forms to compare in each group, as for :func:`~.forms.fit_forms`.
    max_reversals : int, optional
        Keep only rows with at most this many reversals.

    Returns
    -------
    dict
        ``by`` (the columns), ``n`` (usable rows in a group), ``groups``: one entry per group in
        sorted key order, ``{"key": {column: value}, "n": n, "fits": fit_forms result or None,
        "message": ""}`` (fits None and the reason in message when the group has fewer rows than
        :func:`~.forms.min_rows`); ``slopes``: one row per group with its keys, ``n`` and, for
        ``peak_velocity`` on |amplitude| and ``duration_log`` (duration on ln|amplitude|), the
        slope, its stderr, ci95 and the r2 (None where the group has fewer than 3 rows or one
        amplitude); ``slope_test``: per relation (``peak_velocity``, ``duration``) the
        :func:`slope_test` on the groups with at least 3 rows and 2 amplitudes, plus ``x`` and
        ``left_out`` (keys and n of the others).

    Raises
    ------
    DataError
        A ``by`` column missing from the table, or no usable row (none at all, or none with
        a value in every ``by`` column); the message names the file and why.
    ParameterError
        An unknown form name.
    """
    cols = _columns(table, by)
    need = min_rows(forms)
    keep, n_usable = require_rows(table, 1, max_reversals=max_reversals, purpose=" to fit a group")
    rows = table.loc[keep]
    rows = rows.loc[rows[cols].notna().all(axis=1)]
    if rows.empty:
        raise DataError(f"{message_head(table)}: none of the {n_usable} usable rows has a value in "
                        f"every column grouped by ({', '.join(cols)})")
    groups, slopes = [], []
    members: list[tuple[dict[str, Any], Any]] = []  # (the group's keys, its rows)
    left_out: list[tuple[dict[str, Any], Any]] = []
    for key, sub in rows.groupby(cols, sort=True, observed=True):
        key = key if isinstance(key, tuple) else (key,)
        keys = {col: _scalar(value) for col, value in zip(cols, key, strict=True)}
        n = len(sub)
        entry = {"key": keys, "n": n, "fits": None, "message": ""}
        if n >= need:
            entry["fits"] = fit_forms(sub, forms=forms)
        else:
            entry["message"] = f"{n} usable rows; at least {need} are needed to compare forms"
        groups.append(entry)
        amp = np.abs(np.asarray(sub["amplitude"], dtype=float))
        row = dict(keys, n=n)
        fitted = n >= MIN_ROWS and np.ptp(amp) > 0
        for column, transform, _, prefix in _PAPER:
            line = fit_line(transform(amp), np.asarray(sub[column], dtype=float)) if fitted else None
            row[f"{prefix}_slope"] = _finite(line.slope) if line else None
            row[f"{prefix}_slope_stderr"] = _finite(line.slope_stderr) if line else None
            row[f"{prefix}_slope_ci95"] = [_finite(v) for v in line.slope_ci95] if line else None
            row[f"{prefix}_r2"] = _finite(line.r2) if line else None
        slopes.append(row)
        (members if fitted else left_out).append((keys, sub))
    label = np.repeat(np.arange(len(members)), [len(sub) for _, sub in members])
    test = {}
    for column, transform, xname, _ in _PAPER:
        if members:
            x = np.concatenate([transform(np.abs(np.asarray(s["amplitude"], dtype=float)))
                                for _, s in members])
            y = np.concatenate([np.asarray(s[column], dtype=float) for _, s in members])
            result = slope_test(x, y, label)
        else:
            result = slope_test([], [], [])
        result["x"] = xname
        result["left_out"] = [dict(keys, n=len(sub)) for keys, sub in left_out]
        test[column] = result
    return {"by": cols, "n": int(len(rows)), "groups": groups, "slopes": slopes, "slope_test": test}


def slopes_frame(result):
    """The ``slopes`` of a :func:`fit_groups` result as a DataFrame, each ci95 split into
    ``..._ci95_low`` and ``..._ci95_high`` columns."""
    import pandas as pd

    records = []
    for row in result["slopes"]:
        flat = {}
        for name, value in row.items():
            if name.endswith("_ci95"):
                low, high = value if value is not None else (None, None)
                flat[name + "_low"], flat[name + "_high"] = low, high
            else:
                flat[name] = value
        records.append(flat)
    return pd.DataFrame.from_records(records).astype({c: float for c in _float_columns(records)})


def _float_columns(records):
    return sorted({c for r in records for c in r if c.startswith(("peak_velocity_", "duration_log_"))})
