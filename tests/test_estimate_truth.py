"""What an observer was told of a simulated log's f_dis, and the estimate figure built on it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _figure_checks import texts_outside
from matplotlib.backends.backend_agg import FigureCanvasAgg
from numpy.testing import assert_allclose

import ndo_pin
import ndo_pin.sim as sim
from ndo_pin.errors import InvalidInputError
from ndo_pin.estimation.figure import estimate_figure
from ndo_pin.estimation.truth import told_disturbance
from ndo_pin.logs import record


def _heavier(model, factor):
    true = model.copy()
    for i in range(1, true.njoints):
        inertia = true.inertias[i]
        true.inertias[i] = type(inertia)(
            factor * inertia.mass, inertia.lever, factor * inertia.inertia
        )
    return true


@pytest.fixture(scope="module")
def true_arm_log(arm3r):
    """arm3r 20 % heavier than its URDF, with the friction of case 2 and no payload."""
    true = _heavier(arm3r, 1.2)
    scenario = dataclasses.replace(sim.FRICTION_PAYLOAD, payload=None, plant_model=true)
    return true, record(sim.simulate(scenario, duration=1.5), arm3r, rate=500.0)


def test_an_observer_told_the_true_model_and_friction_is_left_with_nothing(true_arm_log, arm3r):
    true, log = true_arm_log
    friction = sim.FRICTION_PAYLOAD.friction
    left = log.f_dis - told_disturbance(log, true, friction, arm3r)
    inner = (log.t > 0.1) & (log.t < log.t[-1] - 0.1)  # the filter's edges
    scale = np.abs(log.f_dis[inner]).max()
    assert scale > 10.0  # a disturbance worth telling
    assert np.abs(left[inner]).max() < 0.02 * scale
    only_friction = log.f_dis - told_disturbance(log, arm3r, friction)
    assert np.abs(only_friction[inner]).max() > 0.1 * scale  # the model error is left


def test_told_refuses_a_log_without_velocities(true_arm_log, arm3r):
    _, log = true_arm_log
    bare = ndo_pin.JointLog.from_arrays(log.t, log.q, log.tau, None, log.joint_names)
    with pytest.raises(InvalidInputError, match="no velocities"):
        told_disturbance(bare, arm3r)


def test_the_figure_compares_f_hat_with_what_it_was_left_and_keeps_its_legend_off_the_data(
    arm3r,
):
    log = record(sim.simulate(sim.FRICTION_PAYLOAD, duration=0.6), arm3r, rate=500.0)
    friction = sim.FRICTION_PAYLOAD.friction
    estimate = ndo_pin.estimate(ndo_pin.MomentumObserver(arm3r, 45.0, friction=friction), log)
    fig = estimate_figure(estimate, log, told=told_disturbance(log, arm3r, friction))
    top = fig.axes[0]
    labels = [line.get_label() for line in top.lines]
    assert labels == ["true f_dis − what the observer was told", r"$\hat f$"]
    # the truth drawn holds the payload (2 kg at the tip) and excludes the told friction
    shown = top.lines[0].get_ydata()
    assert_allclose(shown, log.f_dis[:, 0] + friction.torque(log.dq)[:, 0], atol=1e-12)
    assert texts_outside(fig) == []
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    legend = top.get_legend().get_window_extent(renderer)
    assert legend.y0 >= top.get_window_extent(renderer).y1 - 1.0  # above the panel
    untold = estimate_figure(estimate, log)
    assert untold.axes[0].lines[0].get_label() == "true f_dis (all of it)"
    with pytest.raises(InvalidInputError, match="expected told of shape"):
        estimate_figure(estimate, log, told=np.zeros((2, 3)))
