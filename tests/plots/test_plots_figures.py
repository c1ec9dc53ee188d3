"""Figures that explain themselves: units on every axis, legends clear of the data, the
scenario and the fitted equation in the figure, the criterion on the colour bar, editable SVG
text and a colour-blind-safe palette.

The checks here are independent of :mod:`rapidmove.plots.legend`: they measure the drawn
figure (matplotlib's bounding boxes and transforms) after the layout has run.
"""

import io
import re

import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_hex
from scipy import stats

from rapidmove import Plant, PulseStep, Triphasic, simulate
from rapidmove.plots import plot_command, plot_movement, save_figure
from rapidmove.plots.claims import plot_profiles
from rapidmove.plots.main_sequence import plot_main_sequence
from rapidmove.plots.map import plot_map
from rapidmove.plots.relations import plot_duration, plot_peak_velocity
from rapidmove.plots.style import PALETTE

# ---------------------------------------------------------------------------- test data


def sweep_like(n=17, *, vary="pulse_amplitude", seed=0):
    """A movement table shaped like a sweep's: one command parameter varied, the rest fixed;
    peak velocity linear and duration logarithmic in amplitude, plus a little noise."""
    rng = np.random.default_rng(seed)
    amp = np.linspace(0.005, 0.04, n)
    table = pd.DataFrame({
        "mass": 1.0, "damping": 4.0, "stiffness": 60.0, "exponent": 0.2,
        "pulse_amplitude": 0.1, "pulse_duration": 0.1, "step_amplitude": 0.02,
        "threshold": 0.005,
        "amplitude": amp,
        "peak_velocity": 9.0 * amp + 0.017 + rng.normal(0, 2e-3, n),
        "duration": 0.024 * np.log(amp) + 0.28 + rng.normal(0, 1e-3, n),
        "reversals": 0, "terminated": True, "status": "terminated",
    })
    table[vary] = np.linspace(0.045, 0.115, n) if vary == "pulse_amplitude" else np.linspace(0.03, 0.13, n)
    return table


def fit_of(table, y, transform):
    """The fit dict the plots take, from scipy (the independent reference)."""
    x = transform(np.abs(table["amplitude"].to_numpy()))
    r = stats.linregress(x, table[y].to_numpy())
    return {"slope": r.slope, "intercept": r.intercept, "slope_stderr": r.stderr,
            "intercept_stderr": r.intercept_stderr, "r2": r.rvalue ** 2, "n": len(x)}


def eye_like(n=150, seed=1):
    rng = np.random.default_rng(seed)
    amp = rng.uniform(0.3, 15.0, n)
    table = pd.DataFrame({"amplitude": amp, "peak_velocity": 25 * amp + 75 + rng.normal(0, 30, n),
                          "duration": 0.014 * np.log(amp) + 0.018 + rng.normal(0, 0.004, n),
                          "reversals": 0, "terminated": True})
    table.attrs["units"] = {"amplitude": "deg", "peak_velocity": "deg/s", "duration": "s"}
    return table


def cells(*, form=True):
    d = np.linspace(0.02, 0.4, 8)
    xs = np.linspace(0.0, 0.1, 9)
    rows = []
    for i, x in enumerate(xs):
        for j, dd in enumerate(d):
            testable = i < 6
            r2 = 1.0 - 0.12 * i / 5 - 0.01 * j
            rows.append({"pulse_duration": dd, "step_amplitude": x, "n_direct": 0 if i == 8 else 20,
                         "testable": testable, "linear_r2": r2 if testable else np.nan,
                         "log_r2": (r2 - 0.02) if testable else np.nan,
                         "form_holds": bool(testable and j % 2)})
    table = pd.DataFrame(rows)
    return table if form else table.drop(columns="form_holds")


@pytest.fixture(scope="module")
def typical():
    return simulate(PulseStep(0.1, 0.1, 0.02), Plant(), sample_interval=0.001)


