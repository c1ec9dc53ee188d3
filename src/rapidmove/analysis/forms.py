"""Competing forms of the main sequence, ranked by AICc.

The paper fits peak velocity linear in the amplitude and duration logarithmic in it; the saccade
literature also uses a saturating peak velocity (Baloh et al. 1975), a linear duration and power
laws. :func:`compare_forms` fits each form to the same points and ranks them by AICc, with a
runs test on the residuals (a form that misses a curvature leaves long runs of one sign).

All forms are functions of A = |amplitude| > 0 and are fitted by least squares on the
untransformed y, so their SSE, R^2 and AICc are comparable within a relation.
"""

import math
import warnings
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np

from .._checks import check_choice
from ..errors import DataError, ParameterError
from .fits import require_rows

__all__ = ["RELATIONS", "FORMS", "PAPER_FORMS", "FormFit", "fit_form", "compare_forms", "fit_forms",
           "runs_test", "min_rows", "parameter_units"]

RELATIONS = ("peak_velocity", "duration")
FORMS = {"peak_velocity": ("linear", "proportional", "power", "saturating"),
         "duration": ("logarithmic", "linear", "power")}
PAPER_FORMS = {"peak_velocity": "linear", "duration": "logarithmic"}

#: Runs tests on at most this many signs use the exact distribution, longer ones the normal one.
EXACT_RUNS_MAX = 50
#: Upper bound of the saturating form's C, in units of max|A| (beyond it the curve is a line).
SATURATING_C_MAX = 100.0
_TOL = 1e-12  # curve_fit ftol, xtol and gtol


@dataclass(frozen=True)
class _Spec:
    equation: str  # with {name} placeholders
    names: tuple
    f: object  # f(A, *p) -> y
    linear: bool  # linear in the parameters: f(A, *p) = design(A) @ p
    design: object = None
    jac: object = None
    guess: object = None  # guess(A, y) -> (p0, bounds) or None when the form cannot fit
    punits: tuple = ()  # unit templates, {a} amplitude, {y} the relation's unit


def _sat(A, v, c):
    return v * -np.expm1(-A / c)


def _sat_jac(A, v, c):
    e = np.exp(-A / c)
    return np.column_stack([1.0 - e, -v * e * A / (c * c)])


def _pow(A, a, b):
    return a * A**b


def _pow_jac(A, a, b):
    p = A**b
    return np.column_stack([p, a * p * np.log(A)])


def _power_guess(A, y):
    """Start from the line of ln y on ln A (the points with y > 0); else a = mean y / mean A, b = 1."""
    pos = y > 0
    la = np.log(A[pos])
    if pos.sum() >= 2 and np.ptp(la) > 0:
        b, lna = np.polyfit(la, np.log(y[pos]), 1)
        a = math.exp(lna)
    else:
        a, b = max(float(np.mean(y) / np.mean(A)), 1e-12), 1.0
    return [a, b], ([0.0, -np.inf], [np.inf, np.inf])


def _saturating_guess(A, y):
    """V_max from max(y); C the smallest amplitude where y reaches (1 - 1/e) = 63% of it."""
    vmax = float(np.max(y))
    if not vmax > 0:
        return None
    reached = A[y >= (1.0 - math.exp(-1.0)) * vmax]
    amax = float(np.max(A))
    c = min(float(np.min(reached)), 0.5 * SATURATING_C_MAX * amax)
    return [vmax, c], ([0.0, 0.0], [np.inf, SATURATING_C_MAX * amax])


_SPECS = {
    ("peak_velocity", "linear"): _Spec(
        "peak_velocity = {a} * |A| + {c}", ("a", "c"), lambda A, a, c: a * A + c, True,
        design=lambda A: np.column_stack([A, np.ones_like(A)]), punits=("{y}/{a}", "{y}")),
    ("peak_velocity", "proportional"): _Spec(
        "peak_velocity = {a} * |A|", ("a",), lambda A, a: a * A, True,
        design=lambda A: A[:, None], punits=("{y}/{a}",)),
    ("peak_velocity", "power"): _Spec(
        "peak_velocity = {a} * |A|^{b}", ("a", "b"), _pow, False, jac=_pow_jac,
        guess=_power_guess, punits=("{y}/{a}^b", "1")),
    ("peak_velocity", "saturating"): _Spec(
        "peak_velocity = {V_max} * (1 - exp(-|A| / {C}))", ("V_max", "C"), _sat, False,
        jac=_sat_jac, guess=_saturating_guess, punits=("{y}", "{a}")),
    ("duration", "logarithmic"): _Spec(
        "duration = {a} * ln|A| + {c}", ("a", "c"), lambda A, a, c: a * np.log(A) + c, True,
        design=lambda A: np.column_stack([np.log(A), np.ones_like(A)]), punits=("{y}", "{y}")),
    ("duration", "linear"): _Spec(
        "duration = {D0} + {s} * |A|", ("D0", "s"), lambda A, d, s: d + s * A, True,
        design=lambda A: np.column_stack([np.ones_like(A), A]), punits=("{y}", "{y}/{a}")),
    ("duration", "power"): _Spec(
        "duration = {a} * |A|^{b}", ("a", "b"), _pow, False, jac=_pow_jac,
        guess=_power_guess, punits=("{y}/{a}^b", "1")),
}


