"""How the states of a search space sit in qubits.

Two layouts share one interface:

* :class:`ProductLayout` -- one register per free variable, ``n_k = ceil(log2 L_k)``
  qubits holding the digit ``d_k`` in binary (qubit 0 of the register least
  significant). Registers follow the variables: variable 0 on the lowest qubits, as
  in :mod:`qtraj.space`. The code of the whole index register is
  ``sum_k d_k 2^(o_k)`` with ``o_k`` the register's first qubit. Codes with some
  ``d_k >= L_k`` are *unused*.
* :class:`PackedLayout` -- one register indexing an explicit list of states (Method
  V's random subset, or a whole space): code ``c < n`` stands for ``states[c]``;
  codes ``>= n`` are unused.

A layout is all an oracle, a state preparation or an exported file needs to decode a
measured bitstring into a trajectory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._limits import SizeLimitError, fmt_count
from ..space import SearchSpace


def bits_for(levels: int) -> int:
    """Qubits needed to hold ``levels`` codes (0 for a single level)."""
    return max(0, math.ceil(math.log2(levels))) if levels > 1 else 0


@dataclass(frozen=True)
class Register:
    name: str
    offset: int  # first qubit within the index register
    size: int  # qubits
    levels: int  # valid codes 0 .. levels-1


class IndexLayout:
    """Common interface: registers, qubit count, decoding of codes."""

    registers: tuple[Register, ...]
    space: SearchSpace
    kind: str

    @property
    def num_qubits(self) -> int:
        return sum(r.size for r in self.registers)

    @property
    def num_states(self) -> int:
        """The number of valid codes (the N the search runs over)."""
        raise NotImplementedError

    def state_of_code(self, codes: Any) -> np.ndarray:
        """Space index of each code (``-1`` for unused codes)."""
        raise NotImplementedError

    def code_of_state(self, states: Any) -> np.ndarray:
        raise NotImplementedError

    def valid_codes(self) -> np.ndarray:
        """All used codes, ascending."""
        c = np.arange(2**self.num_qubits)
        return c[self.state_of_code(c) >= 0]


class ProductLayout(IndexLayout):
    """One register per variable (see module docstring)."""

    kind = "product"

    def __init__(self, space: SearchSpace):
        if not space.small:
            nq = sum(bits_for(L) for L in space.levels)
            raise SizeLimitError(f"space: too large for a circuit layout: N = {fmt_count(space.size)} states need "
                                 f"{nq:,} index qubits (at most 2^63 states); use a method that searches a subset "
                                 "(quantum-random, random) or fewer levels")
        regs = []
        off = 0
        for name, L in zip(space.names, space.levels, strict=True):
            n = bits_for(L)
            regs.append(Register(_regname(name), off, n, L))
            off += n
        self.registers = tuple(regs)
        self.space = space

    @property
    def num_states(self) -> int:
        return self.space.size

    def digits_of_code(self, codes: Any) -> tuple[np.ndarray, np.ndarray]:
        c = np.asarray(codes, dtype=np.int64)
        d = np.empty(c.shape + (len(self.registers),), dtype=np.int64)
        for k, r in enumerate(self.registers):
            d[..., k] = (c >> r.offset) & ((1 << r.size) - 1)
        ok = np.all(d < np.array([r.levels for r in self.registers]), axis=-1)
        return d, ok

    def state_of_code(self, codes: Any) -> np.ndarray:
        d, ok = self.digits_of_code(codes)
        out = np.full(ok.shape, -1, dtype=np.int64)
        if ok.any():
            out[ok] = self.space.index(d[ok])
        return out

    def code_of_state(self, states: Any) -> np.ndarray:
        d = self.space.digits(np.asarray(states, dtype=np.int64))
        code = np.zeros(d.shape[:-1], dtype=np.int64)
        for k, r in enumerate(self.registers):
            code |= d[..., k] << r.offset
        return code


class PackedLayout(IndexLayout):
    """One register over an explicit list of states of ``space``."""

    kind = "packed"

    def __init__(self, space: SearchSpace, states: Any | None = None, name: str = "idx"):
        if states is None:
            if not space.small or space.size > 2**40:
                raise SizeLimitError(f"space: N = {fmt_count(space.size)} states are too many to pack into one "
                                     "register (at most 2^40)")
            states = np.arange(space.size, dtype=np.int64)
        # indices of a space past int64 (space.small is False) stay Python integers (an object array)
        st = np.asarray(states, dtype=np.int64 if space.small else object).reshape(-1)
        if st.size == 0:
            raise ValueError("states: need at least one state")
        if not space.small and not all(isinstance(s, int) and 0 <= s < space.size for s in st.tolist()):
            raise ValueError(f"states: expected state indices in [0, N) of the space, got {st[:3].tolist()}...")
        if np.unique(st).size != st.size:
            raise ValueError("states: must be distinct")
        self.space = space
        self.states = st
        self.registers = (Register(name, 0, bits_for(st.size), int(st.size)),)
        self._lookup: dict[int, int] | None = None

    @property
    def num_states(self) -> int:
        return int(self.states.size)

    def state_of_code(self, codes: Any) -> np.ndarray:
        """Space index of each code (``-1`` for unused codes); an object array of Python
        integers when the space's indices exceed int64."""
        c = np.asarray(codes, dtype=np.int64)
        out = np.full(c.shape, -1, dtype=self.states.dtype)
        ok = c < self.states.size
        out[ok] = self.states[c[ok]]
        return out

    def code_of_state(self, states: Any) -> np.ndarray:
        if self._lookup is None:
            self._lookup = {int(s): i for i, s in enumerate(self.states)}
        return np.array([self._lookup[int(s)] for s in np.atleast_1d(np.asarray(states, dtype=object))],
                        dtype=np.int64)


def _regname(name: str) -> str:
    """A register name valid in OpenQASM (letters, digits, underscore; starts with a letter)."""
    s = "".join(ch if ch.isalnum() else "_" for ch in name)
    if not s or not s[0].isalpha():
        s = "v" + s
    return s
