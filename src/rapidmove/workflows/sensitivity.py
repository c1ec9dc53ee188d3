"""Sensitivity of the main sequence to files: sobol.csv, oat.csv, sensitivity.json and the bar chart."""

import math
from pathlib import Path

from ..io.jsonio import write_json
from ..io.tables import write_table

__all__ = ["sensitivity_to_folder", "SENSITIVITY_FILES"]

#: The files a run writes (``oat.csv`` only with ``oat=True``).
SENSITIVITY_FILES = ("sobol.csv", "oat.csv", "sensitivity.json", "sensitivity.png", "sensitivity.svg")


def sensitivity_to_folder(out, *, n=256, seed=0, ranges=None, pulse_amplitudes=None, scale="log",
                          oat=True, engine="batch", jobs=None, progress=None, criteria=None,
                          **solver_options) -> dict:
    """Run :func:`~rapidmove.analysis.sensitivity.main_sequence_sensitivity` (and
    :func:`~rapidmove.analysis.sensitivity.one_at_a_time`) and write the folder ``out``.

    Parameters
    ----------
    out : path
        The folder (created if needed, only once everything has been written).
    n, seed, ranges, pulse_amplitudes, scale, engine, jobs, progress, criteria, **solver_options
        As for :func:`~rapidmove.analysis.sensitivity.main_sequence_sensitivity`.
    oat : bool
        Also the one-at-a-time table, from the paper's baseline with the parameters fixed by
        ``ranges`` at their fixed values, each varied parameter halved and doubled.

    Returns
    -------
    dict
        The summary written to ``sensitivity.json``: the result's
        :meth:`~rapidmove.analysis.sensitivity.SensitivityResult.to_dict` and ``files``.

    Notes
    -----
    Files written, all together once everything has been computed and written (a failure leaves
    the folder as it was, see :mod:`rapidmove.io.staging`): ``sobol.csv`` (the indices table),
    ``oat.csv``, ``sensitivity.json``, ``sensitivity.png`` and ``.svg``. Files of an earlier run
    that this one does not write (``oat.csv`` with ``oat=False``) are left as they are.
    """
    from ..analysis.sensitivity import OUTPUTS, main_sequence_sensitivity, one_at_a_time
    from ..io.staging import output_folder
    from ..plots.save import save_figure
    from ..plots.sensitivity import plot_sensitivity

    out = Path(out)
    result = main_sequence_sensitivity(ranges=ranges, n=n, pulse_amplitudes=pulse_amplitudes, seed=seed,
                                       scale=scale, engine=engine, jobs=jobs, progress=progress,
                                       criteria=criteria, **solver_options)
    table = None
    if oat:
        table = one_at_a_time(baseline=result.fixed, parameters=tuple(result.ranges),
                              pulse_amplitudes=result.pulse_amplitudes, engine=engine, jobs=jobs,
                              criteria=result.criteria, **solver_options)
    fig = plot_sensitivity(result)
    summary = result.to_dict()
    files = ["sobol.csv", *(["oat.csv"] if oat else []), "sensitivity.json", "sensitivity.png",
             "sensitivity.svg"]
    summary["files"] = files
    if table is not None:
        base = table.iloc[0]
        summary["oat"] = {
            "baseline": {"n_fitted": int(base["n_fitted"]), "testable": bool(base["testable"]),
                         **{k: float(base[k]) if math.isfinite(base[k]) else None for k in OUTPUTS}},
            "factors": sorted({float(f) for f in table["factor"].iloc[1:]}),
        }
    with output_folder(out) as folder:
        write_table(result.indices, folder / "sobol.csv")
        if table is not None:
            write_table(table, folder / "oat.csv")
        for suffix in (".png", ".svg"):
            save_figure(fig, folder / f"sensitivity{suffix}")
        write_json(summary, folder / "sensitivity.json")
    return summary