def _json(x):
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class FormFit:
    """One form fitted by least squares to (|amplitude|, y).

    ``estimates``, ``stderrs`` and ``ci95`` follow ``names``; the units are those of the table
    (see :func:`parameter_units`). ``sse`` is in y units squared, ``rse`` = sqrt(SSE / (n - k))
    in y units. ``ok`` is False, with the reason in ``message``, when the fit failed or is
    degenerate (then it is left out of the ranking); ``message`` is empty otherwise.
    """

    relation: str
    form: str
    equation: str
    names: tuple[str, ...]
    estimates: tuple[float, ...]
    stderrs: tuple[float, ...]
    ci95: tuple[tuple[float, float], ...]
    n: int
    k: int
    sse: float
    r2: float
    rse: float
    aicc: float
    runs: int
    runs_pvalue: float
    ok: bool
    message: str
    delta_aicc: float = math.nan

    def predict(self, amplitude):
        """The fitted y at ``amplitude`` (its absolute value), an array of its shape."""
        A = np.abs(np.asarray(amplitude, dtype=float))
        return np.asarray(_SPECS[self.relation, self.form].f(A, *self.estimates), dtype=float)

    def formula(self, digits=4) -> str:
        """The equation with the fitted numbers, e.g. ``peak_velocity = 9.1 * |A| + 0.02``."""
        values = {name: f"{value:.{digits}g}" for name, value in zip(self.names, self.estimates, strict=True)}
        text = _SPECS[self.relation, self.form].equation.format(**values)
        return text.replace("+ -", "- ")

    def to_dict(self) -> dict:
        """JSON-ready: ``parameters`` as ``{name: {"estimate", "stderr", "ci95"}}``, ``formula``
        (:meth:`formula`) and the rest; non-finite numbers become None."""
        return {
            "relation": self.relation, "form": self.form, "equation": self.equation,
            "formula": self.formula() if self.ok else self.equation,
            "parameters": {name: {"estimate": _json(e), "stderr": _json(s),
                                  "ci95": [_json(lo), _json(hi)]}
                           for name, e, s, (lo, hi) in zip(self.names, self.estimates, self.stderrs,
                                                           self.ci95, strict=True)},
            "n": self.n, "k": self.k, "sse": _json(self.sse), "r2": _json(self.r2),
            "rse": _json(self.rse), "aicc": _json(self.aicc), "delta_aicc": _json(self.delta_aicc),
            "runs": self.runs, "runs_pvalue": _json(self.runs_pvalue),
            "ok": self.ok, "message": self.message,
        }


@lru_cache(maxsize=512)
def _t975(dof):
    from scipy import stats

    return float(stats.t.ppf(0.975, dof))


@lru_cache(maxsize=4096)
def _runs_counts(n1, n2):
    """Exact counts of arrangements of n1 + and n2 - signs by number of runs (index = runs)."""
    counts = [0] * (n1 + n2 + 1)
    for r in range(2, n1 + n2 + 1):
        k, odd = divmod(r, 2)
        if odd:
            counts[r] = math.comb(n1 - 1, k) * math.comb(n2 - 1, k - 1) + \
                math.comb(n1 - 1, k - 1) * math.comb(n2 - 1, k)
        else:
            counts[r] = 2 * math.comb(n1 - 1, k - 1) * math.comb(n2 - 1, k - 1)
    return tuple(counts), math.comb(n1 + n2, n1)


