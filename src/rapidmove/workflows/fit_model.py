"""Models fitted to the movements of a recording, to files: the job behind
``rapidmove fit-model``.

    recording --> segment (or a movement table) --> windows --> per movement: each model
              --> [pooled plant per law] --> fits table, summary.json, figures

Per movement and model (:mod:`rapidmove.inference.compare`): the plant model of each damping
law asked for (pulse-step, onset, start and the plant per unit mass, :func:`fit_plant`) and
the kinematic rivals (minimum jerk, delta-lognormal, :func:`fit_kinematic`), all on the same
samples (:mod:`rapidmove.inference.windows`), so that AICc and RMS errors compare. With
``pooled`` also one plant per law for the whole recording (:func:`fit_pooled`).
"""

import ctypes
import math
import os
import signal
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..distributed.run import run_items
from ..errors import ParameterError
from ..inference import PLANT_LAWS, PLANT_NAMES, fit_plant, fit_pooled, movement_windows
from ..inference.compare import MODELS, compare_models, fit_window, pooled_rows, row_units
from ..inference.leastsq import aicc
from ..inference.plant_model import PLANT_UNITS
from ..io.jsonio import write_json
from ..io.staging import output_folder
from ..laws import LawNames
from ..model import Plant
from ..plots.fit_model import plot_fit_samples, plot_parameters
from ..plots.save import save_formats
from ..recordings import SegmentOptions, segment
from ..recordings.frames import prepare_frames
from ..recordings.tables import write_movement_table

if TYPE_CHECKING:
    import distributed
    import pandas as pd

    from ..inference.pooled import PooledFit
    from ..inference.windows import MovementWindow
    from ..recordings.recording import Recording
    from ..recordings.segment import SegmentOptions

#: ``progress(done, total)``
_Progress = Callable[[int, int], object]

__all__ = ["MODEL_CHOICES", "resolve_models", "ModelFits", "fit_models", "fit_model_to_folder",
           "sample_windows"]

#: What ``--model`` accepts: a model of :data:`rapidmove.inference.compare.MODELS`, or all.
MODEL_CHOICES = LawNames(lambda: (*MODELS, "all"))
#: Movements drawn in the figure of measured against fitted movements.
DEFAULT_SAMPLE = 6


def resolve_models(model: str | Sequence[str]) -> tuple[str, ...]:
    """The models of ``model`` (a name of :data:`MODEL_CHOICES`, or a sequence of them).

    Parameters
    ----------
    model : str or sequence of str
        Names of :data:`MODEL_CHOICES`; ``all`` stands for every model of
        :data:`rapidmove.inference.compare.MODELS`.

    Returns
    -------
    tuple of str
        The models, each once, in the order given (``all`` expanded in place).
    """
    names = [model] if isinstance(model, str) else list(model)
    out: list[str] = []
    for name in names:
        if name not in MODEL_CHOICES:
            raise ParameterError(f"model: got {name!r}; expected one of "
                                 f"{', '.join(map(repr, MODEL_CHOICES))}")
        out.extend(MODELS if name == "all" else [name])
    return tuple(dict.fromkeys(out))


@dataclass(frozen=True)
class ModelFits:
    """What :func:`fit_models` found.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per movement and model (:func:`rapidmove.inference.compare.fit_row`; pooled
        fits as models ``pooled-<law>``), units in ``attrs["units"]``.
    summary : dict
        The comparison of the models, the pooled plants, what was skipped (JSON-ready).
    windows : list of MovementWindow
    movements : pandas.DataFrame
        The movement table used (segmented here unless given).
    pooled : dict
        Law -> PooledFit.
    """

    table: "pd.DataFrame"
    summary: dict[str, Any]
    windows: "list[MovementWindow]"
    movements: "pd.DataFrame"
    pooled: "dict[str, PooledFit]" = field(default_factory=dict)


