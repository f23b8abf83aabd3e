"""Property-based tests (hypothesis) of the invariants everything else stands on.

Each property is checked against an independent computation (Python integers,
``itertools``, ``math``, the rule as its docstring states it), never against the code
under test. Every test is deterministic: ``derandomize=True`` (a fixed example sequence,
no example database), ``deadline=None``.

1. ``SearchSpace``: index <-> digits <-> values for any radices (mixed, radix 1, many
   variables, N beyond 2**63), scalar and vectorised paths; out-of-range digits refused.
2. ``SearchSpace.sample`` (the random search's sampler): distinct, in range, all of them
   for k = N, reproducible, any N.
3. Quantization (``quantum.encoding``): never wraps, monotone, strict order where the
   docstring claims it; non-finite threshold / resolution refused.
4. The threshold oracle, simulated on every basis state of small random tables (table and
   separable strategies): phase -1 exactly on the marked states, ancillas returned to |0>.
5. ``SearchResult`` JSON: exact round trip; every field's type and range checked on load.
"""

from __future__ import annotations

import itertools
import json
import math
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from qtraj import SearchResult, SearchSpace
from qtraj.problems.base import Term
from qtraj.quantum.encoding import separable_cost, table_cost
from qtraj.quantum.layout import PackedLayout, ProductLayout
from qtraj.quantum.oracles import threshold_oracle


