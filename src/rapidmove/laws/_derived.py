"""Tables derived from the registered laws, kept current when a law is registered."""

from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Generic, TypeVar, overload

__all__ = ["LawDerived", "LawNames", "registry_version", "registry_changed"]

V = TypeVar("V")
_version = [0]


def registry_version() -> int:
    """A number that changes whenever a law is registered or removed.

    Returns
    -------
    int
        The registry's version: tables derived from the laws are made again when it changes.
    """
    return _version[0]


def registry_changed() -> None:
    """Say that a law was registered: derived tables are made again when next read."""
    _version[0] += 1


class LawDerived(Mapping[str, V], Generic[V]):
    """A read-only mapping made from the registered laws, made again after a law is
    registered (e.g. the parameter table, which lists every law's parameters).

    Parameters
    ----------
    make : callable
        ``make()`` returns the mapping from the laws of :data:`rapidmove.laws.LAWS` now.
    """

    def __init__(self, make: Callable[[], Mapping[str, V]]) -> None:
        self._make = make
        self._version = -1
        self._table: dict[str, V] = {}

    def _current(self) -> dict[str, V]:
        version = registry_version()  # before make(): a law registered meanwhile makes it again
        if self._version != version:
            self._table = dict(self._make())
            self._version = version
        return self._table

    def __getitem__(self, key: str) -> V:
        return self._current()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._current())

    def __len__(self) -> int:
        return len(self._current())

    def __repr__(self) -> str:
        return repr(self._current())


class LawNames(Sequence[str]):
    """A read-only sequence of names made from the registered laws, made again after a law is
    registered (e.g. the models ``fit-model`` accepts: every law, then the kinematic rivals).
    Compares equal to the tuple of its names.

    Parameters
    ----------
    make : callable
        ``make()`` returns the names from the laws of :data:`rapidmove.laws.LAWS` now.
    """

    def __init__(self, make: Callable[[], Sequence[str]]) -> None:
        self._table: LawDerived[None] = LawDerived(lambda: dict.fromkeys(make()))

    @overload
    def __getitem__(self, i: int) -> str: ...

    @overload
    def __getitem__(self, i: slice) -> Sequence[str]: ...

    def __getitem__(self, i: int | slice) -> str | Sequence[str]:
        return tuple(self._table)[i]

    def __len__(self) -> int:
        return len(self._table)

    def __contains__(self, name: object) -> bool:
        return name in self._table

    def __eq__(self, other: object) -> bool:
        return tuple(self) == (tuple(other) if isinstance(other, (tuple, LawNames)) else other)

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __repr__(self) -> str:
        return repr(tuple(self))
