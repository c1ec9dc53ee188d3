"""Small helpers for the text the command line prints."""

__all__ = ["count"]


def count(n, noun, plural=None) -> str:
    """``n`` and ``noun``, the noun plural unless n is 1.

    Examples
    --------
    >>> count(1, "movement"), count(3, "run"), count(0, "sample"), count(2, "analysis", "analyses")
    ('1 movement', '3 runs', '0 samples', '2 analyses')
    """
    return f"{n} {noun if n == 1 else (plural or noun + 's')}"