def props(n: int) -> settings:
    """Deterministic hypothesis settings with ``n`` examples."""
    return settings(max_examples=n, derandomize=True, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# --------------------------------------------------------------------------------------
# independent references (plain Python integers)
# --------------------------------------------------------------------------------------
def ref_index(digits, radices):
    """index = d_0 + L_0 (d_1 + L_1 (d_2 + ...)), by Horner's rule from the last digit."""
    i = 0
    for d, L in zip(reversed(list(digits)), reversed(list(radices)), strict=True):
        i = i * L + int(d)
    return i


def ref_digits(index, radices):
    out = []
    for L in radices:
        index, d = divmod(index, L)
        out.append(d)
    assert index == 0
    return out


def bits_of(x: float) -> bytes:
    return struct.pack("<d", x)


def same_float(a: float, b: float) -> bool:
    """Bit for bit, except that any NaN equals any NaN (JSON keeps no NaN payload)."""
    return (math.isnan(a) and math.isnan(b)) or bits_of(a) == bits_of(b)


# --------------------------------------------------------------------------------------
# 1. SearchSpace: index <-> digits <-> values
# --------------------------------------------------------------------------------------
small_radices = st.lists(st.integers(1, 6), min_size=1, max_size=5)
# N beyond 2**63 (radix 1 mixed in); the value arrays stay small (<= 2**12 values a variable)
huge_radices = st.lists(st.one_of(st.integers(2**6, 2**12), st.just(1), st.integers(2, 5)),
                        min_size=6, max_size=24).filter(lambda r: math.prod(r) > 2**63)
any_radices = st.one_of(small_radices, huge_radices,
                        st.lists(st.sampled_from([1, 2, 3, 201, 4093]), min_size=1, max_size=14))


def space_of(radices, values_seed: int = 0) -> SearchSpace:
    """Variable k takes L_k distinct values: a shuffled, scaled grid (not just 0..L-1)."""
    rng = np.random.default_rng(values_seed)
    vals = []
    for L in radices:
        v = np.arange(L, dtype=float) * rng.uniform(0.5, 3.0) + rng.uniform(-10, 10)
        vals.append(rng.permutation(v))
    return SearchSpace(vals)


@props(60)
@given(radices=any_radices, data=st.data(), seed=st.integers(0, 2**16))
def test_index_digits_values_round_trip(radices, data, seed):
    sp = space_of(radices, seed)
    N = math.prod(radices)
    assert sp.size == N and sp.levels == tuple(radices)
    assert sp.small == (N <= 2**62)
    idx = data.draw(st.lists(st.integers(0, N - 1), min_size=1, max_size=6), label="indices")
    idx += [0, N - 1]
    for i in idx:  # the scalar paths
        d = ref_digits(i, radices)
        assert sp.digits(i).tolist() == d
        assert int(sp.index(d)) == i
        assert ref_index(d, radices) == i
        want = [float(sp.values[k][dk]) for k, dk in enumerate(d)]
        assert sp.to_values(i).tolist() == want
        assert sp.values_of_digits(d).tolist() == want
        assert int(sp.index_of_values(want)) == i
        assert sp.digits_of_values(want).tolist() == d
    # the vectorised paths agree with the scalar ones (int64 while small, Python ints beyond)
    arr = np.array(idx, dtype=np.int64 if sp.small else object)
    D = sp.digits(arr)
    assert D.shape == (len(idx), len(radices))
    assert D.tolist() == [ref_digits(i, radices) for i in idx]
    back = sp.index(D)
    assert [int(v) for v in back] == idx
    assert sp.to_values(arr).tolist() == [sp.to_values(i).tolist() for i in idx]
    assert [int(v) for v in sp.index_of_values(sp.to_values(arr))] == idx
    # 2-D batches keep their shape
    assert sp.digits(arr.reshape(1, -1)).shape == (1, len(idx), len(radices))


@props(40)
@given(radices=any_radices, data=st.data())
def test_digits_range_matches_digits(radices, data):
    sp = space_of(radices)
    N = sp.size
    start = data.draw(st.integers(0, N), label="start")
    stop = data.draw(st.integers(start, min(N, start + 300)), label="stop")
    got = sp.digits_range(start, stop)
    assert got.shape == (stop - start, len(radices))
    assert got.tolist() == [ref_digits(i, radices) for i in range(start, stop)]


@props(20)
@given(radices=st.lists(st.integers(1, 4), min_size=1, max_size=4))
def test_every_state_once_in_itertools_order(radices):
    """All N digit tuples (itertools.product, variable 0 fastest) are indices 0..N-1 in order."""
    sp = space_of(radices)
    tuples = [t[::-1] for t in itertools.product(*[range(L) for L in reversed(radices)])]
    assert sp.index(np.array(tuples, dtype=np.int64)).tolist() == list(range(sp.size))
    assert sp.digits(np.arange(sp.size)).tolist() == [list(t) for t in tuples]
    assert sp.digits_range(0, sp.size).tolist() == [list(t) for t in tuples]


@props(60)
@given(radices=any_radices, data=st.data())
def test_out_of_range_digits_are_refused(radices, data):
    sp = space_of(radices)
    k = data.draw(st.integers(0, len(radices) - 1), label="k")
    L = radices[k]
    bad = data.draw(st.one_of(st.integers(-(2**40), -1), st.integers(L, L + 2**40)), label="bad")
    d = [0] * len(radices)
    d[k] = bad
    for f in (sp.values_of_digits, sp.index):
        with pytest.raises(ValueError, match=rf"variable {k} .* L_{k} = {L}, got {bad}"):
            f([d])
        with pytest.raises(ValueError, match=rf"variable {k} "):
            f(np.array(d, dtype=np.int64))


@props(40)
@given(radices=any_radices, data=st.data())
def test_out_of_range_indices_are_refused(radices, data):
    sp = space_of(radices)
    N = sp.size
    bad = data.draw(st.one_of(st.integers(-(2**70), -1), st.integers(N, N + 2**70)), label="bad")
    with pytest.raises(ValueError, match=r"index: must lie in \[0, "):
        sp.digits(bad)
    with pytest.raises(ValueError, match=r"index: must lie in \[0, "):
        sp.to_values([0, bad])


# --------------------------------------------------------------------------------------
# 2. sampling without replacement (SearchSpace.sample, used by Method II)
# --------------------------------------------------------------------------------------
@props(60)
@given(radices=any_radices, data=st.data(), seed=st.integers(0, 2**32))
def test_sample_distinct_in_range_reproducible(radices, data, seed):
    sp = space_of(radices)
    N = sp.size
    k = data.draw(st.integers(1, min(N, 300)), label="k")
    s = sp.sample(k, rng=seed)
    got = [int(v) for v in s]
    assert len(got) == k
    assert len(set(got)) == k
    assert all(0 <= v < N for v in got)
    assert all(isinstance(v, (int, np.integer)) for v in s)
    assert [int(v) for v in sp.sample(k, rng=seed)] == got  # same seed, same draw
    if N > 2**63:
        assert s.dtype == object and all(type(v) is int for v in s)  # Python ints: no int64 wrap-around


@props(40)
@given(radices=st.lists(st.integers(1, 7), min_size=1, max_size=4).filter(lambda r: math.prod(r) <= 400),
       seed=st.integers(0, 2**32))
def test_sample_all_states_is_a_permutation(radices, seed):
    sp = space_of(radices)
    s = sp.sample(sp.size, rng=seed)
    assert sorted(int(v) for v in s) == list(range(sp.size))


def test_sample_refuses_more_than_n():
    sp = space_of([3, 2])
    with pytest.raises(ValueError, match="cannot draw 7 distinct"):
        sp.sample(7, rng=0)


# --------------------------------------------------------------------------------------
# 3. quantization
# --------------------------------------------------------------------------------------
finite_cost = st.one_of(
    st.floats(-10, 10, allow_nan=False),
    st.integers(-20, 20).map(float),
    st.floats(-1e300, 1e300, allow_nan=False, allow_infinity=False),
    st.floats(-1e-300, 1e-300, allow_nan=False, allow_infinity=False),
)
cost_entry = st.one_of(finite_cost, finite_cost, finite_cost, st.just(math.inf))
levels_small = st.lists(st.integers(1, 5), min_size=1, max_size=3).filter(lambda r: math.prod(r) <= 64)
resolutions = st.one_of(st.none(), st.floats(1e-3, 10.0), st.sampled_from([1.0, 0.25, 1e-12, 1e12]))


@st.composite
def table_case(draw):
    radices = draw(levels_small)
    N = math.prod(radices)
    costs = draw(st.lists(cost_entry, min_size=N, max_size=N))
    assume(any(math.isfinite(c) for c in costs))
    packed = draw(st.booleans())
    return radices, np.array(costs, dtype=float), draw(resolutions), draw(st.integers(3, 8)), packed


def _layout(radices, packed):
    sp = space_of(radices)
    return PackedLayout(sp) if packed else ProductLayout(sp)


def _build_table(radices, costs, resolution, mvb, packed):
    """The quantization, or None when it refuses with a ValueError that names its cause."""
    lay = _layout(radices, packed)
    try:
        return lay, table_cost(lay, costs, resolution, mvb)
    except ValueError as e:
        # only a spread a float cannot hold, or more than 2**53 steps, may be refused
        fin = costs[np.isfinite(costs)]
        msg = str(e)
        assert msg.startswith(("resolution:", "costs:")), msg
        spread_overflows = not math.isfinite(float(fin.max()) - float(fin.min()))
        too_fine = resolution is not None and (float(fin.max()) - float(fin.min())) / resolution > 2**52
        assert spread_overflows or too_fine, msg
        return lay, None


def _codes_and_costs(lay, costs):
    """Each code of the index register with its cost (+inf: infeasible) or None (unused)."""
    out = []
    valid = {int(c): j for j, c in enumerate(lay.valid_codes())}
    for code in range(2**lay.num_qubits):
        out.append((code, float(costs[valid[code]]) if code in valid else None))
    return out


@props(120)
@given(case=table_case())
def test_table_quantization_never_wraps_and_is_monotone(case):
    radices, costs, resolution, mvb, packed = case
    lay, qc = _build_table(radices, costs, resolution, mvb, packed)
    if qc is None:
        return
    q = [int(v) for v in qc.q_of_codes(np.arange(2**lay.num_qubits))]
    cc = _codes_and_costs(lay, costs)
    m = qc.value_bits
    for (_, c), qx in zip(cc, q, strict=True):
        if c is None or not math.isfinite(c):
            assert qx == qc.q_hi  # penalty: never below any threshold
        else:
            assert qc.q_lo <= qx < qc.q_hi
        # v = q - q_y fits m-bit two's complement for every accepted threshold
        for q_y in (qc.q_lo - 1, qc.q_hi):
            assert -(2 ** (m - 1)) <= qx - q_y <= 2 ** (m - 1) - 1
    feas = [(c, qx) for (_, c), qx in zip(cc, q, strict=True) if c is not None and math.isfinite(c)]
    for (c1, q1), (c2, q2) in itertools.product(feas, repeat=2):
        if c1 <= c2:
            assert q1 <= q2  # monotone
    desc = qc.describe()
    if desc["order_exact"]:
        for (c1, q1), (c2, q2) in itertools.product(feas, repeat=2):
            if c1 < c2:
                assert q1 < q2  # strict order kept, as describe() claims
    distinct = sorted({c for c, _ in feas})
    if resolution is None and len(distinct) > 1:
        # the docstring's claim for the automatic resolution: the minimum stays isolated
        qmin = max(qx for c, qx in feas if c == distinct[0])
        assert qmin < min(qx for c, qx in feas if c > distinct[0])
    if resolution is None and all(c == round(c) for c, _ in feas) and distinct[-1] - distinct[0] <= 2 ** (mvb - 1) - 3:
        assert qc.resolution == 1.0
        assert all(qx == int(c - distinct[0]) for c, qx in feas)  # integer costs: exact


@props(80)
@given(case=table_case(), ys=st.lists(st.one_of(finite_cost, st.just(math.inf), st.just(-1e308)), min_size=1, max_size=6))
def test_table_thresholds_follow_the_stated_rule(case, ys):
    radices, costs, resolution, mvb, packed = case
    lay, qc = _build_table(radices, costs, resolution, mvb, packed)
    if qc is None:
        return
    cc = _codes_and_costs(lay, costs)
    feasible = np.array([c is not None and math.isfinite(c) for _, c in cc])
    assert qc.q_of_cost(math.inf) == qc.q_hi
    assert np.array_equal(qc.marked(qc.q_hi), feasible)  # y = inf: every feasible state
    assert not qc.marked(qc.q_lo - 1).any() and not qc.marked(qc.q_lo).any()
    prev = None
    for y in sorted(ys):
        q_y = qc.q_of_cost(y)
        assert qc.q_lo - 1 <= q_y <= qc.q_hi  # clamped, whatever y is
        if prev is not None:
            assert q_y >= prev  # monotone in y
        prev = q_y
        mk = qc.marked(q_y)
        assert not (mk & ~feasible).any()  # infeasible and unused codes never marked
        # a down-set: whatever costs no more than a marked state is marked too
        fc = [(mk[code], c) for code, c in cc if c is not None and math.isfinite(c)]
        top = max((c for m_, c in fc if m_), default=-math.inf)
        assert all(m_ for m_, c in fc if c <= top)
    # thresholds at the states' own costs (what Durr-Hoyer uses) mark exactly the cheaper
    # states whenever the quantization keeps the order (describe()'s order_exact)
    if qc.describe()["order_exact"]:
        for _, y in cc:
            if y is not None and math.isfinite(y):
                mk = qc.marked(qc.q_of_cost(y))
                want = np.array([c is not None and c < y for _, c in cc])
                assert np.array_equal(mk, want)


@st.composite
def separable_case(draw):
    radices = draw(st.lists(st.integers(1, 5), min_size=1, max_size=3))
    D = len(radices)
    entry = st.one_of(st.floats(-5, 5, allow_nan=False), st.integers(-6, 6).map(float),
                      st.floats(-5, 5, allow_nan=False), st.just(math.inf))
    terms = []
    for _ in range(draw(st.integers(0, 3))):
        if D >= 2 and draw(st.booleans()):
            i, j = sorted(draw(st.lists(st.integers(0, D - 1), min_size=2, max_size=2, unique=True)))
            shape = (radices[i], radices[j])
            vs = (i, j)
        else:
            i = draw(st.integers(0, D - 1))
            shape = (radices[i],)
            vs = (i,)
        tab = np.array(draw(st.lists(entry, min_size=math.prod(shape), max_size=math.prod(shape)))).reshape(shape)
        assume(np.isfinite(tab).any())
        terms.append(Term(vs, tab))
    const = draw(st.floats(-3, 3))
    return radices, const, terms, draw(st.one_of(st.none(), st.floats(0.01, 2.0))), draw(st.integers(3, 8))


def _separable_truth(radices, const, terms):
    """cost of every state (+inf infeasible) by direct summation over itertools.product."""
    out = {}
    for d in itertools.product(*[range(L) for L in radices]):
        out[d] = const + sum(float(t.table[tuple(d[v] for v in t.variables)]) for t in terms)
    return out


def _product_code(d, lay):
    return sum(int(dk) << r.offset for dk, r in zip(d, lay.registers, strict=True))


@props(80)
@given(case=separable_case())
def test_separable_quantization_invariants(case):
    radices, const, terms, resolution, mvb = case
    lay = ProductLayout(space_of(radices))
    qc = separable_cost(lay, const, terms, resolution, mvb)
    truth = _separable_truth(radices, const, terms)
    q = [int(v) for v in qc.q_of_codes(np.arange(2**lay.num_qubits))]
    m = qc.value_bits
    for qx in q:
        for q_y in (qc.q_lo - 1, qc.q_hi):
            assert -(2 ** (m - 1)) <= qx - q_y <= 2 ** (m - 1) - 1  # never wraps
    codes = {_product_code(d, lay): d for d in truth}
    for code, qx in enumerate(q):
        if code not in codes or not math.isfinite(truth[codes[code]]):
            assert qx >= qc.q_hi  # unused or infeasible: never marked
    T = max(1, len(terms) + sum(1 for k, L in enumerate(radices)
                                 if L < 2 ** lay.registers[k].size and not any(k in t.variables for t in terms)))
    feas = {d: c for d, c in truth.items() if math.isfinite(c)}
    for d, c in feas.items():
        qx = q[_product_code(d, lay)]
        assert qc.q_lo <= qx < qc.q_hi
        # each term is rounded on its own: within half a step per term
        assert abs(qc.offset + qc.resolution * qx - c) <= T * qc.resolution / 2 * (1 + 1e-9) + 1e-9
    distinct = sorted(set(feas.values()))
    if resolution is None and len(distinct) > 1:
        cheapest = [q[_product_code(d, lay)] for d, c in feas.items() if c == distinct[0]]
        others = [q[_product_code(d, lay)] for d, c in feas.items() if c > distinct[0]]
        assert max(cheapest) < min(others)  # the docstring's claim: the minimum stays isolated


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 0.0, -1.0])
def test_non_finite_or_non_positive_resolution_is_refused(bad):
    lay = ProductLayout(space_of([3, 2]))
    with pytest.raises(ValueError, match=r"^resolution: expected a finite number > 0"):
        table_cost(lay, np.arange(6.0), resolution=bad)
    with pytest.raises(ValueError, match=r"^resolution: expected a finite number > 0"):
        separable_cost(lay, 0.0, [Term((0,), np.arange(3.0))], resolution=bad)


