"""The damping laws as the model layer names them: :mod:`rapidmove.laws` holds them, one
module per law; this module only re-exports its registry under the model's names."""

from ..laws import DEFAULT_LAW, LAWS, LawSpec, check_law, law_parameters

__all__ = ["DampingLaw", "LAWS", "DEFAULT_LAW", "law_parameters", "check_law"]

#: A damping law (:class:`rapidmove.laws.LawSpec`).
DampingLaw = LawSpec
