"""Animation: lip frames → smooth mouth motion → pose → pixels, with a real ZeroMQ lip stream."""

from __future__ import annotations

import threading
import time
import uuid
from dataclasses import replace

import numpy as np
import pytest

from pictoon.protocol.client import LipPublisher
from pictoon.protocol.mouth import INNER_LOWER, NEUTRAL_LIP, MouthFrame, lip_scalars
from pictoon.protocol.wire import LipFrame
from pictoon.render import Renderer
from pictoon.render.lips import LipMotion, LiveLips, RecordedLips
from pictoon.render.player import Player
from pictoon.render.pose import Pose
from pictoon.render.sinks import Sink


def opened(amount: float) -> np.ndarray:
    lip = NEUTRAL_LIP.copy()
    lip[list(INNER_LOWER), 1] += amount
    lip[[8, 9, 10], 1] += amount
    return lip


def gap(lip: np.ndarray) -> float:
    return lip_scalars(lip)["open"]


def test_motion_glides_between_frames_at_any_rate():
    m = LipMotion()
    m.push(opened(0.0), 0.0)
    m.push(opened(0.2), 0.04)
    assert gap(m.at(0.04)) == pytest.approx(0.0, abs=1e-9)
    assert gap(m.at(0.06)) == pytest.approx(0.1, abs=1e-6)  # halfway through the frame
    assert gap(m.at(0.08)) == pytest.approx(0.2, abs=1e-6)


def test_newest_frame_wins_from_where_the_mouth_is():
    m = LipMotion()
    m.push(opened(0.2), 0.0)
    m.push(opened(0.0), 0.02)  # arrives mid-glide: starts from the mouth as shown
    assert gap(m.at(0.02)) == pytest.approx(0.1, abs=1e-6)
    assert gap(m.at(0.06)) == pytest.approx(0.0, abs=1e-6)


def test_silence_holds_then_eases_shut_and_resumes():
    m = LipMotion(hold=0.3, ease=0.4)
    m.push(opened(0.2), 0.0)
    assert gap(m.at(0.3)) == pytest.approx(0.2, abs=1e-6)  # held
    mid = gap(m.at(0.04 + 0.3 + 0.2))
    assert 0.02 < mid < 0.18  # easing
    assert m.silent(0.8) and np.allclose(m.at(0.8), NEUTRAL_LIP)
    m.push(opened(0.15), 1.0)  # the stream comes back
    assert gap(m.at(1.04)) == pytest.approx(0.15, abs=1e-6)


def test_malformed_frames_are_ignored():
    m = LipMotion()
    assert not m.push(np.full((20, 2), np.nan), 0.0)
    assert not m.push(np.zeros((19, 2)), 0.0)
    assert not m.push(np.full((20, 2), 1e6), 0.0)
    assert np.allclose(m.at(0.1), NEUTRAL_LIP) and m.frames == 0


def test_a_lip_frame_copies_the_mouth_and_shares_nothing_it_changes(sample):
    """`with_lip` copies the mouth's lines directly (`Line.__copy__`) and gathers the lip
    lines' points from the new lip: the cartoon it came from keeps its own, and the copy
    is every field of the line."""
    import copy

    line = sample.parts["mouth"].lines[0]
    twin = copy.copy(line)
    assert twin is not line and twin == line and twin.points is line.points
    before = [ln.points.copy() for ln in sample.parts["mouth"].lines]
    lip = opened(0.2) * 40 + 200
    moved = sample.with_lip(lip)
    for ln in moved.parts["mouth"].lines:
        if ln.lip_indices is not None:
            np.testing.assert_array_equal(ln.points, lip[list(ln.lip_indices)])
        ln.points += 1.0  # in place: must not reach the cartoon it came from
    moved.parts["mouth"].lip[:] = 0.0
    for ln, old in zip(sample.parts["mouth"].lines, before):
        np.testing.assert_array_equal(ln.points, old)


def test_head_affine_is_head_matrix_in_svg_order(sample):
    from pictoon.protocol.life import HeadFrame, LifeState, head_affine, head_matrix

    head = HeadFrame.of(sample)
    for tilt, shift in ((0.0, (0.0, 0.0)), (3.5, (0.01, -0.02)), (-4.0, (-0.03, 0.0))):
        state = LifeState(tilt=tilt, shift=shift)
        m = head_matrix(state, head)
        np.testing.assert_allclose(head_affine(state, head), m.T.ravel(), rtol=0, atol=1e-9)
        p = np.array([[100.0, 50.0], [300.0, 400.0]])
        turned = p @ m[:, :2].T + m[:, 2]  # the tilt keeps distances, the pivot stays put
        assert np.hypot(*(turned[1] - turned[0])) == pytest.approx(np.hypot(*(p[1] - p[0])))
        pivot = head.pivot @ m[:, :2].T + m[:, 2]
        np.testing.assert_allclose(pivot - head.pivot, np.asarray(shift) * head.height,
                                   atol=1e-9)