def test_resolution_inf_through_the_problem_entry_points():
    import qtraj
    from qtraj.quantum.encoding import problem_cost
    from qtraj.quantum.qasm import export

    prob = qtraj.get_problem("paper-A", levels=3, nodes=2)
    for strategy in ("table", "auto"):
        with pytest.raises(ValueError, match="^resolution:"):
            problem_cost(prob, strategy=strategy, resolution=math.inf)
    with pytest.raises(ValueError, match="^resolution:"):
        export(prob, "oracle", 1.0, resolution=math.inf)


@pytest.mark.parametrize("kind", ["table", "separable"])
def test_nan_threshold_is_refused_as_nan_not_minus_inf(kind):
    lay = ProductLayout(space_of([3, 2]))
    qc = (table_cost(lay, np.arange(6.0)) if kind == "table"
          else separable_cost(lay, 0.0, [Term((0,), np.arange(3.0))]))
    with pytest.raises(ValueError, match=r"^threshold: .*got nan") as e:
        qc.q_of_cost(math.nan)
    assert "-inf" not in str(e.value)
    with pytest.raises(ValueError, match="^threshold: -inf"):
        qc.q_of_cost(-math.inf)
    with pytest.raises(ValueError, match=r"^threshold: .*got nan"):
        threshold_oracle(qc, from_cost=math.nan)
    for bad in (math.nan, math.inf, 1.5):
        with pytest.raises(ValueError, match="^threshold: expected an integer q_y"):
            threshold_oracle(qc, bad)
    with pytest.raises(TypeError, match="^threshold:"):
        threshold_oracle(qc, "3")