def runs_test(values, *, zero=0.0):
    """Wald-Wolfowitz runs test of the signs of ``values`` (in their order).

    Values with ``|v| <= zero`` are dropped. Returns ``(runs, p_value)``: the number of runs (maximal
    stretches of one sign) and the two-sided p-value of "the signs are in random order" (nan when only one
    sign is left). Up to :data:`EXACT_RUNS_MAX` signs the p-value is exact, twice the smaller
    tail of the runs distribution given the counts of each sign (capped at 1); beyond, it is the
    normal approximation without continuity correction.
    """
    v = np.asarray(values, dtype=float)
    s = v[np.abs(v) > zero] > 0
    n = s.size
    if n == 0:
        return 0, math.nan
    runs = 1 + int(np.count_nonzero(s[1:] != s[:-1]))
    n1 = int(s.sum())
    n2 = n - n1
    if n1 == 0 or n2 == 0:
        return runs, math.nan
    if n <= EXACT_RUNS_MAX:
        counts, total = _runs_counts(n1, n2)
        low, high = sum(counts[: runs + 1]), sum(counts[runs:])
        return runs, min(1.0, 2.0 * min(low, high) / total)
    mean = 1.0 + 2.0 * n1 * n2 / n
    var = 2.0 * n1 * n2 * (2.0 * n1 * n2 - n) / (n * n * (n - 1.0))
    if not var > 0:
        return runs, math.nan
    return runs, math.erfc(abs(runs - mean) / math.sqrt(2.0 * var))


def _failed(relation, form, spec, n, message):
    k, nan = len(spec.names), math.nan
    return FormFit(relation, form, spec.equation.format(**{m: m for m in spec.names}), spec.names,
                   (nan,) * k, (nan,) * k, ((nan, nan),) * k, int(n), k, nan, nan, nan, nan, 0, nan,
                   False, message)


