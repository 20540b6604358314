"""Tests of armbench.record.Recorder, read back with read_log and the mcap library."""

import json
import math

import jsonschema
import mujoco
import numpy as np
import pytest
from mcap.reader import make_reader

from armbench.record import Recorder, read_log, schemas
from armbench.record.packing import FlatMessage
from armbench.record.scan import scan_mcap

from .conftest import CONFIG, METADATA, MODEL_XML, record, run

ARMBENCH_TOPICS = ("/armbench/state", "/armbench/reference", "/armbench/controller",
                   "/armbench/plant")


def _assert_bit_identical(actual: np.ndarray, expected: np.ndarray, name: str) -> None:
    assert actual.shape == expected.shape, name
    # Compare the bit patterns: exact, and NaN equals NaN.
    assert np.array_equal(actual.view(np.uint64), expected.view(np.uint64)), name


def test_round_trip_reads_back_every_array_bit_identically(tmp_path, model):
    """Round trip reads back every array bit identically."""
    written = record(tmp_path / "run.mcap", model, 300).arrays()
    log = read_log(tmp_path / "run.mcap")
    assert not log.truncated
    for topic in ARMBENCH_TOPICS:
        assert log.topics[topic].keys() == written[topic].keys()
        for name, expected in written[topic].items():
            _assert_bit_identical(log.topics[topic][name], expected, f"{topic} {name}")
    assert log.topics["/armbench/state"]["q"].shape == (300, 3)
    assert log.topics["/armbench/controller"]["error_norm"].shape == (300,)


def test_nan_and_infinity_are_logged_as_valid_json_and_read_back(tmp_path, model):
    """Nan and infinity are logged as valid json and read back."""
    written = record(tmp_path / "run.mcap", model, 50, nan_from=20).arrays()
    for message in scan_mcap(tmp_path / "run.mcap").messages:
        text = message.data.decode()
        assert "NaN" not in text and "Infinity" not in text
        json.loads(text, parse_constant=lambda token: pytest.fail(f"invalid JSON {token}"))
    log = read_log(tmp_path / "run.mcap")
    qdd_ref = log.topics["/armbench/reference"]["qdd_ref"]
    assert np.isnan(qdd_ref[20:, 0]).all()
    assert (qdd_ref[20:, 1] == np.inf).all() and (qdd_ref[20:, 2] == -np.inf).all()
    assert np.isnan(log.topics["/armbench/controller"]["error_norm"][20:]).all()
    _assert_bit_identical(qdd_ref[:20], written["/armbench/reference"]["qdd_ref"][:20], "finite")


def test_every_message_validates_against_its_channel_schema(tmp_path, model):
    """Every message validates against its channel schema."""
    record(tmp_path / "run.mcap", model, 100, nan_from=90)
    contents = scan_mcap(tmp_path / "run.mcap")
    validator_of = {cid: jsonschema.Draft202012Validator(json.loads(contents.schemas[c.schema_id].data))
                    for cid, c in contents.channels.items()}
    topics = set()
    for message in contents.messages:
        errors = [error.message for error in validator_of[message.channel_id].iter_errors(json.loads(message.data))]
        assert errors == [], contents.channels[message.channel_id].topic
        topics.add(contents.channels[message.channel_id].topic)
    assert topics == {*ARMBENCH_TOPICS, "/tf", "/scene"}
    names = {contents.schemas[c.schema_id].name for c in contents.channels.values()}
    assert names == {"armbench.JointState", "armbench.Reference", "armbench.ControllerSignals",
                     "armbench.PlantInfo", "foxglove.FrameTransforms", "foxglove.SceneUpdate"}


def test_the_foxglove_topics_carry_foxglove_s_published_schemas(tmp_path, model):
    """The log's /tf and /scene schemas are Foxglove's own documents (vendored), not a copy written here."""
    record(tmp_path / "run.mcap", model, 5)
    contents = scan_mcap(tmp_path / "run.mcap")
    by_topic = {c.topic: json.loads(contents.schemas[c.schema_id].data) for c in contents.channels.values()}
    assert by_topic["/tf"] == schemas.foxglove_schema("FrameTransforms")
    assert by_topic["/scene"] == schemas.foxglove_schema("SceneUpdate")