def test_nan_threshold_through_export():
    import qtraj
    from qtraj.quantum.qasm import export

    prob = qtraj.get_problem("paper-A", levels=3, nodes=2)
    with pytest.raises(ValueError, match=r"^threshold: .*got nan"):
        export(prob, "oracle", math.nan)


def test_huge_cost_spread_saturates_instead_of_wrapping():
    """Costs 0, 1e-300, 1e300: the automatic resolution (a quarter of 1e-300) saturates the top cost."""
    lay = PackedLayout(space_of([3]))
    qc = table_cost(lay, np.array([0.0, 1e-300, 1e300]))
    q = qc.q_of_codes(np.arange(3)).tolist()
    assert q[0] < q[1] <= q[2] < qc.q_hi  # before: 1e300 / 2.5e-301 cast to int64 wrapped below 0
    assert qc.saturated_above is not None
    assert qc.q_of_cost(1e308) == qc.q_hi and qc.q_of_cost(-1e308) == qc.q_lo - 1


def test_too_fine_resolution_and_overflowing_spread_are_refused():
    lay = PackedLayout(space_of([3]))
    with pytest.raises(ValueError, match=r"^resolution: 1e-300 is too fine"):
        table_cost(lay, np.array([0.0, 0.5, 1.0]), resolution=1e-300)
    with pytest.raises(ValueError, match=r"^costs: the finite costs span"):
        table_cost(lay, np.array([-1e308, 0.0, 1e308]))
    with pytest.raises(ValueError, match=r"^costs: NaN"):
        table_cost(lay, np.array([0.0, math.nan, 1.0]))
    prod = ProductLayout(space_of([3]))
    with pytest.raises(ValueError, match=r"^resolution: 1e-300 is too fine"):
        separable_cost(prod, 0.0, [Term((0,), np.array([0.0, 0.5, 1.0]))], resolution=1e-300)