def test_pose_applies_the_lip_onto_the_mouth_expressions_left(sample):
    def smile(cartoon, t):
        mouth = cartoon.mouth
        lip = mouth.lip.copy()
        lip[[0, 6], 1] -= 8.0 * t  # corners up, more as time goes on
        parts = dict(cartoon.parts)
        parts["mouth"] = mouth.with_lip(lip)
        return replace(cartoon, parts=parts)

    pose = Pose(sample, smile)
    assert np.allclose(pose.pose(0.0, NEUTRAL_LIP).mouth.lip, sample.mouth.lip)
    smiling = pose.pose(1.0, NEUTRAL_LIP).mouth.lip
    assert np.allclose(smiling[[0, 6], 1], sample.mouth.lip[[0, 6], 1] - 8.0)
    talking = pose.pose(1.0, opened(0.2)).mouth.lip
    assert np.allclose(talking[[0, 6]], smiling[[0, 6]])  # the smile stays while speaking
    width = MouthFrame.of(smiling).width
    assert talking[18, 1] - smiling[18, 1] == pytest.approx(0.2 * width * pose.lip_gain, rel=0.02)
    plain = Pose(sample, smile, lip_gain=1.0).pose(1.0, opened(0.2)).mouth.lip
    assert plain[18, 1] - smiling[18, 1] == pytest.approx(0.2 * width, rel=0.02)
    assert Pose(sample).pose(0.5) is sample  # no lip, no expressions: as drawn


class Frames(Sink):
    def __init__(self):
        self.images = []

    def write(self, image):
        self.images.append(image.copy())


def _mouth_change(images, still, box):
    (y0, y1), (x0, x1) = box
    return np.array([np.abs(im[y0:y1, x0:x1].astype(float) - still[y0:y1, x0:x1]).mean()
                     for im in images])


def _publish(endpoint, schedule, stream_id):
    """Send (seconds, open amount) frames at 25 fps, as lipsyncd would."""
    with LipPublisher(endpoint) as pub:
        assert pub.wait_for_subscriber(10.0), "the renderer never subscribed"
        t0 = time.perf_counter()
        for k, amount in enumerate(schedule):
            time.sleep(max(0.0, t0 + 0.04 * k - time.perf_counter()))
            pub.send(LipFrame(seq=k, t=0.04 * k, points=opened(amount), scalars={},
                              weights=np.zeros(0), t_wall=time.time(), stream_id=stream_id))


def test_live_stream_moves_the_mouth_then_it_rests_closed(sample):
    endpoint = f"ipc:///tmp/pictoon-render-{uuid.uuid4().hex[:12]}"
    speech = [0.2 * abs(np.sin(k * 0.3)) for k in range(20)]
    source = LiveLips(endpoint)
    player = Player(Pose(sample), source, LipMotion(hold=0.2, ease=0.3), fps=25)
    sink = Frames()
    with Renderer((256, 256)) as r:
        still = r.render(sample).astype(float)
        first = threading.Thread(target=_publish, args=(endpoint, speech, 1))
        first.start()
        player.run(r, sink, frames=60)  # 2.4 s: 0.3 s to connect, 0.8 s speech, silence
        first.join()
        second = threading.Thread(target=_publish, args=(endpoint, speech[:15], 2))
        second.start()  # the daemon restarts: a new stream, picked up again (the subscriber
        player.run(r, sink, frames=50)  # reconnects within 0.1-1 s, then 0.6 s of speech)
        second.join()
    source.close()
    box = ((140, 175), (85, 171))
    change = _mouth_change(sink.images, still, box)
    assert change[:60].max() > 3, "the mouth never moved with the stream"
    assert change[52:60].max() < 0.05, "the mouth did not rest closed after the stream stopped"
    assert change[60:].max() > 3, "the mouth did not pick up the restarted stream"
    assert source.subscriber.restarts >= 1
    assert player.stats.latency and max(player.stats.latency) < 1.0


def test_recording_replays_frame_exactly(tmp_path, sample):
    import json
    rec = tmp_path / "lips.jsonl"
    rec.write_text("".join(json.dumps({"t": 0.04 * k, "points": opened(0.2 if 5 <= k < 15 else 0).tolist()}) + "\n"
                           for k in range(25)))
    source = RecordedLips(rec)
    assert source.duration == pytest.approx(1.0)
    player = Player(Pose(sample), source, LipMotion(hold=0.1, ease=0.1), fps=50)
    sink = Frames()
    with Renderer((256, 256)) as r:
        still = r.render(sample).astype(float)
        player.run(r, sink, frames=60, realtime=False)
    change = _mouth_change(sink.images, still, ((140, 175), (85, 171)))
    # at 50 fps: closed until it glides to recording frame 5 (t = 0.16 to 0.2 s), open
    # exactly from t = 0.2 s to 0.56 s, shut again at frame 15 (t = 0.6 s) and after
    assert change[:9].max() < 0.05 and change[9] > 3
    assert change[10:29].min() > 3 and np.ptp(change[10:29]) < 0.01
    assert change[30:].max() < 0.05
