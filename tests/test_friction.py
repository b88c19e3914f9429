"""ndo_pin.friction: the one friction law the plant and the observers share."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ndo_pin.errors import InvalidInputError
from ndo_pin.friction import JointFriction, friction_function, friction_torque


def test_torque_is_coulomb_plus_viscous_plus_offset():
    friction = JointFriction([2.0, 1.0], [0.5, 0.0], [0.1, -0.2], velocity_scale=0.05)
    dq = np.array([0.03, -1.0])
    expected = [2.0 * np.tanh(0.6) + 0.5 * 0.03 + 0.1, -1.0 * np.tanh(20.0) - 0.2]
    np.testing.assert_allclose(friction.torque(dq), expected, rtol=0, atol=1e-15)
    band = JointFriction((2.0, 1.0), (0.0, 0.0), form="band", velocity_scale=0.1)
    np.testing.assert_allclose(band.torque([0.05, -3.0]), [1.0, -1.0], rtol=0, atol=1e-15)


def test_offset_defaults_to_zeros_and_batches_match_rows():
    friction = JointFriction((1.0, 2.0, 3.0), (0.1, 0.2, 0.3))
    assert friction.offset == (0.0, 0.0, 0.0)
    batch = np.random.default_rng(0).normal(size=(50, 3))
    rows = np.array([friction.torque(row) for row in batch])
    np.testing.assert_array_equal(friction.torque(batch), rows)
    np.testing.assert_array_equal(friction_torque(friction, batch), rows)


def test_dict_round_trip_through_json():
    friction = JointFriction([2.0, 1.5], [0.3, 0.1], [0.2, 0.0], form="band", velocity_scale=0.02)
    again = JointFriction.from_dict(json.loads(json.dumps(friction.to_dict())))
    assert again == friction
    assert JointFriction.from_dict({"coulomb": [1.0], "viscous": [2.0]}).offset == (0.0,)


def test_any_callable_is_a_friction_model():
    def law(dq):
        return 3.0 * np.asarray(dq) ** 3

    np.testing.assert_allclose(friction_torque(law, [1.0, -2.0]), [3.0, -24.0], atol=0)
    np.testing.assert_allclose(
        friction_torque(law, [[1.0, 0.0], [2.0, 1.0]]), [[3.0, 0.0], [24.0, 3.0]], atol=0
    )
    np.testing.assert_array_equal(friction_torque(None, [1.0, 2.0]), [0.0, 0.0])


def test_bad_input_says_what_was_expected():
    with pytest.raises(InvalidInputError, match="form in"):
        JointFriction((1.0,), (1.0,), form="sign")
    with pytest.raises(InvalidInputError, match="as many coulomb, viscous and offset"):
        JointFriction((1.0, 1.0), (1.0, 1.0), (0.0,))
    with pytest.raises(InvalidInputError, match=">= 0"):
        JointFriction((-1.0,), (1.0,))
    with pytest.raises(InvalidInputError, match="velocity_scale > 0"):
        JointFriction((1.0,), (1.0,), velocity_scale=0.0)
    with pytest.raises(InvalidInputError, match=r"missing \['viscous'\] and unknown \['mu'\]"):
        JointFriction.from_dict({"coulomb": [1.0], "mu": 2})
    with pytest.raises(InvalidInputError, match="shape \\(2,\\)"):
        friction_torque(lambda dq: [1.0], [0.0, 0.0])


@pytest.mark.parametrize("form", ["tanh", "band"])
def test_friction_function_is_friction_torque_bit_for_bit(form):
    rng = np.random.default_rng(7)
    friction = JointFriction(rng.random(4), rng.random(4), rng.standard_normal(4), form, 0.05)
    law = friction_function(friction)
    for dq in (*rng.standard_normal((50, 4)) * 0.1, np.array([-0.0, 0.0, 0.05, -1e-300])):
        assert law(dq).tobytes() == friction_torque(friction, dq).tobytes()
    assert friction_function(None) is None
    callable_law = friction_function(lambda dq: 2.0 * dq)
    np.testing.assert_array_equal(callable_law(np.array([1.0, -3.0])), [2.0, -6.0])
    with pytest.raises(InvalidInputError, match="expected the friction callable to return"):
        friction_function(lambda dq: [1.0])(np.zeros(2))
