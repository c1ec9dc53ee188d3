"""``rapidmove command`` with targets beyond what the solver handles: one line naming the flag
the user typed (not a parameter derived from it), no warning on the way."""

import pytest

from rapidmove.cli import main


@pytest.mark.filterwarnings("error::RuntimeWarning")  # an overflow on the way is a failure
@pytest.mark.parametrize("argv, message", [
    (["--amplitude", "1e300"], "--amplitude: got 1e+300; expected a non-zero number in "
                               "[-1e+20, 1e+20] m (the solver's arithmetic over- or underflows "
                               "beyond these magnitudes)"),
    (["--amplitude", "-1e21", "--pulse-duration", "0.1"], "--amplitude: got -1e+21; expected a "
                                                          "non-zero number in [-1e+20, 1e+20] m"),
    (["--amplitude", "0.03", "--peak-velocity", "1e300"],
     "--peak-velocity: got 1e+300; expected 0.0993849 to 0.405311 m/s"),
    (["--amplitude", "0.03", "--duration", "1e300"],
     "--duration: got 1e+300; expected 0.143921 to 0.84556 s"),
])
def test_an_extreme_target_is_one_line_naming_its_flag(argv, message, capsys):
    status = main(["command", *argv])
    captured = capsys.readouterr()
    assert status == 2 and captured.out == "", captured.err
    assert captured.err.count("\n") == 1 and captured.err.startswith(f"error: {message}"), \
        captured.err