@pytest.mark.parametrize("mvb", [2, 0, -3])
def test_max_value_bits_below_three_is_refused(mvb):
    """2 value bits leave no room for the sign and one step (the saturation cap was -1)."""
    lay = ProductLayout(space_of([3, 2]))
    with pytest.raises(ValueError, match="^max_value_bits: expected an integer >= 3"):
        table_cost(lay, np.linspace(0, 1, 6) ** 2, max_value_bits=mvb)
    with pytest.raises(ValueError, match="^max_value_bits: expected an integer >= 3"):
        separable_cost(lay, 0.0, [Term((0,), np.arange(3.0))], max_value_bits=mvb)


# --------------------------------------------------------------------------------------
# 4. the threshold oracle, simulated
# --------------------------------------------------------------------------------------
def _oracle_diagonal(qc, q_y):
    """Simulate the oracle on every |x>|0> at once, returning the phase of each x.

    Index qubits are only ever CX controls in the compiled oracle (checked), so the oracle is
    block diagonal, sum_x |x><x| (x) U_x; on H^n|0>|0> the |x> block of the output is U_x|0>
    scaled by 2^(-n/2). The returned per-x vector is U_x|0> (length 2^m, the value register).
    """
    from qiskit import QuantumCircuit, transpile
    from qiskit.quantum_info import Statevector

    circ = threshold_oracle(qc, q_y)
    n, m = qc.layout.num_qubits, qc.value_bits
    flat = transpile(circ, basis_gates=["cx", "rz", "u", "p", "h", "x", "z", "sx"], optimization_level=0)
    index_qubits = {flat.qubits[i] for i in range(n)}
    for inst in flat.data:
        touched = [q for q in inst.qubits if q in index_qubits]
        if touched:
            assert inst.operation.name == "cx" and inst.qubits[0] in index_qubits and inst.qubits[1] not in index_qubits
    prep = QuantumCircuit(n + m)
    if n:
        prep.h(range(n))
    sv = Statevector(prep).evolve(circ).data
    # qubit order little-endian: amplitude index = x + 2^n * j
    return sv.reshape(2**m, 2**n).T * math.sqrt(2**n)


def _check_oracle(qc, q_y, marked):
    blocks = _oracle_diagonal(qc, q_y)
    for x in range(2**qc.layout.num_qubits):
        want = -1.0 if marked[x] else 1.0
        out = blocks[x]
        assert abs(out[0] - want) < 1e-7, (x, out[0], want)  # the phase, global phase included
        assert np.allclose(out[1:], 0, atol=1e-7)  # value register (the ancillas) back to |0>


