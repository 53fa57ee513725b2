"""Rendering from Python: the same frames as the CLI, and its animated files decode to them."""

import _thread
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageSequence

import facevo
from conftest import seconds_to_interrupt

SIZE = 48


@pytest.fixture(scope="module")
def chromosome():
    return facevo.Chromosome.random(5)


@pytest.fixture(scope="module")
def cli_out(tmp_path_factory, cli, chromosome):
    """The CLI's PNG frames, APNG and WebP of one chromosome at SIZE."""
    out = tmp_path_factory.mktemp("cli")
    cli("render", f"--genes={chromosome}", "--id", "one", "--format", "png,apng,webp",
        "--size", SIZE, "-q", "-o", out)
    return out


def png_frames(out: Path) -> np.ndarray:
    files = sorted((out / "one").glob("frame_*.png"))
    assert files, f"no PNG frames in {out}"
    return np.stack([np.asarray(Image.open(f).convert("RGBA")) for f in files])


def animated_frames(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.stack([np.asarray(f.convert("RGBA")) for f in ImageSequence.Iterator(im)])


def test_python_and_the_cli_give_identical_frames(cli_out, chromosome):
    frames = facevo.render(chromosome, size=SIZE)
    assert frames.dtype == np.uint8 and frames.shape[1:] == (SIZE, SIZE, 4)
    expected = png_frames(cli_out)
    assert frames.shape == expected.shape
    assert np.array_equal(frames, expected)


def test_apng_and_webp_from_the_cli_decode_to_the_png_frames(cli_out):
    expected = png_frames(cli_out)
    for name in ("one.apng", "one.webp"):
        got = animated_frames(cli_out / name)
        assert got.shape == expected.shape, name
        assert np.array_equal(got, expected), name


def test_one_renderer_is_reused_and_rerenders_the_same_pixels(chromosome):
    a = facevo.render(chromosome, size=SIZE)
    first = facevo._renderer[1]
    b = facevo.render(chromosome, size=SIZE)
    assert facevo._renderer[1] is first
    assert np.array_equal(a, b)
    r = facevo.Renderer((SIZE, 32), msaa=1)
    assert r.size == (SIZE, 32)
    assert r.render(chromosome).shape == (r.frame_count(chromosome), 32, SIZE, 4)
    assert "llvmpipe" in r.adapter or "lavapipe" in r.adapter.lower()


def test_depth_on_request(chromosome):
    rgba, depth = facevo.render(chromosome, size=SIZE, frame_cap=2, depth=True)
    assert depth.dtype == np.float32 and depth.shape == rgba.shape[:3]
    assert np.isinf(depth[:, 0, 0]).all()  # a corner is background
    centre = depth[:, SIZE // 2, SIZE // 2]
    assert np.isfinite(centre).all() and (centre > 0).all()


def test_rendering_releases_the_gil(chromosome):
    """While a render runs in a thread, Python code keeps running in this one."""
    r = facevo.Renderer(SIZE)
    done = threading.Event()
    t = threading.Thread(target=lambda: (r.render(chromosome, frame_cap=20), done.set()))
    ticks = 0
    t.start()
    while not done.is_set():
        ticks += 1
    t.join()
    assert ticks > 1000


def test_ctrl_c_stops_a_long_render_and_the_renderer_goes_on(chromosome):
    """An interrupt a quarter into a render (130 frames) ends the call with the handler's
    exception within a few frames, not when the render is done: the handler runs well within
    the rest of the render's time (the stream renders 8 frames a batch). Relative to the same
    render's duration measured just before (after a warm-up), so a slow machine does not
    change it."""
    r = facevo.Renderer(256)
    assert r.frame_count(chromosome, frame_cap=30) > 100
    r.render(facevo.Chromosome.neutral())
    start = time.monotonic()
    r.render(chromosome, frame_cap=30)
    whole = time.monotonic() - start
    waited = seconds_to_interrupt(lambda: r.render(chromosome, frame_cap=30), whole / 4)
    assert waited < whole / 4, f"interrupt handled {waited:.2f} s after it came; render {whole:.2f} s"
    assert r.render(facevo.Chromosome.neutral()).shape == (1, 256, 256, 4)


def test_a_signal_handler_calling_the_rendering_renderer_gets_an_error_not_a_deadlock(chromosome):
    """The handler runs on the thread that holds the renderer: its render is refused."""
    r = facevo.Renderer(256)
    r.render(facevo.Chromosome.neutral())

    def render_again(signum, frame):
        r.render(facevo.Chromosome.neutral())

    before = signal.signal(signal.SIGINT, render_again)
    timer = threading.Timer(0.3, _thread.interrupt_main)
    try:
        timer.start()
        with pytest.raises(facevo.FacevoError, match="rendering on this thread already"):
            r.render(chromosome, frame_cap=30)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, before)
    assert r.render(facevo.Chromosome.neutral()).shape == (1, 256, 256, 4)


def test_threads_sharing_one_renderer_take_turns(chromosome):
    """One Renderer (and facevo.render) used from several threads: each call waits its turn."""
    r = facevo.Renderer(SIZE, msaa=1)
    want = r.render(chromosome, frame_cap=2)
    results, errors = [], []

    def work(call):
        try:
            results.append(call())
        except Exception as e:  # noqa: BLE001 (collected for the assertion)
            errors.append(e)

    calls = [lambda: r.render(chromosome, frame_cap=2)] * 3 + \
        [lambda: facevo.render(chromosome, size=np.int64(SIZE), frame_cap=2, msaa=1)] * 3
    threads = [threading.Thread(target=work, args=(c,)) for c in calls]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and len(results) == 6
    assert all(np.array_equal(x, want) for x in results)


def test_bad_settings_raise_facevo_error(chromosome):
    with pytest.raises(facevo.FacevoError, match="frame cap 0"):
        facevo.render(chromosome, size=SIZE, frame_cap=0)
    with pytest.raises(facevo.FacevoError, match="easing"):
        facevo.render(chromosome, size=SIZE, easing="bounce")
    with pytest.raises(facevo.FacevoError, match="msaa"):
        facevo.Renderer(SIZE, msaa=3)
    with pytest.raises(facevo.FacevoError, match="nope.rig.json"):
        facevo.Renderer(SIZE, rig="nope.rig.json")
    # An empty adapter name is part of every adapter's name: refused, as the CLI refuses it.
    with pytest.raises(facevo.FacevoError, match="adapter"):
        facevo.Renderer(SIZE, adapter="")
    # A float size is named as such (it said "'float' object is not iterable").
    with pytest.raises(TypeError, match=r"size: expected an int \(square\) or a \(width, "
                                        r"height\) pair, got 64.0"):
        facevo.render(chromosome, size=64.0)
