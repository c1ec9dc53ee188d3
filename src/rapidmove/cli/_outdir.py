"""Output folders for commands that write several files.

The check lives in :mod:`rapidmove.io.atomic` (a probe, not ``os.access``); how a folder is
written (staged, then moved into place or merged) in :mod:`rapidmove.io.staging`.
"""

from .._checks import check_int
from ..io.atomic import check_output_folder

__all__ = ["check_output_folder", "check_jobs"]


def check_jobs(jobs):
    """``--jobs``: None (all cores) or a whole number >= 1, checked before anything is written."""
    return None if jobs is None else check_int("jobs", jobs, low=1)