def figures(typical):
    """name -> Figure, one of each kind the package draws."""
    amp = sweep_like()
    dur = sweep_like(vary="pulse_duration")
    measured = eye_like()
    model = sweep_like(30)
    model.attrs["units"] = {"amplitude": "m", "peak_velocity": "m/s", "duration": "s"}
    same = eye_like(seed=2)
    hill = simulate(PulseStep(0.1, 0.1, 0.02), Plant(damping_law="hill"), sample_interval=0.001)
    return {
        "figure2": plot_command(PulseStep(0.1, 0.1, 0.02)).figure,
        "figure2-triphasic": plot_command(Triphasic(0.1, 0.1, -0.1, 0.03, 0.02)).figure,
        "figure3": plot_movement(typical).figure,
        "figure4": plot_peak_velocity(amp, fit_of(amp, "peak_velocity", lambda a: a)).figure,
        "figure5": plot_duration(amp, fit_of(amp, "duration", np.log)).figure,
        "strategy-duration-figure5": plot_duration(dur, fit_of(dur, "duration", np.log)).figure,
        "main-sequence-own-axes": plot_main_sequence(measured, model=model),
        "main-sequence-same-axes": plot_main_sequence(measured, model=same),
        "map": plot_map(cells(), "linear_r2", boundary=0.023).figure,
        "profiles": plot_profiles([typical, hill], labels=["power", "hill"]),
        "claims-figure4": claims_grid(),
        "claims-time-to-peak": time_to_peak(),
    }


def time_to_peak():
    """Two models under two families: the ratio of one rising, of the other falling."""
    from rapidmove.plots.claims import plot_time_to_peak

    amp = np.geomspace(0.002, 0.2, 12)
    rows = [pd.DataFrame({"model": model, "family": family, "terminated": True,
                          "primary_amplitude": amp,
                          "primary_time_to_peak_fraction": base + slope * np.log10(amp / 0.002)})
            for model, base, slope in (("paper", 0.5, 0.1), ("rival", 0.4, -0.05))
            for family in ("pulse-amplitude", "landing-pulse-amplitude")]
    return plot_time_to_peak(pd.concat(rows, ignore_index=True))


def claims_grid():
    from rapidmove.analysis.claims import ranked_forms
    from rapidmove.plots.claims import plot_family_grid

    rows = []
    for model in ("paper", "rival"):
        for family, vary in (("pulse-amplitude", "pulse_amplitude"),
                             ("pulse-duration", "pulse_duration")):
            rows.append(sweep_like(vary=vary, seed=len(rows)).assign(model=model, family=family))
    movements = pd.concat(rows, ignore_index=True)
    fits = {key: ranked_forms(g) for key, g in movements.groupby(["model", "family"], sort=False)}
    return plot_family_grid(movements, fits, "peak_velocity")


@pytest.fixture(scope="module")
def drawn(typical):
    out = figures(typical)
    for fig in out.values():
        fig.draw_without_rendering()  # the layout, as a save runs it
    return out


# ---------------------------------------------------------------------------- units

#: A unit at the end of a label: "(m/s)", "[m]", "(1)" for a pure number.
_UNIT = re.compile(r"(\([^()]*(\([^()]*\)[^()]*)*\)|\[[^\]]+\])\s*$")


def axis_labels(fig):
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            if label:
                yield label


def test_every_axis_label_has_a_unit(drawn):
    for name, fig in drawn.items():
        labels = list(axis_labels(fig))
        assert labels, name
        for label in labels:
            assert _UNIT.search(label), f"{name}: axis label {label!r} has no unit"


def test_the_unit_check_catches_a_label_without_one():
    assert not _UNIT.search("time")
    assert not _UNIT.search("duration (s) of the movement")
    assert _UNIT.search("peak velocity $V_m$ (m/s)") and _UNIT.search("R^2 (1)")


def test_figure3_gives_the_termination_in_metres_like_its_axis(drawn, typical):
    fig = drawn["figure3"]
    texts = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    termination = [t for t in texts if t.startswith("termination:")]
    assert termination and "mm" not in termination[0]
    assert f"{typical.termination_position:.4f} m" in termination[0]
    assert any(t == "termination threshold 0.005 m/s" for t in texts), texts


# ---------------------------------------------------------------------------- legends


def _dense(xy, step=1.0):
    out = [xy[:1]]
    for a, b in zip(xy[:-1], xy[1:], strict=True):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / step)))
        out.append(a + (b - a) * np.linspace(0, 1, n + 1)[1:, None])
    return np.vstack(out)


def drawn_points(ax):
    """Display coordinates of what ``ax`` draws: lines sampled every pixel, markers."""
    pts = []
    for line in ax.lines:
        if not line.get_visible():
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy) == 0:
            continue
        pts.append(_dense(xy) if line.get_linestyle() not in ("None", "none", "") else xy)
    for coll in ax.collections:
        offsets = np.asarray(coll.get_offsets(), float)
        if len(offsets):
            pts.append(coll.get_offset_transform().transform(offsets))
    return np.vstack(pts) if pts else np.empty((0, 2))