def test_every_armbench_schema_field_has_a_description(tmp_path, model):
    """Every armbench schema field has a description."""
    record(tmp_path / "run.mcap", model, 5)
    contents = scan_mcap(tmp_path / "run.mcap")
    for schema in contents.schemas.values():
        assert schema.encoding == "jsonschema"
        document = json.loads(schema.data)
        assert document["title"] == schema.name
        for name, field in document["properties"].items():
            assert field["description"], f"{schema.name}.{name}"


def test_attachments_and_metadata_make_the_log_self_contained(tmp_path, model):
    """Attachments and metadata make the log self contained."""
    path = tmp_path / "run.mcap"
    with Recorder(path, model, model_xml=MODEL_XML, config=CONFIG, metadata=METADATA) as rec:
        run(rec, model, 10)
        rec.close(summary={"rms_error": 0.125, "diverged": False, "max_tau": [2.0, 2.0, 1.5]})
    log = read_log(path)
    assert log.model_xml == MODEL_XML
    assert log.config == CONFIG
    assert log.run_metadata == {"armbench": "0.1.0", "robot": "record_test", "seed": "7",
                                "timestep": "0.001", "gains": '{"kp":[10.0,10.0,5.0]}'}
    assert log.outcome == {"status": "completed", "error": None, "steps": 10,
                           "summary": {"rms_error": 0.125, "diverged": False,
                                       "max_tau": [2.0, 2.0, 1.5]}}
    with open(path, "rb") as f:
        reader = make_reader(f)
        media = {a.name: a.media_type for a in reader.iter_attachments()}
    assert media == {"model.xml": "application/xml", "config.json": "application/json"}


def test_log_opens_with_the_mcap_library_reader_in_sim_time(tmp_path, model):
    """Log opens with the mcap library reader in sim time."""
    record(tmp_path / "run.mcap", model, 100)
    with open(tmp_path / "run.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        times = [(c.topic, m.log_time, m.publish_time)
                 for _, c, m in reader.iter_messages(topics=["/armbench/state"])]
    assert summary.statistics.message_count == 4 * 100 + 1 + len(
        read_log(tmp_path / "run.mcap").topics["/tf"]["t"])
    assert all(chunk.compression == "zstd" for chunk in summary.chunk_indexes)
    assert [t for _, t, _ in times] == [round(0.001 * (k + 1) * 1e9) for k in range(100)]
    assert all(log_time == publish for _, log_time, publish in times)


def test_tf_is_written_at_its_period_and_on_the_first_and_last_step(tmp_path, model):
    """Tf is written at its period and on the first and last step."""
    record(tmp_path / "run.mcap", model, 100, tf_period=0.01)
    tf = read_log(tmp_path / "run.mcap").topics["/tf"]
    # Steps end at 1, 2, ..., 100 ms: /tf at 1, 11, ..., 91 ms and at the last step, 100 ms.
    np.testing.assert_allclose(tf["t"], np.array([*range(1, 100, 10), 100]) * 1e-3)
    assert tf["base_link.translation"].shape == (11, 3)
    assert tf["fore_link.rotation"].shape == (11, 4)


def test_tf_poses_are_the_body_poses_of_the_logged_qpos(tmp_path, model):
    """mj_step leaves data.xpos one step behind qpos; /tf must match qpos and t."""
    written = record(tmp_path / "run.mcap", model, 40, tf_period=0.0).arrays()
    log = read_log(tmp_path / "run.mcap")
    data = mujoco.MjData(model)
    qpos = written["/armbench/state"]["qpos"]
    for k in (0, 17, 39):
        data.qpos[:] = qpos[k]
        mujoco.mj_kinematics(model, data)
        b = model.body("fore_link").id
        np.testing.assert_array_equal(log.topics["/tf"]["fore_link.translation"][k], data.xpos[b])
        w, x, y, z = data.xquat[b]
        np.testing.assert_array_equal(log.topics["/tf"]["fore_link.rotation"][k], [x, y, z, w])


