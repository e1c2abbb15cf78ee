"""The fast paths give what the slow ones give: the numba cost kernel against the NumPy
cost model, the exact search against the naive one on polygon instances with attributes,
and the scan kernel's bounds against the assignment."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.matching.bounds import _Bounder, _Candidates
from host.matching.cost import _Problem
from host.matching.mrm import match
from tests.strategies import mrm_instances
from tests.strategies_matching import polygon_instances


def problem(model, data, **kw):
    opts = dict(s_a=5.5, weights=None, length=0.0, model_term=False, criterion="mrm")
    opts.update(kw)
    return _Problem(model, data, **opts)


@given(mrm_instances(attributes=True, kinds=True), st.floats(-3.2, 3.2), st.floats(0.3, 3),
       st.sampled_from(["mrm", "mse"]), st.booleans())
def test_the_numba_cost_kernel_equals_the_numpy_cost_model(instance, theta, s, criterion,
                                                          term):
    model, data = instance
    p = problem(model, data, criterion=criterion, model_term=term)
    z = s * complex(np.cos(theta), np.sin(theta))
    t = complex(3.0, -7.0)
    np.testing.assert_allclose(p.cost_matrix(z, t), p.cost_matrix_numpy(z, t), rtol=0,
                               atol=1e-12)


@given(polygon_instances(max_model=8, max_clutter=4))
def test_exact_equals_naive_in_bits_and_pair_costs_on_polygons(instance):
    model, scene = instance
    exact, naive = match(model, scene), match(model, scene, method="naive")
    assert exact.bits == pytest.approx(naive.bits, abs=1e-9)
    assert sum(exact.pair_bits) + (len(scene) - exact.n_matched) * 5.5 == pytest.approx(
        sum(naive.pair_bits) + (len(scene) - naive.n_matched) * 5.5, abs=1e-9)
    assert exact.assignments <= naive.assignments


@given(mrm_instances(attributes=True, kinds=True), st.booleans())
def test_every_scanned_bound_is_below_the_candidates_size(instance, split):
    model, data = instance
    p = problem(model, data)
    cands = _Candidates(p)
    bounder = _Bounder(p, cands, split)
    _, ks, aa, bb, lb, met = bounder.scan(0, len(cands.ii), np.inf)
    assert met == len(ks) == cands.count()
    for q in range(len(ks)):
        k = int(cands.pair_order[ks[q]])
        z = cands.dm[k] / (p.dz[bb[q]] - p.dz[aa[q]])
        bits, _, _ = p.assignment(p.cost_matrix(z, p.mz[cands.ii[k]] - z * p.dz[aa[q]]))
        assert lb[q] <= bits + 1e-9


@given(mrm_instances(attributes=True, kinds=True), st.floats(0.2, 2), st.floats(1.0, 3),
       st.booleans(), st.booleans(), st.integers(1, 50))
def test_every_candidate_at_once_is_for_model_pair_over_all_pairs(instance, lo, ratio, scale,
                                                                  rotation, block):
    """The vectorised candidates of the approximate search (with the scale window's binary
    search) are, in order and bit for bit, those of the per-pair reference."""
    model, data = instance
    p = problem(model, data)
    cands = _Candidates(p, scale=(lo, lo * ratio) if scale else None,
                        rotation=(0.0, 2.0) if rotation else None)
    ks, sel, z, t = cands.every(block=block)
    ref_k, ref_sel, ref_z, ref_t = [], [], [], []
    for k in range(len(cands.ii)):
        s, zz, tt = cands.for_model_pair(k)
        ref_k += [k] * len(s)
        ref_sel += s.tolist()
        ref_z += zz.tolist()
        ref_t += tt.tolist()
    assert ks.tolist() == ref_k and sel.tolist() == ref_sel
    assert z.tolist() == ref_z and t.tolist() == ref_t
