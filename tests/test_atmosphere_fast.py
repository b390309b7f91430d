"""parafill.atmosphere.density_array evaluates ambiance's US Standard Atmosphere 1976
on whole arrays: the very doubles of ambiance.Atmosphere(h).density."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from parafill.atmosphere import ALTITUDE_MAX_M, ALTITUDE_MIN_M, LAYER_BASES_M, density_array

ambiance = pytest.importorskip("ambiance")


def _ambiance(h: np.ndarray) -> np.ndarray:
    return np.asarray(ambiance.Atmosphere(h).density, dtype=float)


def test_equal_to_ambiance_on_every_layer_and_its_edges() -> None:
    rng = np.random.default_rng(11)
    bases = np.array([0.0, *LAYER_BASES_M])
    edges = np.concatenate([bases, np.nextafter(bases, -np.inf), np.nextafter(bases, np.inf),
                            [ALTITUDE_MIN_M, ALTITUDE_MAX_M, 80e3, 81e3]])
    h = np.concatenate([rng.uniform(ALTITUDE_MIN_M, ALTITUDE_MAX_M, 200_000),
                        rng.uniform(0.0, 4000.0, 20_000), edges])
    assert np.array_equal(density_array(h), _ambiance(h))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(ALTITUDE_MIN_M, ALTITUDE_MAX_M), min_size=1, max_size=40))
def test_equal_to_ambiance_on_any_altitudes(hs: list[float]) -> None:
    h = np.array(hs)
    got = density_array(h)
    assert np.array_equal(got, _ambiance(h))
    assert np.all(got > 0.0)


def test_sea_level_is_rho0() -> None:
    """rho0 = 1.225 kg/m^3 at 0 m (the standard's sea-level density, constants.RHO0)."""
    from parafill.constants import RHO0

    assert density_array(np.array([0.0]))[0] == pytest.approx(RHO0, rel=1e-5)