@pytest.mark.parametrize("interrupt", [RuntimeError("controller blew up"), KeyboardInterrupt()])
def test_exception_in_the_with_block_leaves_a_complete_log_marked_interrupted(
        tmp_path, model, interrupt):
    """Exception in the with block leaves a complete log marked interrupted."""
    path = tmp_path / "run.mcap"
    with pytest.raises(type(interrupt)):
        with Recorder(path, model, model_xml=MODEL_XML, config=CONFIG, metadata=METADATA) as rec:
            run(rec, model, 25)
            raise interrupt
    log = read_log(path)
    assert not log.truncated
    assert log.outcome["status"] == "interrupted"
    assert log.outcome["steps"] == 25
    assert log.outcome["error"].startswith(type(interrupt).__name__)
    assert str(interrupt) in log.outcome["error"]
    assert log.topics["/armbench/state"]["t"].shape == (25,)


def test_close_is_idempotent_and_logging_after_it_raises(tmp_path, model):
    """Close is idempotent and logging after it raises."""
    rec = Recorder(tmp_path / "run.mcap", model, model_xml=MODEL_XML, config={}, metadata={})
    run(rec, model, 3)
    rec.close()
    rec.close(status="interrupted")
    assert rec.closed and read_log(tmp_path / "run.mcap").outcome["status"] == "completed"
    with pytest.raises(RuntimeError, match="closed"):
        run(rec, model, 1)


def test_unknown_status_is_rejected_with_the_valid_choices(tmp_path, model):
    """Unknown status is rejected with the valid choices."""
    with Recorder(tmp_path / "run.mcap", model, model_xml="", config={}, metadata={}) as rec:
        with pytest.raises(ValueError, match="completed.*interrupted.*'diverged'"):
            rec.close(status="diverged")


def test_signal_keys_and_vector_lengths_are_fixed_by_the_first_step(tmp_path, model):
    """Signal keys and vector lengths are fixed by the first step."""
    data = mujoco.MjData(model)
    z = np.zeros(3)
    with Recorder(tmp_path / "run.mcap", model, model_xml="", config={}, metadata={}) as rec:
        rec.log_step(data.time, data.qpos, data.qvel, q=z, qd=z, tau=z, q_ref=z, qd_ref=z, qdd_ref=z,
                     signals={"e": 1.0})
        with pytest.raises(ValueError, match=r"missing \['e'\], unexpected \['f'\]"):
            rec.log_step(data.time, data.qpos, data.qvel, q=z, qd=z, tau=z, q_ref=z, qd_ref=z, qdd_ref=z,
                         signals={"f": 1.0})
        with pytest.raises(ValueError, match=r"q_ref must have shape \(3,\), got shape \(2,\)"):
            rec.log_step(data.time, data.qpos, data.qvel, q=z, qd=z, tau=z, q_ref=z[:2], qd_ref=z, qdd_ref=z,
                         signals={"e": 1.0})


def test_invalid_settings_are_rejected_before_the_file_is_created(tmp_path, model):
    """Invalid settings are rejected before the file is created."""
    path = tmp_path / "run.mcap"
    with pytest.raises(ValueError, match="tf_period"):
        Recorder(path, model, model_xml="", config={}, metadata={}, tf_period=-1.0)
    with pytest.raises(TypeError, match="cannot write a object"):
        Recorder(path, model, model_xml="", config={"env": object()}, metadata={})
    assert not path.exists()


def test_non_finite_body_poses_are_not_drawn(tmp_path, model):
    """Non finite body poses are not drawn."""
    data = mujoco.MjData(model)
    z = np.zeros(3)
    with Recorder(tmp_path / "run.mcap", model, model_xml="", config={}, metadata={},
                  tf_period=0.0) as rec:
        for k in range(3):
            data.time = 0.001 * k
            data.qpos[1] = math.nan if k == 1 else 0.1 * k
            rec.log_step(data.time, data.qpos, data.qvel, q=z, qd=z, tau=z, q_ref=z, qd_ref=z, qdd_ref=z)
    log = read_log(tmp_path / "run.mcap")
    np.testing.assert_allclose(log.topics["/tf"]["t"], [0, 0.002])
    assert np.isnan(log.topics["/armbench/state"]["qpos"][1, 1])  # the NaN is kept there


