import math

import numpy as np
import pytest

from qtraj import SearchSpace


def test_index_order_variable0_least_significant():
    sp = SearchSpace([[0, 1, 2], [10, 20], [5, 6, 7, 8]])
    assert sp.size == 24 and sp.levels == (3, 2, 4) and sp.strides == (1, 3, 6)
    # index = d0 + 3*(d1 + 2*d2): check every state against the formula
    for d0 in range(3):
        for d1 in range(2):
            for d2 in range(4):
                i = d0 + 3 * (d1 + 2 * d2)
                assert sp.index([d0, d1, d2]) == i
                assert sp.digits(i).tolist() == [d0, d1, d2]
    assert sp.to_values(7).tolist() == [1.0, 10.0, 6.0]  # 7 = 1 + 3 * (0 + 2 * 1)


def test_vectorized_roundtrip_and_digits_range():
    sp = SearchSpace.uniform([0, -1, 2], [1, 1, 3], [5, 7, 3])
    idx = np.arange(sp.size)
    d = sp.digits(idx)
    assert np.array_equal(sp.index(d), idx)
    assert np.array_equal(sp.digits_range(0, sp.size), d)
    assert np.array_equal(sp.digits_range(17, 64), d[17:64])
    vals = sp.to_values(idx)
    assert np.array_equal(sp.index_of_values(vals), idx)


def test_chunks_cover_every_state_once():
    sp = SearchSpace.uniform([0] * 3, [1] * 3, 7)
    seen = np.concatenate([np.arange(a, b) for a, b in sp.chunks(50)])
    assert np.array_equal(seen, np.arange(sp.size))


def test_huge_space_indexing_and_sampling():
    # the paper's Example C: 201^12 ~ 4.3e27 states, beyond int64
    sp = SearchSpace.uniform([0] * 12, [2] * 12, 201)
    assert sp.size == 201**12 and not sp.small
    i = sp.size - 1
    assert sp.digits(i).tolist() == [200] * 12
    assert sp.index([200] * 12) == i
    big = 123456789012345678901234567
    assert sp.index(sp.digits(big)) == big
    s = sp.sample(2000, rng=7)
    assert len(set(int(v) for v in s)) == 2000
    assert all(0 <= int(v) < sp.size for v in s)
    # same seed, same draw
    assert [int(v) for v in sp.sample(50, rng=3)] == [int(v) for v in sp.sample(50, rng=3)]


def test_sampling_is_distinct_and_uniform_small():
    sp = SearchSpace.uniform([0, 0], [1, 1], [4, 5])
    s = sp.sample(20, rng=1)
    assert sorted(s.tolist()) == list(range(20))  # all of them, no repeats
    # 10^15-sized space: distinct draws, each digit uniform
    sp = SearchSpace.uniform([0] * 5, [1] * 5, 1000)
    assert sp.size == 10**15 and sp.small
    s = sp.sample(20000, rng=2)
    assert np.unique(s).size == 20000
    d = sp.digits(s)
    hist = np.bincount(d[:, 0] // 100, minlength=10)
    assert hist.min() > 1700 and hist.max() < 2300  # ~2000 each (5 sigma ~ 220)


def test_sample_errors():
    sp = SearchSpace([[1, 2]])
    with pytest.raises(ValueError, match="cannot draw 3 distinct"):
        sp.sample(3, rng=0)
    with pytest.raises(TypeError, match="rng"):
        sp.sample(1, rng="seed")


def test_refine_reproduces_example_f_grid():
    # Example E's best state (0.90, 0.55, 0.30, 0.10) refined as in Example F
    sp = SearchSpace.uniform([0] * 4, [2] * 4, 41)
    c = sp.index_of_values([0.90, 0.55, 0.30, 0.10])
    fine = sp.refine(c, radius=0.1, step=(0.05, 0.05, 0.01, 0.01))
    assert fine.levels == (4, 4, 20, 20) and fine.size == 6400
    np.testing.assert_allclose(fine.values[0], [0.80, 0.85, 0.90, 0.95])
    np.testing.assert_allclose(fine.values[1], [0.45, 0.50, 0.55, 0.60])
    np.testing.assert_allclose(fine.values[2], np.arange(20) / 100 + 0.20)
    np.testing.assert_allclose(fine.values[3], np.arange(20) / 100)


def test_validation_messages():
    with pytest.raises(ValueError, match="distinct"):
        SearchSpace([[1, 1]])
    with pytest.raises(ValueError, match="at least one value"):
        SearchSpace([[]])
    sp = SearchSpace([[0, 1], [0, 1, 2]])
    with pytest.raises(ValueError, match=r"must lie in \[0, 6\)"):
        sp.digits(6)
    with pytest.raises(ValueError, match="off its grid"):
        sp.index_of_values([0.5, 1])
    with pytest.raises(ValueError, match="digit k must lie"):
        sp.index([2, 0])
    assert math.prod(sp.levels) == sp.size
