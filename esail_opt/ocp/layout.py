"""A named layout of an NLP: its decision variables, parameters and constraint blocks, by name.

Collocation NLPs are long flat vectors; writing their layout by hand in the places that build,
initialize and read them invites index arithmetic that disagrees. A :class:`NlpLayout` is the one
description: each block is added once with its name and shape (variables, parameters) or its
expression and bounds (constraints), and afterwards values are packed and unpacked by name
(:meth:`NlpLayout.pack`, :meth:`NlpLayout.unpack`). Matrices are stored column by column (as
CasADi's ``vec``), so a block of shape (rows, cols) reads back as the same matrix.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Block:
    name: str
    start: int
    shape: tuple[int, int]

    @property
    def size(self) -> int:
        return self.shape[0] * self.shape[1]

    @property
    def slice(self) -> slice:
        return slice(self.start, self.start + self.size)


class NlpLayout:
    """Blocks of one vector (decision variables, parameters or constraints) by name, in the order added."""

    def __init__(self, prefix: str = "w", symbolic: Any = ca.SX):
        self.prefix = prefix
        self.symbolic = symbolic  # the CasADi expression type of its symbols: ca.SX or ca.MX
        self.blocks: dict[str, Block] = {}
        self._symbols: list = []
        self._lower: list = []
        self._upper: list = []
        self.size = 0

    def _add(self, name: str, shape: tuple[int, int]) -> Block:
        if name in self.blocks:
            raise ValueError(f"{self.prefix} block {name!r} is added twice")
        block = Block(name, self.size, shape)
        self.blocks[name] = block
        self.size += block.size
        return block

    def symbol(self, name: str, rows: int, cols: int = 1):
        """A new block of symbols (a variable or a parameter) of shape (rows, cols), of the layout's type."""
        self._add(name, (rows, cols))
        s = self.symbolic.sym(f"{self.prefix}_{name}", rows, cols)
        self._symbols.append(ca.vec(s))
        return s

    def adopt(self, name: str, symbol):
        """A block of symbols made elsewhere (a transcription's state matrix), of their shape."""
        rows, cols = symbol.shape
        self._add(name, (int(rows), int(cols)))
        self._symbols.append(ca.vec(symbol))
        return symbol

    def constraint(self, name: str, expression, lower, upper) -> None:
        """A block of constraints lower <= expression <= upper (bounds broadcast to its rows)."""
        g = ca.vec(expression)
        block = self._add(name, (g.shape[0], 1))
        self._symbols.append(g)
        self._lower.append(np.broadcast_to(np.asarray(lower, dtype=float), (block.size,)))
        self._upper.append(np.broadcast_to(np.asarray(upper, dtype=float), (block.size,)))

    def vector(self):
        """All blocks stacked in order."""
        return ca.vertcat(*self._symbols) if self._symbols else self.symbolic(0, 1)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of constraint blocks, in order."""
        if not self._lower:
            return np.zeros(0), np.zeros(0)
        return np.concatenate(self._lower), np.concatenate(self._upper)

    def __contains__(self, name: str) -> bool:
        return name in self.blocks

    def slice(self, name: str) -> slice:
        return self.blocks[name].slice

    def names(self, prefix: str = "") -> list[str]:
        return [n for n in self.blocks if n.startswith(prefix)]

    def pack(self, values: dict, fill: float = 0.0) -> np.ndarray:
        """A vector with each named block's values (any shape that fills it, matrices column by column)."""
        out = np.full(self.size, fill, dtype=float)
        for name, value in values.items():
            block = self.blocks[name]
            arr = np.asarray(value, dtype=float)
            if arr.size == 1 and block.size != 1:
                arr = np.full(block.shape, float(arr.ravel()[0]))
            if arr.size != block.size:
                raise ValueError(
                    f"{self.prefix} block {name!r} has {block.size} entries {block.shape}, got {arr.shape}"
                )
            out[block.slice] = np.reshape(arr, block.shape, order="F").ravel(order="F")
        return out

    def unpack(self, z) -> dict[str, np.ndarray | float]:
        """Each block of vector ``z`` as an array of its shape (a single entry as a float)."""
        z = np.asarray(z, dtype=float).ravel()
        out = {}
        for name, block in self.blocks.items():
            part = z[block.slice]
            out[name] = float(part[0]) if block.shape == (1, 1) else part.reshape(block.shape, order="F")
        return out

    def rows(self, prefix: str) -> np.ndarray:
        """A mask of the entries of every block whose name starts with ``prefix``."""
        mask = np.zeros(self.size, dtype=bool)
        for name in self.names(prefix):
            mask[self.blocks[name].slice] = True
        return mask