def _log_steps(path, model, steps, as_lists: bool) -> int:
    """Logs scripted steps from float64 arrays, or from the same values as Python lists; returns checked_steps."""
    convert = (lambda v: v.tolist() if isinstance(v, np.ndarray) else v) if as_lists else (lambda v: v)
    data = mujoco.MjData(model)
    with Recorder(path, model, model_xml=MODEL_XML, config=CONFIG, metadata=METADATA, tf_period=0.005) as rec:
        for t, q, signals, plant in steps:
            data.qpos[:] = q
            rec.log_step(t, convert(data.qpos), convert(data.qvel), q=convert(q), qd=convert(-q), tau=convert(2 * q),
                         q_ref=convert(q + 1), qd_ref=convert(q - 1), qdd_ref=convert(q / 3),
                         signals={k: convert(v) for k, v in signals.items()},
                         plant={k: convert(v) for k, v in plant.items()})  # fmt: skip
    return rec.checked_steps


def test_float_arrays_take_the_fast_path_and_log_what_the_checked_path_logs(tmp_path, model, monkeypatch):
    """A run logged from float64 arrays (the fast path) reads back bit for bit as from lists (the checked path).

    Step 30 holds a NaN and an infinity: that step alone goes through the checked path in both runs.
    """
    rng = np.random.default_rng(5)
    steps = []
    for k in range(60):
        q = rng.standard_normal(3) * 10.0 ** rng.integers(-5, 5)
        signals = {"s": rng.standard_normal(3), "act_time": np.float64(rng.random() * 1e-5)}
        plant = {"end_effector_position": rng.standard_normal(3), "clipped": float(k % 2)}
        if k == 30:
            q, signals["act_time"] = np.array([np.nan, np.inf, 0.5]), np.float64(-np.inf)
        steps.append((0.001 * k, q, signals, plant))
    checked = []
    monkeypatch.setattr(FlatMessage, "encode", lambda self, t, values, _encode=FlatMessage.encode: (
        checked.append(self.topic) or _encode(self, t, values)))
    assert _log_steps(tmp_path / "fast.mcap", model, steps, as_lists=False) == 1
    assert len(checked) == 4  # step 30 only
    assert _log_steps(tmp_path / "checked.mcap", model, steps, as_lists=True) == 60
    assert len(checked) == 4 + 4 * 60
    fast, slow = read_log(tmp_path / "fast.mcap"), read_log(tmp_path / "checked.mcap")
    # the fallback is not silent: each log says how many of its steps took it
    assert fast.metadata["armbench.outcome"]["checked_steps"] == "1"
    assert slow.metadata["armbench.outcome"]["checked_steps"] == "60"
    assert np.isnan(fast.topics["/armbench/state"]["q"][30, 0])
    assert fast.topics["/armbench/controller"]["act_time"][30] == -np.inf
    for topic in (*ARMBENCH_TOPICS, "/tf"):
        assert fast.topics[topic].keys() == slow.topics[topic].keys()
        for name, values in slow.topics[topic].items():
            _assert_bit_identical(fast.topics[topic][name], values, f"{topic} {name}")


def test_uncompressed_logs_read_back_like_compressed_ones(tmp_path, model):
    """compression="" writes plain chunks that read back to the same arrays."""
    record(tmp_path / "zstd.mcap", model, 200)
    record(tmp_path / "plain.mcap", model, 200, compression="")
    zstd, plain = read_log(tmp_path / "zstd.mcap"), read_log(tmp_path / "plain.mcap")
    for topic, fields in zstd.topics.items():
        for name, values in fields.items():
            _assert_bit_identical(plain.topics[topic][name], values, f"{topic} {name}")
    assert (tmp_path / "plain.mcap").stat().st_size > 2 * (tmp_path / "zstd.mcap").stat().st_size
