"""Figures. Every function takes ``ax=None``, returns the axes and never calls ``show()``."""

from .movement import plot_command, plot_movement
from .save import save_figure

__all__ = ["plot_movement", "plot_command", "save_figure"]
