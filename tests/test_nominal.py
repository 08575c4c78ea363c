import numpy as np
import pytest

from obs_mujoco.errors import ModelError
from obs_mujoco.nominal import Mismatch, NominalModel, cross_check
from obs_mujoco.plants import load_model
from obs_mujoco.chapters.demo_pendulum.model import MJCF, DoublePendulum


def test_pinocchio_matches_mujoco_at_random_states():
    nom = NominalModel.from_mjcf(MJCF)
    res = cross_check(load_model(MJCF), nom, samples=200)
    assert res.max_M < 1e-9 and res.max_bias < 1e-9 and res.max_gravity < 1e-9


def test_gravity_is_copied_from_the_mjcf():
    nom = NominalModel.from_mjcf(MJCF)
    np.testing.assert_allclose(nom.model.gravity.linear, [0, -9.81, 0])
    nom.model.gravity.linear = np.array([0, 0, -9.81])  # what the parser alone would give
    assert cross_check(load_model(MJCF), nom, samples=20).max_gravity > 1.0


def test_pinocchio_matches_the_analytic_double_pendulum():
    nom, book = NominalModel.from_mjcf(MJCF), DoublePendulum()
    rng = np.random.default_rng(1)
    for _ in range(50):
        q, v = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-2, 2, 2)
        np.testing.assert_allclose(nom.M(q), book.M(q), atol=1e-12)
        np.testing.assert_allclose(nom.bias(q, v), book.bias(q, v), atol=1e-12)


def test_mass_scale_mismatch_scales_the_model():
    nom, scaled = NominalModel.from_mjcf(MJCF), NominalModel.from_mjcf(MJCF, Mismatch(0.9))
    q, v = np.array([0.3, -0.7]), np.array([0.5, 1.1])
    np.testing.assert_allclose(scaled.M(q), 0.9 * nom.M(q), atol=1e-12)
    np.testing.assert_allclose(scaled.bias(q, v), 0.9 * nom.bias(q, v), atol=1e-12)


def test_payload_adds_a_point_mass_at_the_tip():
    nom = NominalModel.from_mjcf(MJCF)
    heavy = NominalModel.from_mjcf(MJCF, Mismatch(payload=("link2", 0.3, (0.4, 0.0, 0.0))))
    q = np.zeros(2)
    # a point mass at 0.4 m on link 2 (0.9 m from joint 1 when straight)
    np.testing.assert_allclose(heavy.M(q) - nom.M(q), 0.3 * np.array([[0.81, 0.36], [0.36, 0.16]]),
                               atol=1e-12)
    np.testing.assert_allclose(heavy.gravity(q) - nom.gravity(q), [0.3 * 9.81 * 0.9,
                                                                    0.3 * 9.81 * 0.4], atol=1e-12)


def test_mismatch_values_and_names_are_checked():
    with pytest.raises(ModelError, match="must be > 0, got -1"):
        Mismatch(mass_scale=-1.0)
    with pytest.raises(ModelError, match="body 'hand', which does not exist; valid: link1, link2"):
        NominalModel.from_mjcf(MJCF, Mismatch(body_scale={"hand": 1.1}))
    with pytest.raises(ModelError, match="MJCF file not found"):
        NominalModel.from_mjcf("missing.xml")


@pytest.mark.parametrize("mjcf", [MJCF, "tlfm_lumped_N2_payload0145.xml", "ch07_planar3r.xml"])
def test_rnea_and_aba_agree_with_the_mass_matrix_and_bias(mjcf):
    """inverse_dynamics (RNEA) = M a + bias and forward_dynamics (ABA) = M^-1 (tau - bias),
    armature included, to 1e-12 relative; and they invert each other."""
    nom = NominalModel.from_mjcf(mjcf)
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, v, a = (rng.normal(size=nom.nv) for _ in range(3))
        tau = nom.M(q) @ a + nom.bias(q, v)
        assert np.abs(nom.inverse_dynamics(q, v, a) - tau).max() <= 1e-12 * np.abs(tau).max()
        assert np.abs(nom.forward_dynamics(q, v, tau) - a).max() <= 1e-12 * np.abs(a).max()


def test_a_formula_model_has_the_same_two_maps():
    p = DoublePendulum()
    q, v, a = np.array([0.3, -0.7]), np.array([1.1, 0.4]), np.array([-2.0, 0.5])
    tau = p.inverse_dynamics(q, v, a)
    assert np.allclose(tau, p.M(q) @ a + p.bias(q, v), rtol=0, atol=1e-14)
    assert np.allclose(p.forward_dynamics(q, v, tau), a, rtol=0, atol=1e-12)
    pin_model = NominalModel.from_mjcf(MJCF)   # and Pinocchio agrees with the formula
    assert np.allclose(pin_model.inverse_dynamics(q, v, a), tau, rtol=0, atol=1e-9)
