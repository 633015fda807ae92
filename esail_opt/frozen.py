"""Immutable tables: the dicts inside frozen problems and plans, which nothing may change after validation."""

from __future__ import annotations

from typing import Mapping


class FrozenDict(dict):
    """A dict that cannot be changed after it is made (the tables inside frozen problems and plans).

    It is a real ``dict`` (JSON writes it, ``==`` compares it with plain dicts), but every method
    that would change it raises TypeError; copies (``dict(d)``, :func:`copy.deepcopy`) are plain dicts.
    """

    def _refuse(self, *args, **kwargs):
        raise TypeError("this table belongs to a frozen object and cannot be changed; build a new one")

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = __ior__ = _refuse

    def __reduce__(self):
        return (FrozenDict, (dict(self),))

    def __deepcopy__(self, memo):
        import copy

        return FrozenDict({k: copy.deepcopy(v, memo) for k, v in self.items()})

    def __hash__(self) -> int:  # type: ignore[override]  # dict is unhashable; a frozen table may key a cache
        return hash(tuple(sorted((k, repr(v)) for k, v in self.items())))


def frozen(value):
    """``value`` with its dicts frozen and its lists made tuples, recursively."""
    if isinstance(value, Mapping):
        return FrozenDict({k: frozen(v) for k, v in value.items()})
    if isinstance(value, (list, tuple)):
        return tuple(frozen(v) for v in value)
    return value


def thawed(value):
    """A plain copy of ``value``: dicts and lists again (for writing TOML or JSON)."""
    if isinstance(value, Mapping):
        return {k: thawed(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [thawed(v) for v in value]
    return value
