"""Vectorised hashing of observation rows and a sorted count table: no Python loop over transitions."""

from __future__ import annotations

import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


def splitmix64(z: np.ndarray) -> np.ndarray:
    """The splitmix64 finaliser (Steele et al. 2014), elementwise on a uint64 array (wrapping arithmetic)."""
    with np.errstate(over="ignore"):
        z = z.astype(np.uint64) + _GOLDEN
        z = (z ^ (z >> np.uint64(30))) * _MIX1
        z = (z ^ (z >> np.uint64(27))) * _MIX2
        return z ^ (z >> np.uint64(31))


def hash_rows(arr: np.ndarray) -> np.ndarray:
    """A 64-bit hash of each row's bytes, ``(N, ...) -> (N,)`` uint64. Equal rows (same dtype) hash equal.

    The loop runs over 8-byte words of one row, never over rows.

    >>> a = np.array([[1, 2], [3, 4], [1, 2]], dtype=np.uint8)
    >>> h = hash_rows(a)
    >>> bool(h[0] == h[2]), bool(h[0] == h[1])
    (True, False)
    """
    arr = np.ascontiguousarray(arr)
    n = arr.shape[0]
    raw = arr.reshape(n, -1).view(np.uint8).reshape(n, -1)
    width = raw.shape[1]
    pad = (-width) % 8
    if pad:
        raw = np.concatenate([raw, np.zeros((n, pad), dtype=np.uint8)], axis=1)
    words = raw.view(np.uint64)
    h = np.full(n, np.uint64(width), dtype=np.uint64)
    for j in range(words.shape[1]):
        h = splitmix64(h ^ words[:, j])
    return h


_MASK64 = (1 << 64) - 1
# splitmix64's constants as Python ints, for hash_int_row: converting the numpy scalars per value was half its time.
_GOLDEN_INT, _MIX1_INT, _MIX2_INT = int(_GOLDEN), int(_MIX1), int(_MIX2)


def hash_int_row(values: list[int]) -> int:
    """``hash_rows`` of one int64 row, in Python ints: the same key, without numpy's per-call cost on a short row.

    >>> row = [3, -1, 7]
    >>> hash_int_row(row) == int(hash_rows(np.array([row], dtype=np.int64))[0])
    True
    """
    h = 8 * len(values)  # the row's width in bytes; each int64 is one 8-byte word
    golden, mix1, mix2, mask = _GOLDEN_INT, _MIX1_INT, _MIX2_INT, _MASK64
    for v in values:  # h = splitmix64(h ^ v), inlined: a call per value cost as much as its arithmetic
        z = ((h ^ (v & mask)) + golden) & mask
        z = ((z ^ (z >> 30)) * mix1) & mask
        z = ((z ^ (z >> 27)) * mix2) & mask
        h = z ^ (z >> 31)
    return h


def combine_keys(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """One uint64 key from two (for example a state key and an env index)."""
    return splitmix64(a.astype(np.uint64) ^ splitmix64(b.astype(np.uint64) + np.uint64(1)))


class CountTable:
    """Counts of uint64 keys in two sorted arrays; lookups by binary search, updates by a merge.

    >>> table = CountTable()
    >>> table.add(np.array([5, 7, 5], dtype=np.uint64))
    >>> table.lookup(np.array([5, 7, 9], dtype=np.uint64)).tolist()
    [2, 1, 0]
    """

    def __init__(self) -> None:
        self.keys = np.zeros(0, dtype=np.uint64)
        self.counts = np.zeros(0, dtype=np.int64)
        # Optional tag per key (the env index, for episodic tables), kept aligned with ``keys``.
        self.tags = np.zeros(0, dtype=np.int64)

    def __len__(self) -> int:
        return len(self.keys)

    def lookup(self, keys: np.ndarray) -> np.ndarray:
        if len(self.keys) == 0:
            return np.zeros(len(keys), dtype=np.int64)
        idx = np.searchsorted(self.keys, keys)
        idx_clipped = np.minimum(idx, len(self.keys) - 1)
        found = self.keys[idx_clipped] == keys
        return np.where(found, self.counts[idx_clipped], 0)

    def add(self, keys: np.ndarray, tags: np.ndarray | None = None) -> None:
        if len(keys) == 0:
            return
        if tags is None:
            tags = np.zeros(len(keys), dtype=np.int64)
        all_keys = np.concatenate([self.keys, keys.astype(np.uint64)])
        all_counts = np.concatenate([self.counts, np.ones(len(keys), dtype=np.int64)])
        all_tags = np.concatenate([self.tags, tags.astype(np.int64)])
        uniq, first, inverse = np.unique(all_keys, return_index=True, return_inverse=True)
        self.keys = uniq
        self.counts = np.bincount(inverse.reshape(-1), weights=all_counts, minlength=len(uniq)).astype(np.int64)
        self.tags = all_tags[first]

    def remove_tags(self, tags: np.ndarray) -> None:
        keep = ~np.isin(self.tags, tags)
        self.keys, self.counts, self.tags = self.keys[keep], self.counts[keep], self.tags[keep]

    def state_dict(self) -> dict[str, np.ndarray]:
        return {"keys": self.keys.copy(), "counts": self.counts.copy(), "tags": self.tags.copy()}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        self.keys = np.asarray(state["keys"], dtype=np.uint64)
        self.counts = np.asarray(state["counts"], dtype=np.int64)
        self.tags = np.asarray(state["tags"], dtype=np.int64)
