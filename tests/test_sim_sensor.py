"""The wrist sensor's disturbances: drift, a bias step at each grasp, a wrong payload in the
gravity compensation, a cable's pull. Each is off by default, measurable when on, recorded."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from segdmp import quaternion, sim
from segdmp.sim import CellConfig, SensorModel
from segdmp.sim._sensor import CABLE_ANCHOR_IN_SENSOR_M, WristSensor

DT_S = 1.0 / 125.0
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])


def _series(sensor: WristSensor, n: int, rotation=TOOL_DOWN) -> np.ndarray:
    return np.array([sensor.sample(np.zeros(6), k * DT_S, rotation) for k in range(n)])


def test_a_default_sensor_has_no_disturbances_and_stores_what_it_always_stored():
    model = SensorModel()
    assert not model.disturbed
    assert set(model.to_dict()) == {
        "noise_force_N",
        "noise_torque_Nm",
        "bias_force_N",
        "bias_torque_Nm",
    }
    assert WristSensor(model, 3).draws() is None
    # the cell's stored form, and so every recording's metadata, is what it was
    assert set(CellConfig("usb").to_dict()["sensor"]) == set(model.to_dict())


def test_a_disturbance_leaves_the_noise_and_the_bias_as_they_were():
    plain = _series(WristSensor(SensorModel(), 11), 200)
    drifting = WristSensor(SensorModel(drift_force_N_per_s=0.05), 11)
    series = _series(drifting, 200)
    t = np.arange(200)[:, None] * DT_S
    np.testing.assert_allclose(series - drifting.drift_per_s * t, plain, atol=1e-12)


def test_the_drift_grows_linearly_at_the_rate_it_drew():
    model = SensorModel(0.0, 0.0, 0.0, 0.0, drift_force_N_per_s=0.02, drift_torque_Nm_per_s=0.002)
    sensor = WristSensor(model, 5)
    series = _series(sensor, 1250)
    rate = np.asarray(sensor.draws()["drift_per_s"])
    t = np.arange(1250) * DT_S
    np.testing.assert_allclose(series, np.outer(t, rate), atol=1e-12)
    assert np.all(np.abs(rate[:3]) > 0.0) and np.all(np.abs(rate[:3]) < 0.1)
    # another seed, another drift
    assert not np.allclose(WristSensor(model, 6).drift_per_s, sensor.drift_per_s)


def test_each_grasp_steps_the_bias_and_is_recorded():
    sensor = WristSensor(SensorModel(0.0, 0.0, 0.0, 0.0, grasp_bias_force_N=1.0), 2)
    before = sensor.sample(np.zeros(6), 1.0)
    np.testing.assert_array_equal(before, np.zeros(6))
    sensor.grasped(1.5)
    after = sensor.sample(np.zeros(6), 2.0)
    sensor.grasped(4.0)
    regrasped = sensor.sample(np.zeros(6), 5.0)
    steps = sensor.draws()["grasp_bias_steps"]
    assert [s["time_s"] for s in steps] == [1.5, 4.0]
    np.testing.assert_allclose(after, steps[0]["step"])
    np.testing.assert_allclose(regrasped, np.add(steps[0]["step"], steps[1]["step"]))
    assert np.linalg.norm(after[:3]) > 0.0 and np.all(after[3:] == 0.0)
    # a sensor without a grasp bias draws no step
    still = WristSensor(SensorModel(drift_force_N_per_s=0.01), 2)
    still.grasped(1.0)
    assert still.draws()["grasp_bias_steps"] == []


def test_the_compensation_assumes_the_payload_it_drew():
    exact = WristSensor(SensorModel(), 4)
    mass, com = exact.assumed_payload(0.05, np.array([0.0, 0.0, 0.1]))
    assert mass == 0.05 and np.array_equal(com, [0.0, 0.0, 0.1])
    wrong = WristSensor(SensorModel(payload_mass_error=0.2, payload_com_error_m=0.01), 4)
    mass, com = wrong.assumed_payload(0.05, np.array([0.0, 0.0, 0.1]))
    draws = wrong.draws()
    assert mass == pytest.approx(0.05 * draws["payload_mass_factor"])
    np.testing.assert_allclose(com - [0.0, 0.0, 0.1], draws["payload_com_error_m"])
    assert mass != 0.05 and 0.0 < np.linalg.norm(com - [0.0, 0.0, 0.1]) < 0.1


def test_the_cable_pulls_with_its_spread_and_time_constant_at_the_connector():
    sigma, tau = 1.5, 0.5
    model = SensorModel(0.0, 0.0, 0.0, 0.0, cable_force_N=sigma, cable_time_constant_s=tau)
    sensor = WristSensor(model, 9)
    n = 60_000  # 480 s, about a thousand time constants
    series = _series(sensor, n, np.eye(3))
    force = series[:, :3]
    assert np.std(force, axis=0) == pytest.approx(np.full(3, sigma), rel=0.15)
    lag = round(tau / DT_S)
    correlation = [np.corrcoef(force[:-lag, i], force[lag:, i])[0, 1] for i in range(3)]
    assert correlation == pytest.approx(np.full(3, math.exp(-1.0)), abs=0.08)
    # the torque of a pull at the connector
    np.testing.assert_allclose(series[:, 3:], np.cross(CABLE_ANCHOR_IN_SENSOR_M, force), atol=1e-12)
    # the pull is a base-frame force: the tool's orientation turns it
    turned = WristSensor(model, 9)
    rotation = quaternion.to_matrix(quaternion.exp([0.0, 0.0, 0.7]))
    first = turned.sample(np.zeros(6), 0.0, rotation)
    np.testing.assert_allclose(first[:3], rotation.T @ series[0, :3], atol=1e-12)
    # a second sample in the same tick draws nothing
    np.testing.assert_array_equal(turned.sample(np.zeros(6), 0.0, rotation), first)
    with pytest.raises(ValueError, match="needs the tool's rotation"):
        WristSensor(model, 9).sample(np.zeros(6), 0.0)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("drift_force_N_per_s", 2.0, "from 0 to 1 N/s"),
        ("drift_torque_Nm_per_s", -0.01, "from 0 to 0.1 N m/s"),
        ("grasp_bias_force_N", math.nan, "from 0 to 10 N"),
        ("payload_mass_error", 1.5, "from 0 to 1$"),
        ("payload_com_error_m", 0.5, "from 0 to 0.1 m"),
        ("cable_force_N", True, "from 0 to 10 N"),
        ("cable_time_constant_s", 0.0, "above 0 to 60 s"),
    ],
)
def test_a_bad_disturbance_is_refused_with_its_field_and_unit(field, value, message):
    with pytest.raises(ValueError, match=f"SensorModel.{field} = .*{message}"):
        SensorModel(**{field: value})


@given(
    st.fixed_dictionaries(
        {},
        optional={
            "drift_force_N_per_s": st.floats(0.0, 1.0),
            "grasp_bias_torque_Nm": st.floats(0.0, 1.0),
            "payload_mass_error": st.floats(0.0, 1.0),
            "payload_com_error_m": st.floats(0.0, 0.1),
            "cable_force_N": st.floats(0.0, 10.0),
            "cable_time_constant_s": st.floats(0.01, 60.0),
        },
    )
)
def test_a_disturbed_cell_round_trips_through_json(fields):
    config = CellConfig("usb", sensor=SensorModel(**fields))
    stored = json.loads(json.dumps(config.to_dict()))
    assert CellConfig.from_dict(stored) == config


@pytest.mark.slow
def test_a_teaching_with_every_disturbance_records_them_and_keeps_its_labels():
    model = SensorModel(
        drift_force_N_per_s=0.01,
        drift_torque_Nm_per_s=0.0005,
        grasp_bias_force_N=0.5,
        grasp_bias_torque_Nm=0.02,
        payload_mass_error=0.2,
        payload_com_error_m=0.005,
        cable_force_N=0.3,
    )
    demo = sim.teach("usb", seed=0, sensor=model)
    assert demo.metadata["outcome"]["success"], demo.metadata["outcome"]
    assert CellConfig.from_metadata(demo.metadata).sensor == model
    draws = demo.metadata["sensor_draws"]
    # one grasp, one step: when the closing pads took the plug, after the button was pressed
    (step,) = draws["grasp_bias_steps"]
    (close_s,) = [e.t_s for e in sim.gripper_events_of(demo) if e.kind == "close"]
    assert close_s <= step["time_s"] <= close_s + 1.0
    # the labels come from the cell, not the sensor: the insertion is still there
    assert len(demo.insertion_intervals) == 1
    start, end = sim.insertion_window_of(demo)
    assert step["time_s"] < start < end
