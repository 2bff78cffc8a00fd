"""Subject scaling: the thesis's own subject is reproduced exactly; other subjects' torques scale
as m g L; tracking quality is kept; out-of-range subjects are clear errors."""
import numpy as np
import pytest

import sts_pin
from sts_pin import cli
from sts_pin.params import SimulationConfig
from sts_pin.subject import scale_subject


def test_own_subject_is_the_same_config(default_run):
    config = SimulationConfig()
    assert scale_subject(config, 1.72, 72.6, 1) is config
    again = sts_pin.simulate(scale_subject(config, 1.72, 72.6))
    np.testing.assert_array_equal(again.tau_net, default_run.tau_net)


def test_scaled_body_follows_the_rule():
    config = SimulationConfig()
    tall = scale_subject(config, 1.90, 95.0)
    kl, km = 1.90 / 1.72, 95.0 / 72.6
    for a, b in zip(config.body.links, tall.body.links):
        assert b.length == pytest.approx(a.length * kl) and b.com_x == pytest.approx(a.com_x * kl)
        assert b.mass == pytest.approx(a.mass * km)
        np.testing.assert_allclose(b.inertia, np.array(a.inertia) * km * kl ** 2)
    assert tall.body.subject_mass == 95.0 and tall.body.stature == 1.90
    np.testing.assert_allclose(tall.model_a.pid.kp, np.array(config.model_a.pid.kp) * km * kl ** 2)
    assert tall.model_v.com_stiffness == pytest.approx(config.model_v.com_stiffness * km)
    two = scale_subject(config, legs=2)
    assert two.body.link("thigh").mass == 2 * config.body.link("thigh").mass
    assert two.body.link("hat").mass == config.body.link("hat").mass
    assert two.body.subject_mass == 72.6


@pytest.mark.parametrize("height, mass", [(1.55, 50.0), (1.90, 95.0)])
def test_torques_scale_as_m_g_l_and_tracking_is_kept(default_run, height, mass):
    run = sts_pin.simulate(scale_subject(SimulationConfig(), height, mass))
    factor = (mass / 72.6) * (height / 1.72)
    for joint in ("ankle", "knee"):
        ref = default_run.summary["peak_net_torque"][joint]["max_N_m"]
        assert run.summary["peak_net_torque"][joint]["max_N_m"] == pytest.approx(ref * factor, rel=0.05)
    ref = default_run.summary["peak_net_torque"]["hip"]["min_N_m"]
    assert run.summary["peak_net_torque"]["hip"]["min_N_m"] == pytest.approx(ref * factor, rel=0.05)
    for joint, err in run.summary["max_tracking_error_deg"].items():
        assert err == pytest.approx(default_run.summary["max_tracking_error_deg"][joint], rel=0.25)
    assert run.summary["outcome"]["stood_up"]
    assert run.summary["subject"]["height_m"] == height


@pytest.mark.parametrize("args, words", [
    (["--height", "0.9"], "subject.height must be in [1, 2.3] m"),
    (["--height", "2.5"], "subject.height must be in [1, 2.3] m"),
    (["--mass", "19"], "subject.mass must be in [20, 250] kg"),
    (["--mass", "300"], "subject.mass must be in [20, 250] kg"),
    (["--legs", "3"], "invalid choice"),
])
def test_subjects_out_of_range(tmp_path, capsys, args, words):
    assert cli.main(["simulate", "--out", str(tmp_path / "never")] + args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err
    assert not (tmp_path / "never").exists()
