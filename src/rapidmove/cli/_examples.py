"""Examples shown at the end of each command's ``--help`` (each is a valid command line; the
tests parse every one)."""

import textwrap

from ._outputs import POLICY

__all__ = ["EXAMPLES", "epilog"]

EXAMPLES = {
    "simulate": [
        ("the documented typical movement, as JSON",
         "rapidmove simulate --pulse-amplitude 0.1 --pulse-duration 0.1 --step-amplitude 0.02 "
         "--format json"),
        ("Hill's law: the paper's Fig. 3 and the sampled trajectory",
         "rapidmove simulate --damping-law hill --plot hill.png --trajectory hill.csv"),
        ("a triphasic command (a negative value is a value)",
         "rapidmove simulate --command triphasic --brake-amplitude -0.1 --brake-duration 0.03"),
    ],
    "figure": [
        ("the paper's Fig. 2", "rapidmove figure pulse-step --out figure2.png"),
        ("any other command, as editable SVG",
         "rapidmove figure command --command triphasic --brake-amplitude -0.1 --out triphasic.svg"),
    ],
    "sweep": [
        ("100 pulse amplitudes x 3 pulse durations",
         "rapidmove sweep --pulse-amplitude 0.02:0.3:100 --pulse-duration 0.05,0.1,0.2 "
         "--out sweep.parquet"),
        ("a target-scaled family (X_p = 2 X_s)",
         "rapidmove sweep --family target-scaled --step-amplitude 0.005:0.1:20 --pulse-ratio 2 "
         "--out ts.csv"),
        ("10^7 movements on a local Dask cluster of 2 processes, into a partitioned table",
         "rapidmove sweep --pulse-amplitude 0.02:0.3:10000 --pulse-duration 0.05:0.3:1000 "
         "--cluster local:2 --out sweep/"),
        ("the same on a running scheduler; after an interruption, only the missing parts",
         "rapidmove sweep --pulse-amplitude 0.02:0.3:10000 --pulse-duration 0.05:0.3:1000 "
         "--scheduler tcp://scheduler-host:8786 --out sweep/ --resume"),
    ],
    "fit": [
        ("the paper's two fits, direct movements only", "rapidmove fit sweep.parquet --max-reversals 0"),
        ("every competing form, ranked by AICc", "rapidmove fit movements.csv --forms all --format json"),
        ("per group, with a test of equal slopes",
         "rapidmove fit movements.csv --by participant,condition"),
    ],
    "map": [
        ("the paper's plant over (d, X_s)", "rapidmove map --out map/"),
        ("the other strategy", "rapidmove map --family pulse-duration --out map-duration/"),
        ("the dimensionless map of the null model, with the forms",
         "rapidmove map --dimensionless --exponent 1 --damping 15.49 --forms --out map-null/"),
        ("a finer map on a local Dask cluster of 2 processes",
         "rapidmove map --pulse-duration 0.02:0.4:80 --step-amplitude 0:0.1:81 --cluster local:2 "
         "--out map-fine/"),
    ],
    "sensitivity": [
        ("Shapley effects from 1024 random orders", "rapidmove sensitivity --out sensitivity/"),
        ("in the power law's dimensionless groups",
         "rapidmove sensitivity --space groups --out sensitivity-groups/"),
        ("the mass fixed, the damping over 2-8",
         "rapidmove sensitivity --mass 1 --damping 2:8 --out sensitivity-b/"),
    ],
    "reproduce": [
        ("the paper end to end", "rapidmove reproduce --out rapidmove-reproduction"),
    ],
    "command": [
        ("X_p and d of a 30 mm movement peaking at 0.29 m/s",
         "rapidmove command --amplitude 0.03 --peak-velocity 0.29 --step-amplitude 0.02"),
        ("the family X_p(d) of a 30 mm movement", "rapidmove command --amplitude 0.03"),
    ],
    "segment": [
        ("an EyeLink recording, with the tracker's own saccades",
         "rapidmove segment recording.asc --pixels-per-degree 21.75 --out movements.csv "
         "--tracker-saccades tracker.csv"),
        ("a hand recording in a CSV file",
         "rapidmove segment hand.csv --position-unit m --out movements.parquet"),
    ],
    "fit-model": [
        ("every model, and one pooled plant per law",
         "rapidmove fit-model recording.asc --pixels-per-degree 21.75 --model all --pooled "
         "--out fits/"),
    ],
    "plot-main-sequence": [
        ("the paper's Fig. 1 of a movement table",
         "rapidmove plot-main-sequence movements.csv --out main-sequence.png"),
        ("a simulated table overlaid (own axes when its units differ)",
         "rapidmove plot-main-sequence movements.csv --model sweep.csv --out compare.svg"),
    ],
    "explore": [
        ("serve the explorer on a free port of 127.0.0.1 (printed when ready)",
         "rapidmove explore"),
        ("on a chosen port, and open it in the default browser", "rapidmove explore --port 8080 --open"),
    ],
}


def epilog(name, *, writes=True):
    """The text after the flags in ``rapidmove NAME --help``: examples, then the output policy."""
    lines = ["examples:"]
    for what, line in EXAMPLES.get(name, ()):
        lines += [f"  # {what}", f"  {line}"]
    if writes:
        lines += ["", *textwrap.wrap(POLICY, 92)]
    return "\n".join(lines)