@st.composite
def oracle_table_case(draw):
    radices = draw(st.lists(st.integers(1, 4), min_size=1, max_size=2))
    packed = draw(st.booleans())
    N = math.prod(radices)
    costs = np.array(draw(st.lists(st.one_of(st.floats(-4, 4), st.integers(-3, 3).map(float), st.just(math.inf)),
                                   min_size=N, max_size=N)))
    assume(np.isfinite(costs).any())
    res = draw(st.one_of(st.none(), st.floats(0.2, 3.0)))
    mvb = draw(st.integers(3, 6))
    lay = _layout(radices, packed)
    qc = table_cost(lay, costs, res, mvb)
    assume(1 <= lay.num_qubits <= 4 and lay.num_qubits + qc.value_bits <= 10)
    q_y = draw(st.one_of(st.sampled_from([qc.q_lo - 1, qc.q_hi]), st.integers(qc.q_lo - 1, qc.q_hi)))
    return lay, costs, qc, q_y


@props(50)
@given(case=oracle_table_case())
def test_table_oracle_marks_exactly_the_rule(case):
    lay, costs, qc, q_y = case
    # the stated rule (quantum/qasm.py THRESHOLD_RULE), computed from the costs themselves:
    # feasible x with q(x) < q_y, q(x) = floor((cost - offset) / resolution + 1/2), saturated
    cap = None if qc.saturated_above is None else round((qc.saturated_above - qc.offset) / qc.resolution)
    marked = np.zeros(2**lay.num_qubits, dtype=bool)
    for code, c in _codes_and_costs(lay, costs):
        if c is not None and math.isfinite(c):
            qx = math.floor((c - qc.offset) / qc.resolution + 0.5)
            if cap is not None:
                qx = min(qx, cap)
            marked[code] = qx < q_y
    assert np.array_equal(marked, qc.marked(q_y))  # the classical model agrees with the rule
    _check_oracle(qc, q_y, marked)


@st.composite
def oracle_separable_case(draw):
    radices = draw(st.lists(st.integers(1, 4), min_size=1, max_size=2))
    radices = [max(2, L) for L in radices] if len(radices) == 1 else radices
    D = len(radices)
    entry = st.one_of(st.floats(-3, 3), st.integers(-3, 3).map(float), st.just(math.inf))
    terms = []
    for _ in range(draw(st.integers(1, 2))):
        if D == 2 and draw(st.booleans()):
            vs, shape = (0, 1), (radices[0], radices[1])
        else:
            i = draw(st.integers(0, D - 1))
            vs, shape = (i,), (radices[i],)
        tab = np.array(draw(st.lists(entry, min_size=math.prod(shape), max_size=math.prod(shape)))).reshape(shape)
        assume(np.isfinite(tab).any())
        terms.append(Term(vs, tab))
    const = draw(st.floats(-2, 2))
    lay = ProductLayout(space_of(radices))
    qc = separable_cost(lay, const, terms, draw(st.one_of(st.none(), st.floats(0.3, 2.0))), draw(st.integers(3, 6)))
    assume(1 <= lay.num_qubits <= 4 and lay.num_qubits + qc.value_bits <= 10)
    q_y = draw(st.one_of(st.sampled_from([qc.q_lo - 1, qc.q_hi]), st.integers(qc.q_lo - 1, qc.q_hi)))
    return radices, const, terms, lay, qc, q_y


@props(50)
@given(case=oracle_separable_case())
def test_separable_oracle_marks_exactly_the_rule(case):
    radices, const, terms, lay, qc, q_y = case
    # q(x) = sum of the terms' rounded tables (each shifted by its minimum); infeasible and
    # unused codes never marked
    marked = np.zeros(2**lay.num_qubits, dtype=bool)
    for d in itertools.product(*[range(L) for L in radices]):
        vals = [float(t.table[tuple(d[v] for v in t.variables)]) for t in terms]
        if all(math.isfinite(v) for v in vals):
            qx = 0
            for t, v in zip(terms, vals, strict=True):
                mn = float(t.table[np.isfinite(t.table)].min())
                qx += math.floor((v - mn) / qc.resolution + 0.5)
            marked[_product_code(d, lay)] = qx < q_y
    assert np.array_equal(marked, qc.marked(q_y))
    _check_oracle(qc, q_y, marked)


def test_lowest_threshold_marks_nothing_even_on_penalty_codes():
    """q_y = q_lo - 1 (accepted, and what q_of_cost clamps to) on costs (0, inf): the
    penalty code's v = q_hi - q_y = 2 used to overflow 2 value bits into the sign qubit."""
    lay = ProductLayout(space_of([2]))
    qc = table_cost(lay, np.array([0.0, math.inf]))
    for q_y in range(qc.q_lo - 1, qc.q_hi + 1):
        _check_oracle(qc, q_y, qc.marked(q_y))
    assert not qc.marked(qc.q_lo - 1).any()


