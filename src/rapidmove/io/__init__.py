"""Reading and writing files: atomic output, movement tables, recordings."""

from .atomic import atomic_output, check_output_path

__all__ = ["atomic_output", "check_output_path"]
