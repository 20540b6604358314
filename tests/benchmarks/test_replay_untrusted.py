"""replay on logs it cannot trust: a cut-short log is verified over its prefix, a hostile config is refused."""

from __future__ import annotations

import dataclasses
import json
import struct
import warnings

import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.benchmarks.replay import checked_config, plant_model, settings, summary, verify
from armbench.cli import main
from armbench.record import LogLimitError, LogReadError, Recorder, TruncatedLogWarning, read_log


@pytest.fixture(scope="module")
def episode_log(tmp_path_factory):
    """A 0.6 s planar_2r run logged in small chunks: its path and its RunLog."""
    path = tmp_path_factory.mktemp("replay") / "run.mcap"
    run_episode(RunConfig("planar_2r", "pd_gravity", "circle", duration=0.6), log_path=path)
    return path, read_log(path)


def _relog(path, log, *, config=None, metadata=None):
    """Writes a copy of log with config.json and/or metadata replaced (same models, 5 logged steps)."""
    meta = {**settings(log), **(metadata or {})}
    model = plant_model(log)
    attachments = {k: ("application/x-mujoco-mjb", log.attachments[k]) for k in ("model.mjb", "controller_model.mjb")}
    state, ref = log.topics["/armbench/state"], log.topics["/armbench/reference"]
    with Recorder(path, model, model_xml=log.model_xml, config=log.config if config is None else config,
                  metadata=meta, attachments=attachments) as rec:  # fmt: skip
        for k in range(5):
            rec.log_step(state["t"][k], state["qpos"][k], state["qvel"][k], q=state["q"][k], qd=state["qd"][k],
                         tau=state["tau"][k], q_ref=ref["q_ref"][k], qd_ref=ref["qd_ref"][k],
                         qdd_ref=ref["qdd_ref"][k], signals={"act_time": 0.0})  # fmt: skip
    return read_log(path)


def test_verify_of_a_cut_short_log_compares_its_prefix_and_says_so(tmp_path, episode_log, capsys):
    """Before, a cut log found every difference 0 and still said DIFFERENT; now it says which steps it compared."""
    path, _ = episode_log
    raw = path.read_bytes()
    chunks = []
    pos = 8
    while pos + 9 <= len(raw):
        opcode, length = struct.unpack_from("<BQ", raw, pos)
        if opcode == 0x06:
            chunks.append((pos, length))
        pos += 9 + length
    start, length = chunks[len(chunks) // 2]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(raw[:start + 9 + length // 2])
    with pytest.warns(TruncatedLogWarning):
        log = read_log(cut)
    result = verify(log)
    assert not result.complete and result.steps_logged < result.steps_simulated == 600
    assert result.identical and not any(result.max_abs_difference.values())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedLogWarning)
        assert main(["replay", str(cut), "--verify"]) == 0
    out = capsys.readouterr().out
    assert "incomplete (cut short)" in out and "verify: identical (the logged prefix)" in out


@pytest.mark.parametrize("change, match", [
    ({"duration": 1e12}, "differs from the metadata"),
    ({"duration": float("nan")}, "duration = 'nan' is not null or a finite time"),
    ({"control_period": -0.001}, "control_period = '-0.001' is not"),
    ({"seed": -1}, r"seed = '-1' is not an integer"),
    ({"gains": {"kp": "fast"}}, "gains = .* is not a map"),
    ({"robot": 3}, "robot = '3' is not a robot name"),
    ({"initial_noise": float("inf")}, "initial_noise = 'inf' is not"),
    ({"bogus": 1}, r"unknown run configuration key\(s\) \['bogus'\]"),
])  # fmt: skip
def test_verify_refuses_a_bad_configuration_before_running_it(tmp_path, episode_log, change, match):
    """config.json is checked like user input: types, finiteness, ranges, agreement with the metadata."""
    _, log = episode_log
    config = json.dumps({**log.config, **change}).encode()  # NaN and Infinity as JSON's extensions write them
    bad = dataclasses.replace(log, attachments={**log.attachments, "config.json": config})
    with pytest.raises(LogReadError, match=match):
        verify(bad)


def test_verify_refuses_an_episode_longer_than_max_steps_before_allocating(tmp_path, episode_log):
    """A log (config and metadata agreeing) of 10^12 s: refused by max_steps, not gigabytes of history."""
    _, log = episode_log
    bad = _relog(tmp_path / "long.mcap", log, config={**log.config, "duration": 1e12}, metadata={"duration": 1e12})
    with pytest.raises(LogLimitError, match="max_steps = .*ARMBENCH_LIMIT_MAX_STEPS"):
        checked_config(bad)


@pytest.mark.parametrize("metadata, match", [
    ({"joints": 7}, "'joints' is '7', not a non-empty list"),
    ({"joint_units": ["rad", "furlong"]}, "joint_units"),
    ({"control_period": "fast"}, "'control_period' is 'fast', not a finite time"),
])  # fmt: skip
def test_metadata_of_the_wrong_type_is_a_log_read_error(tmp_path, episode_log, metadata, match):
    """Metadata that replay relies on, garbled: a LogReadError naming the key (TypeError tracebacks before)."""
    _, log = episode_log
    bad = _relog(tmp_path / "meta.mcap", log, metadata=metadata)
    with pytest.raises(LogReadError, match=match):
        summary(bad)


def test_replay_of_a_fresh_log_still_summarises_and_verifies(episode_log, capsys):
    """The checks leave a genuine log alone."""
    path, log = episode_log
    assert main(["replay", str(path), "--verify"]) == 0
    assert "verify: identical" in capsys.readouterr().out
    assert np.isfinite(log.topics["/armbench/state"]["t"]).all()