# --------------------------------------------------------------------------------------
# 5. SearchResult JSON
# --------------------------------------------------------------------------------------
any_float = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)
json_leaf = st.one_of(st.none(), st.booleans(), st.integers(-(2**80), 2**80),
                      st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=8))
json_value = st.recursive(json_leaf, lambda c: st.one_of(st.lists(c, max_size=3),
                                                         st.dictionaries(st.text(max_size=5), c, max_size=3)),
                          max_leaves=8)
counts = st.integers(0, 2**70)


@st.composite
def results(draw):
    D = draw(st.integers(1, 5))
    polished = draw(st.booleans())
    return SearchResult(
        problem=draw(st.text(max_size=10)), method=draw(st.text(max_size=10)),
        x=tuple(draw(st.lists(any_float, min_size=D, max_size=D))), index=draw(counts),
        fun=draw(any_float), objective=draw(any_float), objective_name=draw(st.text(max_size=8)),
        nfev=draw(counts), oracle_calls=draw(counts), circuits_run=draw(counts), shots=draw(counts),
        seed=draw(st.one_of(st.none(), st.integers(0, 2**64))),
        wall_time_s=draw(st.floats(0, 1e9, allow_subnormal=True)), success=draw(st.booleans()),
        message=draw(st.text(max_size=12)),
        history=tuple(draw(st.lists(st.dictionaries(st.text(max_size=5), json_value, max_size=3), max_size=3))),
        info=draw(st.dictionaries(st.text(max_size=5), json_value, max_size=4)),
        x_grid=tuple(draw(st.lists(any_float, min_size=D, max_size=D))) if polished else None,
        fun_grid=draw(any_float) if polished else None,
    )


def _same_result(a: SearchResult, b: SearchResult) -> None:
    for f in ("problem", "method", "objective_name", "message", "index", "nfev", "oracle_calls",
              "circuits_run", "shots", "seed", "success", "history", "info"):
        assert getattr(a, f) == getattr(b, f), f
        assert type(getattr(a, f)) is type(getattr(b, f)), f
    for f in ("fun", "objective", "wall_time_s"):
        assert same_float(getattr(a, f), getattr(b, f)), f
    assert len(a.x) == len(b.x) and all(same_float(u, v) for u, v in zip(a.x, b.x, strict=True))
    assert (a.x_grid is None) == (b.x_grid is None) and (a.fun_grid is None) == (b.fun_grid is None)
    if a.x_grid is not None:
        assert all(same_float(u, v) for u, v in zip(a.x_grid, b.x_grid, strict=True))
        assert same_float(a.fun_grid, b.fun_grid)


@props(150)
@given(r=results())
def test_search_result_json_round_trip_is_exact(r):
    s = r.to_json()
    back = SearchResult.from_json(s)
    _same_result(r, back)
    assert back.to_json() == s  # and the text is a fixed point


@props(60)
@given(r=results(), data=st.data())
def test_search_result_json_round_trip_of_numpy_values(r, data):
    """numpy scalars and arrays in info come back as the JSON numbers and lists they were written as."""
    arr = np.array(data.draw(st.lists(st.floats(allow_nan=False, allow_infinity=False), max_size=4)))
    r2 = r.replace(info={"arr": arr, "i": np.int64(7), "f": np.float64(0.1), "b": np.bool_(True)})
    back = SearchResult.from_json(r2.to_json())
    assert back.info == {"arr": arr.tolist(), "i": 7, "f": 0.1, "b": True}
    assert [bits_of(v) for v in back.info["arr"]] == [bits_of(float(v)) for v in arr]
    _same_result(SearchResult.from_json(back.to_json()), back)


def _good_record() -> dict:
    return json.loads(SearchResult(problem="p", method="m", x=(1.0, 2.0), index=3, fun=0.5, objective=0.5,
                                   objective_name="t", nfev=10).to_json())


_BAD_FIELDS = [
    ("nfev", "lots"), ("nfev", -5), ("nfev", 1.5), ("nfev", True), ("nfev", None),
    ("index", -1), ("index", "3"), ("oracle_calls", -1), ("circuits_run", "x"), ("shots", -5),
    ("seed", -1), ("seed", 1.0), ("fun", "cheap"), ("fun", None), ("objective", [1]),
    ("x", "12"), ("x", [1, "a"]), ("x", None), ("x_grid", "1"), ("fun_grid", "low"),
    ("wall_time_s", -1.0), ("wall_time_s", "nan"), ("wall_time_s", "inf"), ("wall_time_s", "fast"),
    ("success", "yes"), ("success", 1), ("message", 3), ("problem", None), ("method", 1),
    ("objective_name", []), ("history", {"a": 1}), ("history", [1, 2]), ("info", [1]), ("names", "ab"), ("names", [1]),
]


@pytest.mark.parametrize(("field", "value"), _BAD_FIELDS)
def test_from_json_refuses_bad_field(field, value):
    rec = _good_record()
    rec[field] = value
    with pytest.raises(ValueError, match=rf"^{field}(\[\d+\])?: expected"):
        SearchResult.from_json(json.dumps(rec))


