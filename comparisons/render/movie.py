"""Animations of a run: GIF (Pillow) and MP4 (H.264 through imageio-ffmpeg's ffmpeg), one colour range.

Every frame carries the time stamp and the colour bar in physical units
(:class:`.frame.FrameRenderer` with decorations); the colour range is the
field's over the whole run, fixed across frames. Frames are rendered once and
written to every format asked for. ``progress(done, total)`` is called after
each frame.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from taperchain.errors import UnavailableError

from .frame import FrameRenderer

FORMATS = ("gif", "mp4")


def mp4_writer():
    """imageio-ffmpeg (its own static ffmpeg), or UnavailableError saying how to get it."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise UnavailableError("MP4 needs the imageio-ffmpeg package (pip install imageio-ffmpeg; pinned in "
                               "requirements.lock); --format gif works without it") from None
    return imageio_ffmpeg


def movie(frames, stem: str | Path, *, indices, field: str, view: str, formats=FORMATS, size=(800, 600),
          fps: float = 10.0, progress=None) -> list[Path]:
    """Write ``stem.gif`` and/or ``stem.mp4`` of ``frames`` at ``indices``; returns the files written."""
    stem = Path(stem)
    writer = mp4_writer() if "mp4" in formats else None  # refuse before any rendering
    size = tuple(int(s) // 2 * 2 for s in size)  # H.264 (yuv420p) wants even sizes
    renderer = FrameRenderer(frames, field=field, view=view, size=size)
    images = []
    mp4 = None
    try:
        if writer is not None:
            mp4 = writer.write_frames(str(stem.with_suffix(".mp4")), size, fps=fps, codec="libx264",
                                      pix_fmt_out="yuv420p", quality=7, macro_block_size=2,
                                      ffmpeg_log_level="error")
            mp4.send(None)
        for k, index in enumerate(indices):
            image = renderer.render(index)
            if mp4 is not None:
                mp4.send(np.ascontiguousarray(image))
            if "gif" in formats:
                images.append(image)
            if progress is not None:
                progress(k + 1, len(indices))
    finally:
        renderer.close()
        if mp4 is not None:
            mp4.close()
    written = []
    if "gif" in formats:
        from PIL import Image

        pictures = [Image.fromarray(im).quantize(colors=255, method=Image.Quantize.MEDIANCUT) for im in images]
        path = stem.with_suffix(".gif")
        pictures[0].save(path, save_all=True, append_images=pictures[1:], duration=int(round(1000 / fps)), loop=0,
                         optimize=False, disposal=1)
        written.append(path)
    if "mp4" in formats:
        written.append(stem.with_suffix(".mp4"))
    return written


def gif_frames(path: str | Path) -> int:
    """Number of frames in a GIF."""
    from PIL import Image

    with Image.open(path) as image:
        return image.n_frames


def mp4_frames(path: str | Path) -> int:
    """Number of frames in an MP4 (decoded by ffmpeg)."""
    return mp4_writer().count_frames_and_secs(str(path))[0]
