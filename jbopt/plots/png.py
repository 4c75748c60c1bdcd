"""A PNG writer for rendered figures: the Agg canvas's pixels, one fixed filter, zlib level 1.

Why not Pillow, which matplotlib's ``savefig`` uses: Pillow picks a PNG filter per row by trying
all five on every row, whatever the compression level. On the cycle plots (up to 1560x1524
pixels, mostly flat colour) that took up to 49 ms a figure, 230 ms for the nine, where this
writer takes 14 ms and 71 ms (measured: docs/speed.md). The "Up" filter (each row minus the one
above) suits plots, whose rows repeat. The files are about as large as Pillow's at level 1
(171 kB against 165 kB for film_maps.png). The pixels are matplotlib's own: tests compare them
with ``savefig``'s.

The format: PNG specification (ISO/IEC 15948, W3C 2003), chunks IHDR, pHYs, tEXt, IDAT, IEND.
"""
from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
UP_FILTER = 2  # PNG filter type 2: Raw(x) - Prior(x), mod 256


def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def encode_png(rgba: np.ndarray, dpi: float | None = None, text: dict | None = None) -> bytes:
    """The PNG file (8-bit RGBA) of an (height, width, 4) uint8 RGBA image.

    ``dpi`` goes into a pHYs chunk (pixels per metre), ``text`` into tEXt chunks (Latin-1).
    RGBA even where the image is opaque: dropping the alpha channel is a strided copy that
    costs more (10 ms on film_maps.png) than compressing it (its filtered bytes are all 0)."""
    rgba = np.asarray(rgba)
    if rgba.dtype != np.uint8 or rgba.ndim != 3 or rgba.shape[2] != 4:
        raise ValueError(f"encode_png: expected a (height, width, 4) uint8 image, got "
                         f"{rgba.dtype} {rgba.shape}")
    rgba = np.ascontiguousarray(rgba)
    height, width = rgba.shape[:2]
    rows = np.empty((height, width * 4 + 1), np.uint8)
    rows[:, 0] = UP_FILTER
    body = rows[:, 1:].reshape(height, width, 4)
    body[0] = rgba[0]
    np.subtract(rgba[1:], rgba[:-1], out=body[1:])  # uint8 arithmetic wraps: mod 256
    out = [SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0))]
    if dpi is not None:
        per_metre = int(round(dpi / 0.0254))
        out.append(_chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)))
    for key, value in (text or {}).items():
        out.append(_chunk(b"tEXt", key.encode("latin-1") + b"\0" + value.encode("latin-1")))
    out.append(_chunk(b"IDAT", zlib.compress(rows, 1)))
    out.append(_chunk(b"IEND", b""))
    return b"".join(out)


def render(fig, dpi: float) -> np.ndarray:
    """``fig`` drawn by Agg at ``dpi``: its (height, width, 4) RGBA pixels, as ``savefig``
    would draw them for a PNG with the default face colour ('auto': the figure's own)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    old = fig.dpi
    fig.dpi = dpi
    try:
        canvas.draw()
        return np.array(canvas.buffer_rgba())
    finally:
        fig.dpi = old


def save_png(fig, path, dpi: float) -> None:
    """Write ``fig`` as the PNG file ``path``, with matplotlib's Software tag."""
    import matplotlib

    software = f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"
    Path(path).write_bytes(encode_png(render(fig, dpi), dpi=dpi, text={"Software": software}))
