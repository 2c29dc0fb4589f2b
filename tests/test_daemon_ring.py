"""The sample ring between the audio callback and the worker: order, wrap-around, overflow
accounting, waiting writers and capture stamps."""

from __future__ import annotations

import threading

import numpy as np

from pictoon.daemon.ring import SampleRing


def test_samples_come_out_in_order_across_wraparound():
    ring = SampleRing(100)
    sent, got = np.arange(1000, dtype=np.float32), []
    for i in range(0, 1000, 37):
        assert ring.write(sent[i:i + 37], t_wall=float(i))
        got.append(ring.read().samples)
    assert np.array_equal(np.concatenate(got), sent)
    assert ring.dropped == 0


def test_a_full_ring_drops_whole_blocks_and_counts_them():
    ring = SampleRing(100)
    assert ring.write(np.ones(60, np.float32), 1.0)
    assert not ring.write(np.full(50, 2, np.float32), 2.0)  # does not fit: dropped, not split
    assert ring.dropped == 50
    chunk = ring.read()
    assert np.array_equal(chunk.samples, np.ones(60)) and chunk.end == 60


def test_a_waiting_writer_loses_nothing_while_a_slow_reader_catches_up():
    ring, stop = SampleRing(64), threading.Event()
    data = np.random.default_rng(0).standard_normal(5000).astype(np.float32)

    def produce():
        for i in range(0, len(data), 50):
            ring.write_wait(data[i:i + 50], float(i), stop)
        ring.close()

    threading.Thread(target=produce).start()
    got = []
    while not ring.exhausted:
        if ring.wait(1.0) and ring.available():
            got.append(ring.read().samples)
    assert np.array_equal(np.concatenate(got), data) and ring.dropped == 0


def test_a_stopped_writer_gives_up_instead_of_waiting_forever():
    ring, stop = SampleRing(10), threading.Event()
    ring.write(np.zeros(10, np.float32), 0.0)
    stop.set()
    assert not ring.write_wait(np.zeros(5, np.float32), 1.0, stop)


def test_capture_time_is_the_time_of_the_write_that_held_the_sample():
    ring = SampleRing(1000)
    assert ring.capture_time(1) == 0.0
    for k in range(5):  # blocks of 10 written at t = 100, 101, ...
        ring.write(np.zeros(10, np.float32), 100.0 + k)
    assert ring.capture_time(1) == 100.0
    assert ring.capture_time(10) == 100.0
    assert ring.capture_time(11) == 101.0
    assert ring.capture_time(50) == 104.0
    assert ring.capture_time(75) == 104.0  # not written yet: the newest stamp


def test_wait_wakes_for_data_and_for_the_end():
    ring = SampleRing(10)
    assert not ring.wait(0.01)
    threading.Timer(0.05, ring.write, (np.zeros(3, np.float32), 1.0)).start()
    assert ring.wait(5.0) and ring.available() == 3
    ring.read()
    threading.Timer(0.05, ring.close).start()
    assert ring.wait(5.0) and ring.exhausted