def _worker_init(parent_pid: int) -> None:
    """In each worker: the default SIGTERM (the parent's handler is inherited by fork), no
    Ctrl-C (the parent handles it), and death with the parent (Linux)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM, 0, 0, 0)  # PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover - no prctl
            pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)


def _fit_chunk(args: tuple[Any, ...]) -> list[list[dict[str, Any]]]:
    windows, models, profile = args
    return [fit_window(w, models, profile=profile) for w in windows]


def _start_chunk(args: tuple[Any, ...]) -> list[Any]:
    """The commands of some windows with the pooled fit's start plant held."""
    windows, law, start = args
    plant = Plant(1.0, **dict(zip(PLANT_NAMES[law], start, strict=True)), damping_law=law)
    return [fit_plant(w.t, w.x, plant=plant, profile=False).estimates for w in windows]


def _map(func: Callable[[tuple[Any, ...]], list[Any]], items: Sequence[Any],
         extra: tuple[Any, ...], *, jobs: int | None, progress: _Progress | None,
         client: "distributed.Client | None" = None) -> list[Any]:
    """``func((chunk, *extra))`` over chunks of ``items``, its results in order: in this
    process, in ``jobs`` worker processes (each compiles or loads the kernels once; the
    results do not depend on ``jobs``), or on ``client``'s cluster, an item a task."""
    if client is not None:
        # an item a task: a movement's fits take 0.6 s of CPU (the power law alone, no
        # profile) to 13 s (every model, profile), a task's round trip ~17 ms
        # (docs/guide/cluster.md); small tasks keep the workers evenly loaded
        fitted = run_items(func, [([item], *extra) for item in items], client=client,
                           progress=progress)
        return [r for chunk in fitted for r in chunk]
    workers = min(jobs or os.cpu_count() or 1, len(items))
    total = len(items)
    if workers <= 1:
        out = []
        for i, item in enumerate(items):
            out.extend(func(([item], *extra)))
            if progress is not None:
                progress(i + 1, total)
        return out
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # small chunks keep the workers evenly loaded; their order is restored below
    size = max(1, min(8, total // (4 * workers)))
    chunks = [items[i:i + size] for i in range(0, total, size)]
    results: list[list[Any]] = [[] for _ in chunks]
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                               initargs=(os.getpid(),))
    try:
        futures = {pool.submit(func, (c, *extra)): i for i, c in enumerate(chunks)}
        done = 0
        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
            done += len(chunks[futures[fut]])
            if progress is not None:
                progress(done, total)
    except BaseException:
        processes = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            proc.terminate()
        for proc in processes:
            proc.join(timeout=5)
        raise
    pool.shutdown(wait=True)
    return [r for chunk in results for r in chunk]


def fit_models(recording: "Recording", movements: "pd.DataFrame | None" = None, *,
               models: str | Sequence[str] = "all", pooled: bool = False,
               segment_options: "SegmentOptions | None" = None, profile: bool = True,
               jobs: int | None = None, progress: _Progress | None = None,
               pooled_progress: _Progress | None = None,
               client: "distributed.Client | None" = None) -> ModelFits:
    """Fit the models to every terminated movement of a recording.

    Parameters
    ----------
    recording : Recording
        Times in s, positions in ``recording.position_unit`` (kept: see
        :mod:`rapidmove.inference.plant_model` for the plant's parameters in that unit).
    movements : pandas.DataFrame, optional
        Its movement table (``rapidmove segment``); default: segmented here with
        ``segment_options`` (default :meth:`SegmentOptions.for_unit` of the unit).
    models : str or sequence of str, optional
        Of :data:`MODEL_CHOICES`; default all.
    pooled : bool, optional
        Also fit one plant per damping law among ``models`` to all the movements.
    segment_options : SegmentOptions, optional
        How to segment the recording when ``movements`` is not given (default
        :meth:`SegmentOptions.for_unit` of its position unit); ignored with ``movements``.
    profile : bool, optional
        Profile-likelihood intervals of the exponent (power laws); default True.
    jobs : int, optional
        Worker processes for the per-movement fits (default: all cores); not used with
        ``client``.
    progress, pooled_progress : callable, optional
        ``progress(done, total)`` over the movements, of the fits and of the pooled fits'
        command starts (each law's).
    client : distributed.Client, optional
        Fit on its cluster, each movement's fits (and each pooled fit's command start) one
        task; the pooled fits themselves run here. The same fits as without it.

    Returns
    -------
    ModelFits
    """
    import pandas as pd

    names = resolve_models(models)
    laws = [m for m in names if m in PLANT_LAWS]
    if pooled and not laws:
        raise ParameterError(f"pooled: got True with models {', '.join(names)}; expected a plant "
                             f"model ({', '.join(PLANT_LAWS)}) among them")
    given = movements is not None
    options = segment_options or SegmentOptions.for_unit(recording.position_unit)
    if movements is None:
        movements = segment(recording, options)
    # the samples the segmentation saw: stale edge frames dropped, no gap bridged
    frames = prepare_frames(recording, gap_factor=options.gap_factor)
    windows, skipped = movement_windows(frames.recording, movements, runs=frames.runs)
    if not windows:
        raise _no_window(recording, movements, skipped, given)
    rows = _map(_fit_chunk, windows, (names, profile), jobs=jobs, progress=progress,
                client=client)
    table = pd.DataFrame([r for group in rows for r in group])
    fits = {}
    summary_pooled = {}
    if pooled:
        extra = []
        for law in laws:
            own = table[table["model"] == law]
            good = own[own["converged"] & np.isfinite(own["aicc"])]
            use = [w for w in windows if w.segment in set(good["segment"])]
            if not use:
                raise ParameterError(f"pooled: no movement has a converged {law} fit to start "
                                     "the pooled fit from")
            # the plant starts at the median of the single fits', the commands (in parallel)
            # with it held
            start = [float(good[n].median()) for n in PLANT_NAMES[law]]
            commands = _map(_start_chunk, use, (law, start), jobs=jobs, progress=pooled_progress,
                            client=client)
            fit = fit_pooled([(w.t, w.x) for w in use], law, plant=start, commands=commands)
            fits[law] = fit
            extra.extend(pooled_rows(use, fit))
            summary_pooled[law] = _pooled_summary(fit, good, use)
        table = pd.concat([table, pd.DataFrame(extra)], ignore_index=True)
    table.attrs["units"] = row_units(table.columns, recording.position_unit)
    reasons: dict[str, int] = {}
    for why in skipped.values():
        reasons[why] = reasons.get(why, 0) + 1
    summary = {
        "source": recording.source, "position_unit": recording.position_unit,
        "models": list(names), "movements": int(len(movements)), "fitted": len(windows),
        "skipped": reasons, "profile_of_exponent": bool(profile),
        "comparison": compare_models(table, names),
        "pooled": summary_pooled,
        "notes": [
            "positions in the recording's unit u; plant parameters per unit mass (m = 1: "
            "those in newtons divided by the mass): " + ", ".join(
                f"{n} in {PLANT_UNITS[n]}" for n in dict.fromkeys(
                    n for law in laws for n in PLANT_NAMES[law])),
            "AICc and RMS errors of every model on the same samples of each movement; "
            "velocity_rms against numpy.gradient of the samples",
        ],
    }
    return ModelFits(table, summary, windows, movements, fits)


def _pooled_summary(fit: "PooledFit", single: "pd.DataFrame",
                    windows: "list[MovementWindow]") -> dict[str, Any]:
    """The pooled fit's plant and how it compares with a plant per movement (same samples)."""
    out = fit.to_dict()
    rss = float(single["rss"].sum())
    n = int(single["n"].sum())
    k = int(single["k"].sum())
    if n == fit.n and n > k + 1:
        out["versus_plant_per_movement"] = {
            "aicc_pooled": fit.aicc, "aicc_per_movement": aicc(rss, n, k),
            "k_pooled": fit.k, "k_per_movement": k, "rss_pooled": fit.rss,
            "rss_per_movement": rss,
            "note": "AICc over all samples with one noise variance: lower is better"}
    return out


def sample_windows(windows: "Sequence[MovementWindow]",
                   size: int = DEFAULT_SAMPLE) -> "list[MovementWindow]":
    """Up to ``size`` windows spread evenly over the movements' amplitudes (deterministic).

    Parameters
    ----------
    windows : sequence of MovementWindow
        The windows to draw from.
    size : int
        How many at most (all of them when there are no more).

    Returns
    -------
    list of MovementWindow
        The windows of the movements at ``size`` evenly spaced ranks of the absolute
        amplitude (a NaN amplitude ranks as 0), from the smallest to the largest.
    """
    if len(windows) <= size:
        return list(windows)
    order = np.argsort([abs(w.amplitude) if math.isfinite(w.amplitude) else 0.0 for w in windows],
                       kind="stable")
    picks = np.unique(np.round(np.linspace(0, len(windows) - 1, size)).astype(int))
    return [windows[i] for i in order[picks]]


def _no_window(recording: "Recording", movements: "pd.DataFrame", skipped: dict[int, str],
               given: bool) -> ParameterError:
    """The error for movements none of which can be fitted: where they came from (the table's
    file, or the recording segmented here) and why each was left out."""
    from collections import Counter

    n = len(movements)
    why = ", ".join(f"{k} {reason}" for reason, k in Counter(skipped.values()).items())
    if given:
        source = movements.attrs.get("source")
        head = f"movements: {source}: got" if source else "movements: got"
    else:
        head = f"{recording.source or 'recording'}: segmenting it found"
    found = f"{n} movement{'' if n == 1 else 's'}" + (f", none with a window to fit: {why}"
                                                     if n else "")
    return ParameterError(f"{head} {found}; expected at least one terminated movement with "
                          "enough samples")


def fit_model_to_folder(out: str | os.PathLike[str], recording: "Recording",
                        movements: "pd.DataFrame | None" = None, *, sample: int = DEFAULT_SAMPLE,
                        **options: Any) -> ModelFits:
    """Run :func:`fit_models` and write into the folder ``out``: ``fits.csv`` (with
    ``fits.units.json``), ``movements.csv`` (the movement table used, with its units),
    ``summary.json``, ``fit-samples.png``/``.svg`` (measured against fitted position and
    velocity of ``sample`` movements) and ``fit-parameters.png``/``.svg`` (the fitted
    parameters against amplitude). Return the :class:`ModelFits`.

    The folder is written all at once when everything succeeded (see
    :mod:`rapidmove.io.staging`); a failure leaves it as it was.

    Parameters
    ----------
    out : str or Path
        The output folder.
    recording : Recording
        As for :func:`fit_models`.
    movements : pandas.DataFrame, optional
        As for :func:`fit_models`.
    sample : int
        Movements drawn in ``fit-samples`` (:func:`sample_windows`).
    **options
        ``models``, ``pooled``, ``segment_options``, ``profile``, ``jobs``, ``progress``,
        ``pooled_progress``, ``client``: as for :func:`fit_models`.

    Returns
    -------
    ModelFits
        What :func:`fit_models` found.
    """
    result = fit_models(recording, movements, **options)
    unit = recording.position_unit
    picked = sample_windows(result.windows, sample)
    with output_folder(Path(out)) as folder:
        write_movement_table(result.table, folder / "fits.csv")
        write_movement_table(result.movements, folder / "movements.csv")
        write_json(result.summary, folder / "summary.json")
        fig = plot_fit_samples(picked, result.table, unit=unit)
        save_formats(fig, folder / "fit-samples")
        fig = plot_parameters(result.table, unit=unit)
        save_formats(fig, folder / "fit-parameters")
    return result
