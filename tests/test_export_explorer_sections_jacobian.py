"""The multi-section explorer's forward map with its Jacobian (forwardJacobian, run by node)
against statics.section_chain_scalar.forward_jacobian_scalar, on the 2-section test map."""

from __future__ import annotations

import numpy as np

from _browser import needs_node, node_model
from bendmap.export.explorer_sections import explorer_data_from_sections_map
from bendmap.export.explorer_sections_inverse import SECTIONS_INVERSE
from bendmap.export.explorer_sections_jacobian import SECTIONS_JACOBIAN
from bendmap.export.explorer_sections_script import SECTIONS_MODEL
from bendmap.statics.section_chain_scalar import forward_jacobian_scalar

#: (T_l, T_s) of both sections [g]: bending, releasing across, at rest, one section tensioned.
POINTS = [([617.0, 892.0], [1433.8, 892.2]), ([609.0, 183.0], [257.5, 131.8]),
          ([300.0, 300.0], [300.0, 300.0]), ([400.0, 400.0], [900.0, 700.0]),
          ([249.0, 784.0], [678.4, 798.7]), ([500.0, 200.0], [500.0, 1200.0])]


def test_the_inverse_carries_the_jacobian():
    assert "function forwardJacobian(" in SECTIONS_JACOBIAN
    assert SECTIONS_JACOBIAN in SECTIONS_INVERSE


@needs_node
def test_forward_jacobian_equals_python(sections2):
    smap = sections2[1]
    got = node_model(SECTIONS_MODEL, explorer_data_from_sections_map(smap),
                     "P.map((p) => forwardJacobian(p[0], p[1]))", {"P": POINTS})
    moved = 0
    for (tl, ts), js in zip(POINTS, got, strict=True):
        theta, bends, jac = forward_jacobian_scalar(smap.chain, tl, ts)
        np.testing.assert_allclose(js["theta"], theta, rtol=0, atol=1e-9)
        np.testing.assert_allclose(js["bends"], bends, rtol=0, atol=1e-9)
        np.testing.assert_allclose(js["jac"], jac, rtol=1e-9, atol=1e-12)
        moved += bool(np.any(np.asarray(jac) != 0))
    assert moved >= 3  # the points exercise nonzero derivatives, not only rest
