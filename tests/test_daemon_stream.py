"""lipsyncd from files and pipes, over real ZeroMQ sockets: every frame arrives, in order and
equal to the offline lip model's; restarts, slow subscribers, garbage and truncated input are
survived; VMC reaches a real OSC server; bad arguments get exit 2 and one line."""

from __future__ import annotations

import json
import random
import signal
import socket
import subprocess
import time

import numpy as np
import pytest
import zmq
from scipy.io import wavfile

from daemon_fixtures import BIN, LIPSYNCD, Collector, Daemon, VmcReceiver, endpoint, load_model
from pictoon.daemon.osc import VOWELS, vowel_weights
from pictoon.daemon.audio import read_audio
from pictoon.daemon.stream import LipSync
from pictoon.protocol.wire import TOPIC_LIP, encode_lip


def offline(samples: np.ndarray, rate: int):
    """What the lip model gives for the whole signal at once."""
    ls = LipSync(load_model(), rate)
    return ls.push(samples) + ls.flush()


def assert_same_frames(got, want):
    assert len(got) == len(want)
    assert [f.seq for f in got] == list(range(len(want)))
    for g, w in zip(got, want):
        assert g.t == pytest.approx(w.t, abs=1e-9)
        np.testing.assert_array_equal(g.points, w.points)
        np.testing.assert_array_equal(g.weights, w.weights)
        assert g.scalars == pytest.approx({k: float(np.float32(v)) for k, v in w.scalars.items()})


def run_to_end(*args, stdin: bytes | None = None, timeout: float = 60.0):
    """Run lipsyncd on bounded input with a subscriber attached from the first frame (and no
    high-water mark: a pipe read faster than real time comes out in bursts)."""
    address = endpoint()
    col = Collector(address)
    hwm = ("--hwm", "0") if stdin is not None else ()
    with Daemon(*args, *hwm, "--wait-subscriber", address=address,
                stdin=subprocess.PIPE if stdin is not None else None) as d:
        if stdin is not None:
            d.proc.stdin.write(stdin)  # the pipe buffers it: the daemon waits for a subscriber
            d.proc.stdin.close()
        rc = d.wait(timeout)
        log = d.stderr()
    col.wait_for(lambda c: c.status and c.status[-1].info["state"] == "ended", 5.0)
    return rc, col.stop(), log


def test_a_wav_file_arrives_whole_and_equals_the_offline_model(speech_wav):
    rc, got, log = run_to_end("--wav", str(speech_wav), "--fast")
    assert rc == 0, log
    samples, rate = read_audio(speech_wav)
    want = offline(samples, rate)
    assert len(want) == int(np.ceil(len(samples) / rate / 0.04))
    assert_same_frames(got.frames, want)
    assert got.gaps() == 0 and len({f.stream_id for f in got.frames}) == 1
    final = got.status[-1].info
    assert final["frames"] == len(want) and final["dropped"] == 0 and final["errors"] == 0
    assert final["model"] == got.frames[0].model_id  # and the weights' shapes (the spec):
    assert final["shapes"] == load_model().basic_shapes()
    assert "lipsyncd stopped" in log and "end of input" in log