@props(60)
@given(field=st.sampled_from(["nfev", "oracle_calls", "circuits_run", "shots", "index"]),
       value=st.one_of(st.integers(max_value=-1), st.floats(), st.text(max_size=4), st.booleans(),
                       st.lists(st.integers(), max_size=2)))
def test_from_json_refuses_any_bad_count(field, value):
    rec = _good_record()
    rec[field] = value
    with pytest.raises(ValueError, match=rf"^{field}: expected an integer >= 0"):
        SearchResult.from_json(json.dumps(rec))


@pytest.mark.parametrize("text", ["{}", '{"problem": "p"}'])
def test_from_json_names_missing_fields(text):
    with pytest.raises(ValueError, match=r"^SearchResult: missing required field\(s\) \[.*'nfev'"):
        SearchResult.from_json(text)


@pytest.mark.parametrize(("text", "match"), [
    ("[]", "expected a JSON object, got list"), ("3", "expected a JSON object, got int"),
    ("not json", "not valid JSON"), ('{"problem": "p", "bogus": 1}', r"unknown SearchResult fields: \['bogus'\]"),
])
def test_from_json_refuses_non_records(text, match):
    with pytest.raises(ValueError, match=match):
        SearchResult.from_json(text)


def test_from_json_keeps_defaults_and_huge_counts():
    rec = _good_record()
    for k in ("oracle_calls", "circuits_run", "shots", "seed", "wall_time_s", "success", "message",
              "history", "info", "x_grid", "fun_grid"):
        del rec[k]
    r = SearchResult.from_json(json.dumps(rec))
    assert (r.oracle_calls, r.shots, r.seed, r.success, r.history, r.info) == (0, 0, None, True, (), {})
    rec["index"] = 201**12 - 1  # Example C's last state, beyond int64
    assert SearchResult.from_json(json.dumps(rec)).index == 201**12 - 1


# --------------------------------------------------------------------------------------
# plain tests of the SearchSpace fixes
# --------------------------------------------------------------------------------------
def test_values_of_digits_refuses_negative_and_too_large_digits():
    sp = SearchSpace([[0, 1, 2], [5, 6]])
    with pytest.raises(ValueError, match=r"variable 0 \('v0'\) has L_0 = 3, got -1"):
        sp.values_of_digits([[-1, 0]])  # used to wrap to the last value, 2
    with pytest.raises(ValueError, match=r"variable 1 \('v1'\) has L_1 = 2, got 2"):
        sp.values_of_digits([[0, 2]])  # used to raise a bare IndexError
    with pytest.raises(TypeError, match="^digits: expected integers"):
        sp.values_of_digits([[0.7, 1]])  # used to truncate to digit 0
    with pytest.raises(ValueError, match=r"variable 1 .* got -3"):
        sp.index([1, -3])


def test_index_conversion_refuses_instead_of_truncating_or_overflowing():
    sp = SearchSpace([[0, 1, 2], [5, 6]])
    with pytest.raises(ValueError, match=r"^index: must lie in \[0, 6\), got 1180591620717411303424"):
        sp.digits([1, 2**70])  # used to raise OverflowError
    with pytest.raises(TypeError, match="^index: expected integers, got float"):
        sp.digits(np.array([1.5], dtype=object))  # used to truncate to index 1
    with pytest.raises(TypeError, match="^index: expected integers"):
        sp.digits(True)
    assert sp.digits(np.array([5], dtype=object)).tolist() == [[2, 1]]


def test_digits_of_values_refuses_nan_and_bad_atol():
    sp = SearchSpace([[0, 1, 2], [5, 6]])
    with pytest.raises(ValueError, match="variable 'v0' has a value off its grid"):
        sp.digits_of_values([[math.nan, 5]])  # used to give digit 0
    for atol in (math.nan, -1.0):
        with pytest.raises(ValueError, match="^atol:"):
            sp.digits_of_values([[0, 5]], atol=atol)


def test_digits_range_and_refine_validate_their_arguments():
    sp = SearchSpace([[0, 1, 2], [5, 6]])
    with pytest.raises(TypeError, match=r"^start: expected an integer in \[0, 6\]"):
        sp.digits_range(0.5, 2)
    with pytest.raises(ValueError, match=r"^stop: expected an integer in \[0, 6\], got 7"):
        sp.digits_range(0, 7)
    for kw, name in (({"radius": math.nan, "step": 0.5}, "radius"), ({"radius": math.inf, "step": 0.5}, "radius"),
                     ({"radius": 1.0, "step": math.inf}, "step"), ({"radius": 1.0, "step": math.nan}, "step"),
                     ({"radius": 1.0, "step": 0.0}, "step")):
        with pytest.raises(ValueError, match=rf"^{name}: must be finite and positive"):
            sp.refine(0, **kw)
    with pytest.raises(ValueError, match="^center: values must be finite"):
        sp.refine([math.nan, 5.0], 1.0, 0.5)
