"""The active-tissue layer profile on bodies whose answer is known by construction."""

from __future__ import annotations

import numpy as np

from softcoevo.anatomy import active_profile
from softcoevo.canvas import ACTIVE_MINUS, ACTIVE_PLUS, EMPTY, PASSIVE_SOFT


def _body() -> np.ndarray:
    return np.full((20, 8, 8), PASSIVE_SOFT, np.uint8)


def test_a_bottom_bilayer_two_layers_thick():
    m = _body()
    m[:, :, 0:2] = ACTIVE_PLUS
    p = active_profile(m)
    assert p["active_share_z"] == "1.000,1.000,0.000,0.000,0.000,0.000,0.000,0.000"
    # active z mean 0.5, body mean 3.5
    assert p["active_height"] == -3.0
    assert (p["band_lo"], p["band_hi"], p["band_layers"], p["band_contiguous"]) == (0, 1, 2, 1)


def test_a_top_layer_of_either_active_material_sits_above_the_centre():
    m = _body()
    m[:, :4, 7] = ACTIVE_PLUS
    m[:, 4:, 7] = ACTIVE_MINUS
    p = active_profile(m)
    assert p["active_height"] == 3.5
    assert (p["band_lo"], p["band_hi"]) == (7, 7)


def test_empty_sites_are_left_out_of_the_shares_and_the_centre():
    m = _body()
    m[:, :, 4:] = EMPTY  # a body four layers high: its centre is z = 1.5
    m[:, :4, 0] = ACTIVE_PLUS  # half of layer 0
    p = active_profile(m)
    assert p["active_share_z"].split(",")[:2] == ["0.500", "0.000"]
    assert p["active_height"] == -1.5
    assert p["band_layers"] == 1


def test_a_split_band_is_not_contiguous_and_no_active_tissue_has_no_band():
    m = _body()
    m[:, :, 1] = ACTIVE_PLUS
    m[:, :, 5] = ACTIVE_PLUS
    assert active_profile(m)["band_contiguous"] == 0
    q = active_profile(_body())
    assert (q["band_lo"], q["band_layers"], q["active_height"]) == (-1, 0, 0.0)