def _curve_fit(spec, A, y, guess, bounds):
    from scipy.optimize import OptimizeWarning, curve_fit

    kw = {"method": "lm", "maxfev": 200} if bounds is None else \
        {"bounds": bounds, "max_nfev": 200 * (len(A) + 1)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        return curve_fit(spec.f, A, y, p0=guess, jac=spec.jac, absolute_sigma=False,
                         ftol=_TOL, xtol=_TOL, gtol=_TOL, **kw)


def _nonlinear(spec, A, y):
    """Levenberg-Marquardt from the documented guess, kept if it ends strictly inside the bounds;
    else the bounded fit from the guess and then, if that fails, from a plainer start."""
    start = spec.guess(A, y)
    if start is None:
        return None, None, None, "the data have no positive values to saturate"
    p0, bounds = start
    retry = [1.0, 1.0] if spec.f is _pow else [2.0 * float(np.max(y)), float(np.max(A))]
    error = ""
    for guess, box in ((p0, None), (p0, bounds), (retry, bounds)):
        try:
            p, cov = _curve_fit(spec, A, y, guess, box)
        except (RuntimeError, ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
            error = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            continue
        if not np.all(np.isfinite(p)):
            error = "non-finite parameters"
        elif box is not None or np.all((p > bounds[0]) & (p < bounds[1])):
            return p, cov, bounds, ""
    return None, None, None, f"curve_fit did not converge ({error})"


def _fit(A, y, relation, form):
    spec = _SPECS[relation, form]
    n, k = A.size, len(spec.names)
    if n <= k:
        return _failed(relation, form, spec, n, f"{n} points; more than {k} are needed to fit it")
    if k > 1 and not np.ptp(A) > 0:
        return _failed(relation, form, spec, n, "degenerate: all points have one amplitude")
    message = ""
    with np.errstate(all="ignore"):
        if spec.linear:
            X = spec.design(A)
            p, _, rank, _ = np.linalg.lstsq(X, y, rcond=None)
            if rank < k:
                return _failed(relation, form, spec, n, "degenerate: the design matrix is singular")
            cov_unscaled = np.linalg.inv(X.T @ X)
            cov = None
        else:
            p, cov, bounds, message = _nonlinear(spec, A, y)
            if p is None:
                return _failed(relation, form, spec, n, message)
            for name, value, lo, hi in zip(spec.names, p, *bounds, strict=True):
                if value <= lo + 1e-9 * max(1.0, abs(lo)) or value >= hi * (1 - 1e-6):
                    message = f"{name} = {value:.6g} is at its bound"
                    if spec.f is _sat and name == "C":
                        message += " (no saturation within the amplitudes: the proportional limit)"
        resid = y - spec.f(A, *p)
        sse = float(resid @ resid)
        dof = n - k
        s2 = sse / dof
        if cov is None:
            cov = cov_unscaled * s2
        se = np.sqrt(np.diag(cov)) if np.all(np.isfinite(cov)) else np.full(k, math.nan)
    if not message and not np.all(np.isfinite(se)):
        message = "the covariance could not be estimated (parameters not identifiable)"
    tq = _t975(dof)
    ci = tuple((float(e - tq * s), float(e + tq * s)) for e, s in zip(p, se, strict=True))
    sst = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - sse / sst if sst > 0 else math.nan
    kk = k + 1  # the noise variance is a fitted parameter as well
    if n > kk + 1:
        aicc = (n * math.log(sse / n) if sse > 0 else -math.inf) + 2 * kk + 2 * kk * (kk + 1) / (n - kk - 1)
    else:
        aicc = math.nan
        message = message or f"{n} points; AICc needs more than {kk + 1} for {k} parameters"
    order = np.argsort(A, kind="stable")
    runs, runs_p = runs_test(resid[order], zero=1e-12 * float(np.max(np.abs(y))))
    return FormFit(relation, form, spec.equation.format(**{m: m for m in spec.names}), spec.names,
                   tuple(float(v) for v in p), tuple(float(v) for v in se), ci, int(n), k, sse,
                   float(r2), math.sqrt(s2), float(aicc), runs, float(runs_p), not message, message)


def _points(amplitude, y):
    A = np.abs(np.asarray(amplitude, dtype=float))
    y = np.asarray(y, dtype=float)
    if A.ndim != 1 or A.shape != y.shape:
        raise DataError(f"fit: amplitude and y must be 1-D of one length; got shapes {A.shape}, {y.shape}")
    if not (np.all(np.isfinite(A)) and np.all(A > 0) and np.all(np.isfinite(y))):
        raise DataError("fit: amplitudes must be finite and non-zero and y finite")
    return A, y


def fit_form(amplitude, y, relation, form) -> FormFit:
    """Fit one form of one relation by least squares.

    Parameters
    ----------
    amplitude : array_like, shape (n,)
        Amplitudes (their absolute value is used), finite and non-zero, any unit.
    y : array_like, shape (n,)
        Peak velocity or duration, in the table's unit.
    relation : {"peak_velocity", "duration"}
    form : str
        One of ``FORMS[relation]``.

    Returns
    -------
    FormFit
        Never raises for a failed or degenerate fit: ``ok`` is False and ``message`` says why.

    Notes
    -----
    The forms linear in their parameters (linear, proportional, logarithmic) are solved in closed
    form (``numpy.linalg.lstsq``), with covariance s^2 (X'X)^-1, s^2 = SSE / (n - k). Power
    (a > 0) and saturating (V_max > 0, 0 < C <= 100 max|A|) use ``scipy.optimize.curve_fit``
    with the analytic Jacobian and tolerances 1e-12, covariance from its ``pcov``
    (``absolute_sigma=False``). Power starts from the line of ln y on ln|A|; saturating from
    V_max = max(y) and C = the smallest |A| at which y reaches 63% of max(y). The unbounded
    Levenberg-Marquardt fit is tried first (five times faster) and kept only if it ends strictly
    inside those bounds; otherwise the bounded (trust-region reflective) fit decides, and a fit
    ending on a bound is not ok. The 95% intervals use Student's t on n - k degrees of freedom.

    AICc = n ln(SSE/n) + 2K + 2K(K+1)/(n - K - 1) with K = k + 1 (the noise variance counts);
    it needs n > K + 1, else it is nan and the fit not ok. R^2 = 1 - SSE/SST on the untransformed
    y. The runs test (:func:`runs_test`) is on the residual signs ordered by |A| (ties in their
    input order), residuals within 1e-12 max|y| of zero dropped.

    Examples
    --------
    >>> f = fit_form([1.0, 2.0, 3.0, 4.0, 5.0], [3.0, 5.0, 7.0, 9.0, 11.0], "peak_velocity", "linear")
    >>> [round(e, 12) for e in f.estimates], f.r2
    ([2.0, 1.0], 1.0)
    """
    check_choice("relation", relation, RELATIONS)
    check_choice("form", form, FORMS[relation])
    A, y = _points(amplitude, y)
    return _fit(A, y, relation, form)


def _rank(fits):
    good = sorted((f for f in fits if f.ok), key=lambda f: (f.aicc, f.k))  # ties: fewer parameters
    bad = [f for f in fits if not f.ok]
    if not good:
        return bad
    best = good[0].aicc
    # a perfect fit (SSE = 0) has AICc -inf: the others are then infinitely worse
    return [replace(f, delta_aicc=0.0 if f.aicc == best else f.aicc - best if math.isfinite(best)
                    else math.inf) for f in good] + bad


def compare_forms(amplitude, y, relation, *, forms=None) -> list[FormFit]:
    """Fit several forms of ``relation`` (default all of ``FORMS[relation]``) and rank them.

    Returns the fits ordered by AICc, the ok ones first with ``delta_aicc`` = AICc - the best
    AICc (ties, such as -inf for SSE = 0, to the form with fewer parameters), then those that
    failed (``delta_aicc`` nan) in the order given. See :func:`fit_form`.
    """
    check_choice("relation", relation, RELATIONS)
    forms = FORMS[relation] if forms is None else tuple(forms)
    for form in forms:
        check_choice("form", form, FORMS[relation])
    A, y = _points(amplitude, y)
    return _rank([_fit(A, y, relation, form) for form in forms])


def _selected(forms):
    """``forms`` ("all", "paper", a list or comma string of names) -> {relation: (form, ...)}."""
    names = [str(f).strip() for f in (forms.split(",") if isinstance(forms, str) else forms)]
    valid = ("all", "paper") + tuple(dict.fromkeys(f for r in RELATIONS for f in FORMS[r]))
    if names == ["all"]:
        return dict(FORMS)
    if names == ["paper"]:
        return {r: (PAPER_FORMS[r],) for r in RELATIONS}
    if not names:
        raise ParameterError(f"forms: got none; expected one of {', '.join(map(repr, valid))}")
    for name in names:
        check_choice("forms", name, valid[2:] if len(names) > 1 else valid)
    return {r: tuple(f for f in FORMS[r] if f in names) for r in RELATIONS}


def min_rows(forms="all") -> int:
    """Usable rows :func:`fit_forms` needs for ``forms``: k + 3 for the largest k among them."""
    chosen = _selected(forms)
    return max([len(_SPECS[r, f].names) + 3 for r in RELATIONS for f in chosen[r]] or [3])


def fit_forms(table, *, forms="all", max_reversals=None) -> dict:
    """Compare the forms of both relations on a movement table.

    Parameters
    ----------
    table : pandas.DataFrame
        Columns ``amplitude``, ``peak_velocity``, ``duration`` (any consistent units) and,
        optionally, ``terminated`` and ``reversals``; the rows :func:`~.fits.usable_rows` keeps.
    forms : str or list of str
        ``"all"``, ``"paper"`` (linear and logarithmic), or form names as a list or comma
        string; a name applies to every relation that has it ("linear" to both).
    max_reversals : int, optional
        Keep only rows with at most this many reversals.

    Returns
    -------
    dict
        ``{"n": n, "peak_velocity": [...], "duration": [...]}``, each a list of
        :meth:`FormFit.to_dict` ranked by AICc (empty for a relation with no form chosen).

    Raises
    ------
    ParameterError
        An unknown form name.
    DataError
        Fewer usable rows than :func:`min_rows` (k + 3 for the largest k chosen).
    """
    chosen = _selected(forms)
    keep, n = require_rows(table, min_rows(forms), max_reversals=max_reversals,
                           purpose=" to compare forms by AICc")
    amp = np.abs(np.asarray(table["amplitude"], dtype=float)[keep])
    out: dict[str, Any] = {"n": n}
    for relation in RELATIONS:
        y = np.asarray(table[relation], dtype=float)[keep]
        fits = compare_forms(amp, y, relation, forms=chosen[relation]) if chosen[relation] else []
        out[relation] = [f.to_dict() for f in fits]
    return out


def parameter_units(relation, form, units) -> dict:
    """Units of a form's parameters from the table's ``units`` (``{"amplitude": "m", ...}``).

    >>> parameter_units("peak_velocity", "saturating", {"amplitude": "deg", "peak_velocity": "deg/s"})
    {'V_max': 'deg/s', 'C': 'deg'}
    >>> parameter_units("peak_velocity", "linear", {"amplitude": "m", "peak_velocity": "m/s"})
    {'a': '1/s', 'c': 'm/s'}
    """
    spec = _SPECS[relation, form]
    a, y = units.get("amplitude"), units.get(relation)
    out = {}
    for name, template in zip(spec.names, spec.punits, strict=True):
        if template == "1":
            out[name] = "1"
        elif a is None or y is None:
            out[name] = "?"
        elif template == "{y}/{a}" and y.startswith(a + "/"):
            out[name] = "1/" + y[len(a) + 1:]  # (m/s)/m = 1/s
        elif template == "{y}/{a}^b" and "/" in y:
            out[name] = f"({y})/{a}^b"
        else:
            out[name] = template.format(a=a, y=y)
    return out
