"""The NLPs built in this process, kept by the structure they were built for.

Building a transfer's NLP and its IPOPT solver costs more than re-solving it; refinement rounds,
continuation, sweeps and re-plans are the same NLP with other numbers. An :class:`NlpCache` keeps
built NLPs by a key made of the key of every part that shapes the expressions (the model and law,
the transcription, the phases and their segment counts, the endpoints, the objective: see
:func:`esail_opt.ocp.nlp.structure_key`) and the expression type it is built in (SX or MX: see
:func:`esail_opt.ocp.nlp.symbolic_form`), least recently used dropped first. The solver functions
take a ``cache``; :data:`PROCESS_CACHE` is the one they use when given none. A sweep gives each
chain a cache of its own, so its numbers do not depend on what the process solved before.
"""

from __future__ import annotations

from collections import OrderedDict

DEFAULT_SIZE = 64  # structures kept (least recently used dropped first)


class NlpCache:
    """Built NLPs by structure key, with counts of builds and re-uses."""

    def __init__(self, size: int = DEFAULT_SIZE):
        if not isinstance(size, int) or size < 1:
            raise ValueError(f"NlpCache size = {size!r}; allowed: a whole number >= 1")
        self.size = size
        self._built: OrderedDict = OrderedDict()
        self.builds = 0
        self.reuses = 0

    def get(self, key: tuple, build):
        """The NLP built for ``key``, built by ``build()`` when this cache has none."""
        built = self._built.get(key)
        if built is None:
            built = build()
            self.builds += 1
            self._built[key] = built
            while len(self._built) > self.size:
                self._built.popitem(last=False)
        else:
            self.reuses += 1
            self._built.move_to_end(key)
        return built

    def __len__(self) -> int:
        return len(self._built)

    def __contains__(self, key) -> bool:
        return key in self._built

    def keys(self) -> list:
        return list(self._built)

    def latest(self):
        """The NLP most recently built or used (None when empty)."""
        return next(reversed(self._built.values())) if self._built else None

    def clear(self) -> None:
        self._built.clear()


PROCESS_CACHE = NlpCache()
"""The cache of the solves that are given no cache of their own."""
