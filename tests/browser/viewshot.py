"""Screenshots of the page's 3D view (viser's frame) once SwiftShader has finished drawing it,
instead of a fixed sleep long enough for the slowest run (shared by the test modules of this
folder)."""

from __future__ import annotations

import io
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from PIL import Image

STILL = 0.0005
"""At most this fraction of pixels changed between two shots: the view is drawn and still."""

PAINTED = """n => Promise.race([
    new Promise((done) => { const tick = () => (--n > 0 ? requestAnimationFrame(tick) : done());
                            requestAnimationFrame(tick); }),
    new Promise((done) => setTimeout(done, 5000))])"""
"""Until the frame has run ``n`` animation frames: websocket messages that came before are
applied and drawn (5 s at most: Chrome runs none in an off-screen cross-origin frame)."""


def changed(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels that differ between two shots (channels summed, over 40)."""
    return float((np.abs(a - b).sum(axis=2) > 40).mean())


def view_frame(page):
    return next(frame for frame in page.frames if "/viser/" in frame.url)


def settled_view(page, path: Path | None = None, *, ok: Callable[[np.ndarray], bool] | None = None,
                 timeout: float = 20.0) -> np.ndarray:
    """The 3D view's screenshot (RGB, int16; saved to ``path``) once viser has painted a few
    frames and two shots in a row are alike, with ``ok(image)`` true; at ``timeout``, the
    last shot as it is (the test's own assertion on it then says what is wrong)."""
    view_frame(page).evaluate(PAINTED, 3)
    locator = page.locator("#viser-frame")

    def shot() -> tuple[bytes, np.ndarray]:
        data = locator.screenshot()
        return data, np.asarray(Image.open(io.BytesIO(data)).convert("RGB"), dtype=np.int16)

    deadline = time.monotonic() + timeout
    _, last = shot()
    while True:
        data, image = shot()
        still = image.shape == last.shape and changed(image, last) <= STILL
        if (still and (ok is None or ok(image))) or time.monotonic() > deadline:
            break
        last = image
    if path is not None:
        path.write_bytes(data)
    return image
