"""Analysis of movement tables: the main-sequence fits."""

from .fits import LineFit, fit_line, fit_main_sequence

__all__ = ["LineFit", "fit_line", "fit_main_sequence"]
