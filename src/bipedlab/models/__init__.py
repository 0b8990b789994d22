"""The model catalogue: the bipeds of the three papers, as data; and your own, from a file.

A model of your own is a TOML or JSON file (:mod:`bipedlab.models.files`, docs/guide/adding-a-model.md):
:func:`load` reads it, checks every field and registers it by name, so that :func:`get` and a
scenario's ``model`` find it beside the catalogue; :func:`from_mapping` does the same from plain data.

>>> from bipedlab import models
>>> models.names()
['compass-gait', 'rabbit', 'tzafestas-human', 'tzafestas-small', 'yang-kneeless']
>>> models.get("tzafestas-small").n_links
5
"""

from __future__ import annotations

from functools import cache

from . import coordinates
from .compass import compass_gait, simplest_walker  # noqa: F401 - models.simplest_walker(beta)
from .description import BipedModel, Joint, Segment
from .files import base_of, from_mapping, load, register, registered, resolve, to_toml
from .rabbit import rabbit
from .tzafestas import human, small
from .yang import kneeless

__all__ = ["BipedModel", "Joint", "Segment", "get", "names", "coordinates", "load", "from_mapping",
           "register", "registered", "resolve", "base_of", "to_toml", "known"]

_CATALOGUE = {
    "tzafestas-small": small,
    "tzafestas-human": human,
    "rabbit": rabbit,
    "yang-kneeless": kneeless,
    "compass-gait": compass_gait,
}


def names() -> list[str]:
    """Names of the catalogue's models, sorted."""
    return sorted(_CATALOGUE)


def known(name) -> bool:
    """Whether ``name`` is a catalogue model or a registered one (:func:`register`, :func:`load`)."""
    from .files import _OWN

    return isinstance(name, str) and (name in _CATALOGUE or name in _OWN)


def get(name: str) -> BipedModel:
    """Return the catalogue model ``name`` (immutable, so it is shared), or the model registered
    under that name (:func:`load`, :func:`from_mapping`, :func:`register`).

    Raises
    ------
    ValueError
        For an unknown name; the message lists the known ones.
    """
    from .files import _OWN

    own = _OWN.get(name) if isinstance(name, str) else None
    if own is not None:
        return own.model
    return _catalogue_get(name)


@cache
def _catalogue_get(name: str) -> BipedModel:
    try:
        factory = _CATALOGUE[name]
    except (KeyError, TypeError):
        from .files import _OWN

        own = f" (registered: {', '.join(_OWN)})" if _OWN else ""
        raise ValueError(f"unknown model {name!r}; known models: {', '.join(names())}{own}") from None
    return factory()