def test_pictoon_lipsync_jsonl_prints_the_same_numbers(speech_wav):
    rc, got, log = run_to_end("--wav", str(speech_wav), "--fast")
    assert rc == 0, log
    cmd = [str(BIN / "pictoon"), "lipsync", str(speech_wav), "--jsonl"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    lines = [json.loads(x) for x in r.stdout.splitlines()]
    assert len(lines) == len(got.frames)
    for line, frame in zip(lines, got.frames):
        ours = frame.to_json()
        assert line["t"] == ours["t"]
        for key in ("open", "width", "round", "pitch", "voiced", "accent"):
            assert line[key] == pytest.approx(ours[key], rel=1e-6, abs=1e-7)
        np.testing.assert_allclose(line["points"], ours["points"], atol=1e-5)
        np.testing.assert_allclose(line["weights"], ours["weights"], atol=1e-5)


def pcm(speech_wav, fmt: str, channels: int) -> tuple[bytes, np.ndarray, int]:
    rate, x = wavfile.read(speech_wav)
    x = x.astype(np.float32) / 32768.0
    if fmt == "s16le":
        ints = np.round(x * 32767).astype("<i2")
        mono = ints.astype(np.float32) / 32768.0
        data = np.repeat(ints[:, None], channels, axis=1).tobytes()
    else:
        mono = x
        data = np.repeat(x[:, None].astype("<f4"), channels, axis=1).tobytes()
    return data, mono, rate


@pytest.mark.parametrize("fmt,channels", [("s16le", 1), ("s16le", 2), ("f32le", 1)])
def test_raw_pcm_on_stdin(speech_wav, fmt, channels):
    data, mono, rate = pcm(speech_wav, fmt, channels)
    rc, got, log = run_to_end("--stdin", "--rate", str(rate), "--format", fmt,
                              "--channels", str(channels), stdin=data)
    assert rc == 0, log
    assert_same_frames(got.frames, offline(mono, rate))


def test_truncated_and_garbage_stdin_do_not_crash(speech_wav):
    data, mono, rate = pcm(speech_wav, "s16le", 2)
    cut = data[:len(data) // 8 * 4 + 3]  # stops in the middle of a stereo sample frame
    rc, got, log = run_to_end("--stdin", "--rate", str(rate), "--channels", "2", stdin=cut)
    assert rc == 0, log
    assert "truncated input" in log and "bytes=3" in log
    assert len(got.frames) == int(np.ceil((len(cut) // 4) / rate / 0.04)) and got.gaps() == 0

    noise = random.Random(4).randbytes(16000 * 4 * 2 + 1)  # random bytes read as f32le: NaN, Inf…
    rc, got, log = run_to_end("--stdin", "--format", "f32le", stdin=noise)
    assert rc == 0, log
    assert len(got.frames) == 50 and got.gaps() == 0
    assert all(np.isfinite(f.points).all() and np.isfinite(f.weights).all() for f in got.frames)
    assert got.status[-1].info["errors"] == 0

    rc, got, log = run_to_end("--stdin", stdin=b"")  # nothing at all
    assert rc == 0 and not got.frames


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_subscriber_resumes_by_itself_when_the_daemon_restarts(speech_wav):
    address = f"tcp://127.0.0.1:{free_port()}"
    col = Collector(address)
    streams = []
    for _ in range(2):
        with Daemon("--wav", str(speech_wav), "--loop", address=address) as d:
            assert col.wait_for(lambda c: len({f.stream_id for f in c.frames}) > len(streams)
                                and len(c.frames) > 10 * (len(streams) + 1), 20), d.stderr()
            streams.append(col.data.frames[-1].stream_id)
            assert d.stop(signal.SIGKILL) != 0  # a crash, not a clean stop
    got = col.stop()
    assert len(set(streams)) == 2 and col.sub.restarts >= 1
    assert got.frames[-1].stream_id == streams[1] and got.gaps() == 0


def test_a_slow_subscriber_costs_the_others_nothing(speech_wav):
    """A subscriber that never reads fills its queues and then misses frames; a good one at the
    same time misses none, because the daemon drops for the slow one instead of waiting."""
    address = endpoint()
    ctx = zmq.Context.instance()
    slow = ctx.socket(zmq.SUB)
    slow.setsockopt(zmq.RCVHWM, 1)
    slow.setsockopt(zmq.RCVBUF, 4096)
    slow.setsockopt(zmq.SUBSCRIBE, TOPIC_LIP)
    slow.connect(address)
    good = Collector(address, status=False)
    with Daemon("--wav", str(speech_wav), "--fast", "--loop", "--hwm", "500",
                address=address) as d:
        assert good.wait_for(lambda c: len(c.frames) >= 4000, 60), d.stderr()
        assert d.stop() == 0
    got = good.stop()
    slow_got = 0
    while slow.poll(200):
        slow.recv()
        slow_got += 1
    slow.close(linger=0)
    assert got.gaps() == 0
    assert slow_got < len(got.frames) / 2  # it missed frames: nobody waited for it


def test_garbage_on_the_wire_does_not_crash_daemon_or_subscriber(speech_wav):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    col = Collector(address)
    rng = random.Random(2)
    with Daemon("--wav", str(speech_wav), "--loop", address=address) as d:
        assert col.wait_for(lambda c: len(c.frames) > 5, 20), d.stderr()
        for i in range(20):  # raw TCP junk, including a half-plausible ZMTP greeting
            with socket.create_connection(("127.0.0.1", port)) as s:
                s.sendall((b"\xff" + bytes(8) + b"\x7f\x03\x00NULL" if i % 2 else b"")
                          + rng.randbytes(rng.randint(1, 2000)))
        n = len(col.data.frames)
        assert col.wait_for(lambda c: len(c.frames) > n + 25, 20), d.stderr()
        assert d.proc.poll() is None and d.stop() == 0
    got = col.stop()
    assert got.gaps() == 0

    # A publisher of garbage: `pictoon listen` skips it and prints only the real frames.
    fake = zmq.Context.instance().socket(zmq.PUB)
    fake_address = endpoint()
    fake.bind(fake_address)
    listen = subprocess.Popen([str(BIN / "pictoon"), "listen", "--connect", fake_address,
                               "--count", "3"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)
    good = encode_lip(offline(np.zeros(1600, np.float32), 16000)[0])
    deadline = time.monotonic() + 30
    while listen.poll() is None and time.monotonic() < deadline:
        for junk in (TOPIC_LIP + rng.randbytes(50), good[:-7], good + b"x",
                     b"plip\x09" + good[5:], rng.randbytes(300)):
            fake.send(junk)
        fake.send(good)
        time.sleep(0.02)
    fake.close(linger=0)
    out, err = listen.communicate(timeout=10)
    assert listen.returncode == 0, err
    assert len(out.splitlines()) == 3 and all("points" in json.loads(x) for x in out.splitlines())


def test_sigint_and_sigterm_stop_it_cleanly(speech_wav):
    for sig in (signal.SIGINT, signal.SIGTERM):
        col_address = endpoint()
        col = Collector(col_address)
        with Daemon("--wav", str(speech_wav), "--loop", address=col_address) as d:
            assert col.wait_for(lambda c: len(c.frames) > 3, 20), d.stderr()
            assert d.stop(sig, timeout=5) == 0
            assert "lipsyncd stopped reason=signal" in d.stderr()
        col.stop()


@pytest.mark.parametrize("still", [False, True])
def test_vmc_blendshapes_reach_a_real_osc_server(short_wav, still):
    receiver = VmcReceiver()
    try:  # in real time: UDP to a Python receiver would lose datagrams of a --fast burst
        rc, got, log = run_to_end("--wav", str(short_wav), "--osc", receiver.target,
                                  *(["--still"] if still else []))
        assert rc == 0, log
        frames = receiver.wait(len(got.frames), timeout=10)
    finally:
        receiver.close()
    assert len(frames) == len(got.frames) > 40 and not receiver.other
    for vmc, frame in zip(frames, got.frames):
        assert {k: vmc[k] for k in VOWELS} == pytest.approx(vowel_weights(frame.scalars), abs=2e-3)
    if still:  # the mouth clips alone
        assert all(set(f) == set(VOWELS) for f in frames) and not any(receiver.bones)
    else:  # life is on by default: blinks (one within the sentence) and the head bone
        assert all(0.0 <= f["Blink_L"] == f["Blink_R"] <= 1.0 for f in frames)
        assert max(f["Blink_L"] for f in frames) == 1.0
        assert all(len(b["Head"]) == 7 for b in receiver.bones)
    total = np.array([sum(f[k] for k in VOWELS) for f in frames])
    assert total[got.opens() < 0.02].max() < 0.01  # closed mouth: clips at rest
    assert total.max() > 0.5  # speech: the clips show it


@pytest.mark.parametrize("args,message", [
    (["--wav", "/nonexistent/speech.wav"], "speech.wav"),
    (["--wav", "{wav}", "--bind", "tcp://no such host:x"], "cannot bind"),
    (["--wav", "{wav}", "--osc", "localhost"], "HOST:PORT"),
    (["--stdin", "--rate", "12"], "--rate"),
    (["--wav", "{wav}", "--model", "/nonexistent.lipmodel"], "model"),
    ([], "choose an input"),
    (["--stdin", "--fast"], "--wav only"),
    (["--wav", "{wav}", "--rate", "16000"], "--rate applies"),
    (["--stdin", "--device", "pulse"], "--mic only"),
])
def test_bad_arguments_exit_2_with_one_line(speech_wav, args, message):
    args = [a.replace("{wav}", str(speech_wav)) for a in args]
    r = subprocess.run([*LIPSYNCD, *args], capture_output=True, text=True, timeout=60,
                       stdin=subprocess.DEVNULL)
    assert r.returncode == 2, r.stderr
    lines = [x for x in r.stderr.splitlines() if x.strip() and not x.startswith("usage:")
             and not x.startswith("       ")]
    assert len(lines) == 1 and message in lines[0], r.stderr


def test_help_explains_every_input_and_output():
    r = subprocess.run([*LIPSYNCD, "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0
    for option in ("--mic", "--device", "--list-devices", "--wav", "--fast", "--loop", "--stdin",
                   "--rate", "--format", "--channels", "--bind", "--osc", "--stats"):
        assert option in r.stdout
