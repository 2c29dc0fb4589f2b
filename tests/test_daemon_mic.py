"""lipsyncd --mic through the real PortAudio path: a PulseAudio virtual microphone hears the
speech a test plays into its sink, and a subscriber sees the mouth move with it."""

from __future__ import annotations

import os
import re
import subprocess
import time
from pathlib import Path

import numpy as np

from daemon_fixtures import LIPSYNCD, SILENCE, Collector, Daemon
from virtual_mic import PulseServer


def running(c) -> bool:
    return bool(c.status) and c.status[-1].info["state"] == "running" and len(c.frames) > 5


def test_the_mouth_follows_speech_played_into_the_microphone(pulse, speech_wav):
    with Daemon("--mic", env=pulse.env) as d:
        col = Collector(d.address)
        assert col.wait_for(running, 20), d.stderr()
        start = time.time()
        player = pulse.play(speech_wav)
        assert player.wait(30) == 0, player.stderr.read()
        end = time.time()
        n = len(col.data.frames)
        assert col.wait_for(lambda c: len(c.frames) > n + 25, 10), d.stderr()  # 1 s more
        assert d.stop() == 0
        log = d.stderr()
    got = col.stop()
    assert "input open" in log and "source=mic:" in log
    assert got.gaps() == 0 and len({f.stream_id for f in got.frames}) == 1
    t = np.array([f.t_wall for f in got.frames])
    opens = got.opens()
    # t_wall is the capture time: the speech sits SILENCE seconds into the played file
    speech = (t > start + SILENCE + 0.3) & (t < end - SILENCE - 0.3)
    silence = (t > end - SILENCE + 0.5) | (t < start)
    assert speech.sum() > 50 and silence.sum() > 20
    assert np.mean(opens[speech] > 0.05) > 0.5 and opens[speech].max() > 0.1
    assert np.mean(opens[silence] < 0.05) > 0.95
    beat = got.status[-1].info
    assert beat["dropped"] == 0 and beat["source"].startswith("mic:")
    assert beat["level_dbfs"] < -60  # the last second was silence


def test_a_lost_microphone_is_reopened_when_it_comes_back(tmp_path, speech_wav):
    server = PulseServer(tmp_path / "pulse").start()
    try:
        with Daemon("--mic", env=server.env) as d:
            col = Collector(d.address)
            assert col.wait_for(running, 20), d.stderr()
            server.stop()  # the device disappears mid-stream
            assert col.wait_for(lambda c: c.status[-1].info["state"] == "waiting for device",
                                20), d.stderr()
            lost_at = len(col.data.frames)
            server.start()
            assert col.wait_for(lambda c: running(c) and len(c.frames) > lost_at + 25, 30), \
                d.stderr()
            assert d.proc.poll() is None and d.stop() == 0
            log = d.stderr()
        got = col.stop()
    finally:
        server.cleanup()
    assert "input lost" in log and "input resumed" in log
    assert got.gaps() == 0 and len({f.stream_id for f in got.frames}) == 1


def test_list_devices_shows_the_virtual_microphone(pulse):
    r = subprocess.run([*LIPSYNCD, "--list-devices"], env=pulse.env, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0 and "pulse" in r.stdout, r.stderr


def no_devices_env(tmp_path) -> dict:
    """ALSA without its plugin configuration (so no PulseAudio device) on a machine without a
    sound card: PortAudio finds no input at all."""
    conf = Path("/usr/share/alsa/alsa.conf").read_text()
    alsa = tmp_path / "alsa.conf"
    alsa.write_text(re.sub(r"(?ms)^@hooks \[.*?^\]\n", "", conf, count=1))
    return {"ALSA_CONFIG_PATH": str(alsa), "PULSE_SERVER": f"unix:{tmp_path}/none",
            "PATH": os.environ["PATH"], "HOME": str(tmp_path)}


def test_no_input_device_at_all_exits_2_with_one_line(tmp_path):
    env = no_devices_env(tmp_path)
    r = subprocess.run([*LIPSYNCD, "--mic"], env=env, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "no audio input device" in r.stderr, r.stderr
    r = subprocess.run([*LIPSYNCD, "--list-devices"], env=env, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0 and "no audio input devices" in r.stdout


def test_an_unknown_device_name_exits_2_naming_the_inputs(pulse):
    r = subprocess.run([*LIPSYNCD, "--mic", "--device", "no-such-mic"], env=pulse.env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.strip().count("\n") == 0
    assert "no-such-mic" in r.stderr and "pulse" in r.stderr