def legends(fig):
    for ax in fig.axes:
        if ax.get_legend() is not None and ax.get_legend().get_visible():
            yield ax.get_legend()
    yield from fig.legends


def covered(fig):
    """(legend text, number of data points under it) for every legend covering data."""
    bad = []
    for legend in legends(fig):
        box = legend.get_window_extent()
        for ax in fig.axes:
            pts = drawn_points(ax)
            inside = ((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1)
                      & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1))
            if inside.any():
                bad.append((legend.get_texts()[0].get_text(), int(inside.sum())))
    return bad


def test_no_legend_covers_data(drawn):
    for name, fig in drawn.items():
        assert covered(fig) == [], name


def test_the_overlap_check_sees_a_legend_over_data():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    x = np.linspace(0, 1, 50)
    ax.plot(x, np.ones_like(x) * 0.9, label="a line along the top")
    ax.plot(x, x, "o", label="points")
    ax.legend(loc="upper left")
    fig.draw_without_rendering()
    assert covered(fig)


def test_legends_of_twin_axes_avoid_the_twins_data(typical):
    """Fig. 3 drawn into given axes: the legend lands inside, clear of the speed curve too."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = plot_movement(typical, fig.add_subplot())
    fig.draw_without_rendering()
    assert ax.get_legend() is not None
    assert covered(fig) == []


# ---------------------------------------------------------------------------- what is shown


def titles(fig):
    out = [ax.get_title() for ax in fig.axes]
    return "\n".join(out + ([fig._suptitle.get_text()] if fig._suptitle else []))


def test_figures_4_5_name_the_strategy_the_range_and_the_fixed_parameters(drawn):
    t4 = titles(drawn["figure4"])
    assert "speed-sensitive" in t4 and "$X_p$ = 0.045 to 0.115 m (17 values)" in t4
    assert "$d$ = 0.1 s" in t4 and "$X_s$ = 0.02 m" in t4 and "k = 60 N/m" in t4
    t5 = titles(drawn["strategy-duration-figure5"])
    assert "speed-insensitive" in t5 and "$d$ = 0.03 to 0.13 s (17 values)" in t5
    assert "$X_p$ = 0.1 m" in t5
    assert t4 != titles(drawn["strategy-duration-figure5"].axes[0].figure)


def test_fits_carry_their_equation_against_scipy(drawn):
    table = sweep_like()
    ref = stats.linregress(table["amplitude"], table["peak_velocity"])
    texts = [t.get_text() for t in drawn["figure4"].axes[0].get_legend().get_texts()]
    fit = next(t for t in texts if "linear fit" in t)
    assert f"({ref.slope:.4g} ± {ref.stderr:.2g}) 1/s · |A|" in fit
    assert f"({ref.intercept:.4g} ± {ref.intercept_stderr:.2g}) m/s" in fit
    assert f"$R^2$ = {ref.rvalue ** 2:.4f}" in fit
    ref = stats.linregress(np.log(table["amplitude"]), table["duration"])
    texts = [t.get_text() for t in drawn["figure5"].axes[0].get_legend().get_texts()]
    fit = next(t for t in texts if "logarithmic fit" in t)
    assert f"({ref.slope:.4g} ± {ref.stderr:.2g}) s · ln(|A| / 1 m)" in fit


def test_main_sequence_legend_gives_equations_in_the_tables_units(drawn):
    texts = [t.get_text() for ax in drawn["main-sequence-own-axes"].axes if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    assert any("deg/s" in t and "1/s · |A|" in t for t in texts), texts
    assert any("ln(|A| / 1 deg)" in t for t in texts) and any("ln(|A| / 1 m)" in t for t in texts)


def test_map_marks_the_criterion_and_hides_no_value(drawn):
    fig = drawn["map"]
    ax, bar = fig.axes[0], fig.axes[1]
    mesh = ax.collections[-1]
    assert mesh.norm.boundaries[0] <= 0.0 and mesh.norm.boundaries[-1] == 1.0
    ticks = [t.get_text() for t in bar.get_yticklabels()]
    assert "0.95 criterion" in ticks
    key = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any("both relations hold" in k for k in key)
    assert any("no direct movement" in k for k in key)  # the hatched cells are explained
    assert any("paper's forms" in k for k in key)


def test_claims_grid_names_each_familys_range_and_the_fitted_equations(drawn):
    fig = drawn["claims-figure4"]
    heads = [ax.get_title() for ax in fig.axes[:2]]
    assert "$X_p$ = 0.045 to 0.115 m (17 values)" in heads[0] and "$d$ = 0.1 s" in heads[0]
    assert "$d$ = 0.03 to 0.13 s (17 values)" in heads[1]
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(t.startswith("paper (linear): V = ") for t in texts), texts


def test_map_without_grey_cells_has_no_grey_key():
    full = cells()
    full["testable"] = True
    full["linear_r2"] = full["linear_r2"].fillna(0.99)
    full["log_r2"] = full["log_r2"].fillna(0.99)
    fig = plot_map(full, "linear_r2").figure
    key = [t.get_text() for t in fig.legends[0].get_texts()]
    assert not any("not testable" in k for k in key), key


def test_map_dots_have_an_edge_that_shows_on_light_and_dark_cells(drawn):
    dots = [line for line in drawn["map"].axes[0].lines if line.get_marker() == "o"]
    assert dots
    for line in dots:
        assert to_hex(line.get_markeredgecolor()) == "#000000"


# ---------------------------------------------------------------------------- SVG and colours


def test_svg_text_stays_text(typical, tmp_path):
    path = tmp_path / "f.svg"
    save_figure(plot_movement(typical).figure, path)
    svg = path.read_text()
    assert "<text" in svg and "Simulated movement" in svg
    assert "DejaVuSans-" not in svg, "glyphs drawn as paths"


def test_the_svg_check_sees_text_as_paths(typical):
    import matplotlib

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "path"}):
        plot_movement(typical).figure.savefig(buf, format="svg")
    assert "DejaVuSans-" in buf.getvalue()


_NEUTRAL = {"#000000", "#ffffff"}


def _neutral(colour):
    r, g, b = (int(colour[i:i + 2], 16) for i in (1, 3, 5))
    return r == g == b  # black, white and greys


def test_colours_are_okabe_ito_or_grey(drawn):
    palette = {c.lower() for c in PALETTE} | _NEUTRAL
    for name, fig in drawn.items():
        for ax in fig.axes:
            for line in ax.lines:
                colour = to_hex(line.get_color())
                assert colour in palette or _neutral(colour), (name, line.get_label(), colour)


def test_time_to_peak_draws_each_model_beside_people_and_minimum_jerk(drawn):
    """One panel per family, a line per model with its points, the minimum-jerk 0.5 and the
    human ranges shaded at the quoted percentiles."""
    from rapidmove.analysis.profiles import HUMAN_TIME_TO_PEAK

    fig = drawn["claims-time-to-peak"]
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 2
    for ax in axes:
        lines = {line.get_label(): line for line in ax.get_lines()}
        assert {"paper", "rival"} <= set(lines)
        np.testing.assert_allclose(lines["paper"].get_ydata()[[0, -1]], [0.5, 0.7])
        assert any(line.get_ydata()[0] == 0.5 and line.get_linestyle() == "--"
                   for line in ax.get_lines())
        spans = sorted(p.get_extents().height for p in ax.patches)
        assert len(ax.patches) == len(HUMAN_TIME_TO_PEAK) and all(h > 0 for h in spans)
    texts = [t.get_text() for t in axes[-1].get_legend().get_texts()]
    assert any("minimum jerk" in t for t in texts)
    assert all(h["label"] in texts for h in HUMAN_TIME_TO_PEAK.values())


def test_a_landing_familys_scenario_names_what_is_solved():
    """A landing family's table: the solved parameter varies per plant (and is NaN where a
    target is unreachable), so the caption says it is solved instead of giving its range."""
    from rapidmove.plots.style import scenario_text

    table = pd.DataFrame({"family": "landing-pulse-duration", "pulse_amplitude": 0.2,
                          "pulse_duration": [0.02, 0.05, np.nan],
                          "step_amplitude": [0.01, 0.05, 0.3]})
    text = scenario_text(table)
    assert text == "$X_s$ = 0.01 to 0.3 m (3 values); $d$ solved to land on $X_s$, $X_p$ = 0.2 m"
    assert "nan" not in scenario_text(table.drop(columns="family"))
