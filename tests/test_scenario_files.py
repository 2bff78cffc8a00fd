"""TOML scenario files: every run writes its resolved scenario.toml, which repeats it bit for bit."""
import pytest

from sts_pin import cli
from sts_pin.params import SimulationConfig
from sts_pin.paramtree import from_toml, to_toml

FILES = ("joint_angles.csv", "joint_torques.csv", "com.csv", "motion.mot", "moments.sto", "scenario.toml")


def test_toml_round_trip_is_exact():
    config = cli.apply_override(SimulationConfig(), "model_a.pid.kp=(5.1e4,4e4,3.3e4)")
    config = cli.apply_override(config, "model_a.seat.enabled=false")
    assert from_toml(to_toml(config)) == config
    assert from_toml(to_toml(SimulationConfig())) == SimulationConfig()


def test_resolved_scenario_repeats_the_run_bit_for_bit(tmp_path):
    first, again = tmp_path / "first", tmp_path / "again"
    assert cli.main(["simulate", "--out", str(first), "--t-end", "1.5", "--set", "body.hat.mass=46.5",
                     "--set", "model_v.learned_damping=(60,3,5)"]) == 0
    assert cli.main(["simulate", "--out", str(again), "--config", str(first / "scenario.toml")]) == 0
    for name in FILES:
        assert (first / name).read_bytes() == (again / name).read_bytes(), name
    text = (first / "scenario.toml").read_text()
    assert "learned_damping = [\n    60.0," in text and "t_end = 1.5" in text


@pytest.mark.parametrize("content, words", [
    ('[model_a.seat]\nstiffness = "soft"\n', ["model_a.seat.stiffness expects a number"]),
    ("[model_a.seet]\nstiffness = 1\n", ["model_a.seet: unknown parameter"]),
    ("[model_a\n", ["not valid TOML"]),
    ("[solver]\nrtol = 1.0\n", ["solver.rtol must be in [1e-12, 0.01]"]),
    ("[[body.links]]\nname = 'foot'\n", ["body.links expects 4 links"]),
])
def test_bad_scenarios(tmp_path, capsys, content, words):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    assert cli.main(["simulate", "--out", str(tmp_path / "never"), "--config", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"sts-pin: error: --config {path}")
    for w in words:
        assert w in err
    assert not (tmp_path / "never").exists()
