import numpy as np
import pytest

from sb3_intrinsic.bonuses.hashing import hash_int_row, hash_rows, splitmix64


def test_splitmix64_gives_the_reference_generators_first_output():
    # SplitMix64 seeded with 0 (Vigna's splitmix64.c: x += 0x9e3779b97f4a7c15, then the finaliser) first returns
    # 0xe220a8397b1dcdaf.
    assert int(splitmix64(np.array([0], dtype=np.uint64))[0]) == 0xE220A8397B1DCDAF


@pytest.mark.parametrize("width", [0, 1, 3, 147, 1880])
def test_the_python_int_row_hash_equals_the_numpy_hash(width):
    # MiniGridStateKey hashes its rows in Python ints; its keys must be hash_rows's of the same int64 row.
    rng = np.random.default_rng(width)
    for row in (rng.integers(-10, 256, width), rng.integers(np.iinfo(np.int64).min, np.iinfo(np.int64).max, width)):
        row = row.astype(np.int64)
        assert hash_int_row(row.tolist()) == int(hash_rows(row[None])[0])
