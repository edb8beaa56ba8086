"""One device for the process, two threads rendering at once, the GIL released while the GPU
works, and a soak of 1000 renders with flat memory."""

import os
import threading
import time

import numpy as np

import shade_render
from conftest import REPO

SCENES = [REPO / "assets" / "scenes" / n for n in ("light-point.toml", "light-spot.toml")]


def test_two_threads_render_at_once_and_get_what_one_gets():
    expected = [shade_render.render(s, width=160, height=120) for s in SCENES]
    results = {}
    errors = []
    barrier = threading.Barrier(2)

    def work(i):
        try:
            barrier.wait()
            results[i] = [shade_render.render(SCENES[i], width=160, height=120) for _ in range(10)]
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for i in range(2):
        for image in results[i]:
            assert np.array_equal(image, expected[i])


def test_the_gil_is_released_while_the_gpu_works():
    shade_render.render(SCENES[0], width=8, height=8)  # the device, made beforehand
    window = {}

    def work():
        window["start"] = time.perf_counter()
        shade_render.render(SCENES[0], width=2048, height=2048)
        window["end"] = time.perf_counter()

    ticks = []
    t = threading.Thread(target=work)
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
    t.join()
    took = window["end"] - window["start"]
    inside = [x for x in ticks if window["start"] <= x <= window["end"]]
    inside = [window["start"]] + inside + [window["end"]]
    longest = max(b - a for a, b in zip(inside, inside[1:]))
    # With the GIL held through the render, this thread would stop for the whole of it: its
    # longest pause would be about the render's time. Released, it pauses for a GIL switch
    # interval (5 ms) at the render's start and end, and whatever the OS takes.
    assert took > 0.05, f"the render took {took * 1000:.0f} ms: too short to tell"
    assert longest < took / 2, (
        f"the main thread stopped for {longest * 1000:.0f} ms of the {took * 1000:.0f} ms render"
    )


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


#: Growth allowed over the 900 renders after the warm-up (measured: well under 1 MiB).
SOAK_BOUND = 8 << 20


def test_a_thousand_renders_keep_memory_flat():
    scene = SCENES[0]
    start = time.perf_counter()
    for _ in range(100):
        shade_render.render(scene, width=64, height=64)
    warm = rss_bytes()
    for _ in range(900):
        image = shade_render.render(scene, width=64, height=64)
    end = rss_bytes()
    took = time.perf_counter() - start
    growth = end - warm
    print(f"soak: 1000 renders in {took:.1f} s; RSS after 100 {warm / 2**20:.1f} MiB, "
          f"after 1000 {end / 2**20:.1f} MiB, growth {growth / 2**20:.2f} MiB")
    assert image.shape == (64, 64, 4)
    assert growth < SOAK_BOUND, f"RSS grew {growth / 2**20:.1f} MiB over 900 renders"
