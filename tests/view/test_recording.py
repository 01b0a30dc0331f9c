"""Recordings: a run's view steps round-trip through the file with the stream the guard wrote;
the view only reads (a run with sinks is the run without them); a corrupt or foreign file is
refused whole."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from anthro_stack import deploy
from anthro_stack.types import Status
from anthro_stack.view.recording import (
    Recorder,
    RecordingError,
    ViewStep,
    load_recording,
    save_recording,
)


def _written(result: deploy.DeployResult) -> np.ndarray:
    return np.array([c.position for c in result.commands])


def test_a_recorded_episode_holds_the_stream_the_guard_wrote_and_changes_nothing(tmp_path):
    # under the realistic profile the target's feedback is noisy: a view that read it would
    # draw the noise and change the episode
    path = tmp_path / "run.npz"
    rec = Recorder(path, {"task": "push"})
    capture = deploy.Capture(progress=False, commands=True, sinks=(rec,))
    seen = deploy.run("push", "expert", 1, 4_000_000, capture, "realistic")
    rec.close()
    plain = deploy.run(
        "push", "expert", 1, 4_000_000, deploy.Capture(progress=False, commands=True), "realistic"
    )
    np.testing.assert_array_equal(_written(seen), _written(plain))
    assert seen.successes == plain.successes
    back = load_recording(path)
    assert len(back) == 150 and [s.step for s in back] == list(range(150))
    np.testing.assert_allclose(back.ticks, _written(seen), atol=1e-6)  # stored as float32
    last = back[149]
    np.testing.assert_array_equal(last.commanded, _written(seen)[-1])
    assert last.success == seen.successes[0] and last.clip_limit == 0.5
    assert np.all(np.isfinite(last.hand_target)) and last.ticks.shape == (20, 8)
    assert path.stat().st_size < 200_000  # small enough to attach to a bug report


def test_over_can_every_step_and_tick_reaches_the_recording(tmp_path):
    rec = Recorder(tmp_path / "can.npz", {"task": "push"})
    capture = deploy.Capture(progress=False, sinks=(rec,))
    r = deploy.run_can("push", "expert", 1, 1000, 6, capture, channel="test_view_can")
    rec.close()
    back = load_recording(tmp_path / "can.npz")
    assert [s.step for s in back] == list(range(6)) and back.ticks.shape == (6 * 20, 8)
    assert {s.status for s in back} <= {Status.OK, Status.CLAMPED} and not r.faults
    np.testing.assert_allclose(back[5].commanded, back.ticks[-1], atol=1e-6)


def _step(i: int) -> ViewStep:
    q = np.full(8, 0.1 * i)
    return ViewStep(
        episode=0, seed=7, step=i, measured=q, commanded=q + 0.01, joint_target=q + 0.02,
        hand_target=np.array([0.3, 0.0, 0.1]), cube=np.array([0.3, 0, 0.025, 0, 0, 0, 1.0]),
        goal=np.array([0.4, 0.0, 0.025]), status=Status.CLAMPED, clip_limit=0.5,
        success=i == 2, fault="stale feedback" if i == 2 else "", ticks=np.ones((i, 8)) * i,
    )  # fmt: skip


def test_a_recording_round_trips_every_field(tmp_path):
    rec = Recorder(tmp_path / "r.npz", {"task": "pick_and_place"})
    for i in range(3):
        rec.publish(_step(i))
    rec.close()
    back = load_recording(tmp_path / "r.npz")
    assert back.meta["task"] == "pick_and_place" and back.meta["joints"][-1] == "hand"
    for i, got in enumerate(back):
        want = _step(i)
        for f in dataclasses.fields(ViewStep):
            a, b = getattr(got, f.name), getattr(want, f.name)
            if isinstance(b, np.ndarray):
                np.testing.assert_array_equal(a, b)
            else:
                assert a == b, f.name


def test_a_file_that_is_not_a_whole_recording_is_refused(tmp_path):
    good = tmp_path / "good.npz"
    rec = Recorder(good, {})
    rec.publish(_step(1))
    rec.close()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(good.read_bytes()[:300])
    with pytest.raises(RecordingError, match="not a recording"):
        load_recording(cut)
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(RecordingError, match="not a recording"):
        load_recording(tmp_path / "other.npz")
    bad = rec.recording()
    cols = dict(bad.columns, measured=np.zeros((1, 7)))
    save_recording(tmp_path / "bad.npz", dataclasses.replace(bad, columns=cols))
    with pytest.raises(RecordingError, match="column measured"):
        load_recording(tmp_path / "bad.npz")
    idx = dataclasses.replace(bad, tick_start=np.array([0, 5]))
    save_recording(tmp_path / "idx.npz", idx)
    with pytest.raises(RecordingError, match="tick_start"):
        load_recording(tmp_path / "idx.npz")


def test_the_live_views_packed_step_is_the_step_without_its_ticks():
    from anthro_stack.view.recording import pack, unpack

    step = _step(2)
    back = unpack(pack(step))
    for f in dataclasses.fields(ViewStep):
        a, b = getattr(back, f.name), getattr(step, f.name)
        if f.name == "ticks":
            assert a.shape == (0, 8)
        elif isinstance(b, np.ndarray):
            np.testing.assert_array_equal(a, b)
        else:
            assert a == b and type(a) is type(b), f.name


def test_deploy_records_from_the_command_line_and_view_refuses_a_broken_file(tmp_path, capsys):
    from anthro_stack.cli import main

    path = tmp_path / "run.npz"
    assert main(["deploy", "--policy", "expert", "--episodes", "1", "--record", str(path)]) == 0
    assert f"recording: {path} (150 steps" in capsys.readouterr().out
    assert len(load_recording(path)) == 150
    broken = tmp_path / "broken.npz"
    broken.write_bytes(path.read_bytes()[:1000])
    assert main(["view", str(broken)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a recording" in err[0]


def test_a_recording_with_arrays_of_the_wrong_kind_is_refused(tmp_path):
    rec = Recorder(tmp_path / "r.npz", {})
    rec.publish(_step(1))
    good = rec.recording()
    floats = dataclasses.replace(good, tick_start=good.tick_start.astype(np.float64))
    save_recording(tmp_path / "f.npz", floats)
    with pytest.raises(RecordingError, match="tick_start"):
        load_recording(tmp_path / "f.npz")
    text = dataclasses.replace(good, columns=dict(good.columns, step=np.array(["a"])))
    save_recording(tmp_path / "t.npz", text)
    with pytest.raises(RecordingError, match="column step is <U1"):
        load_recording(tmp_path / "t.npz")
    meta = dataclasses.replace(good, meta=[1, 2])  # type: ignore[arg-type]
    save_recording(tmp_path / "m.npz", meta)
    with pytest.raises(RecordingError, match="format"):
        load_recording(tmp_path / "m.npz")
