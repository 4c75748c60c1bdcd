"""jbopt.plots.png: the PNG writer of the figures, read back by Pillow (an independent decoder)
and compared pixel for pixel with matplotlib's own ``savefig``."""
import io
import zlib

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

from jbopt.plots.common import DPI, save_figure
from jbopt.plots.png import encode_png


def _decode(data: bytes) -> Image.Image:
    im = Image.open(io.BytesIO(data))
    im.load()
    return im


@pytest.mark.parametrize("shape", [(1, 1), (3, 5), (64, 17)])
def test_random_rgba_round_trips(shape):
    # random pixels exercise the filter's wrap-around (row minus row above, mod 256)
    rng = np.random.default_rng(sum(shape))
    rgba = rng.integers(0, 256, size=(*shape, 4), dtype=np.uint8)
    im = _decode(encode_png(rgba))
    assert im.mode == "RGBA"
    assert np.array_equal(np.asarray(im), rgba)


def test_opaque_image_keeps_its_pixels_and_tags():
    rng = np.random.default_rng(1)
    rgba = rng.integers(0, 256, size=(20, 30, 4), dtype=np.uint8)
    rgba[:, :, 3] = 255
    im = _decode(encode_png(rgba, dpi=120, text={"Software": "test"}))
    assert np.array_equal(np.asarray(im.convert("RGBA")), rgba)
    assert im.info["Software"] == "test"
    # pHYs holds whole pixels per metre: 4724 /m = 119.99 dpi, as matplotlib's own files say
    assert im.info["dpi"] == pytest.approx((120, 120), abs=0.02)


def test_chunks_carry_valid_crcs():
    data = encode_png(np.zeros((4, 4, 4), np.uint8), dpi=72, text={"a": "b"})
    pos, kinds = 8, []
    while pos < len(data):
        n = int.from_bytes(data[pos:pos + 4], "big")
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        crc = int.from_bytes(data[pos + 8 + n:pos + 12 + n], "big")
        assert crc == zlib.crc32(kind + body) & 0xFFFFFFFF, kind
        kinds.append(kind)
        pos += 12 + n
    assert kinds == [b"IHDR", b"pHYs", b"tEXt", b"IDAT", b"IEND"]


def test_refuses_what_is_not_rgba_bytes():
    with pytest.raises(ValueError, match="uint8"):
        encode_png(np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(ValueError, match="uint8"):
        encode_png(np.zeros((4, 4, 4), np.float64))


def test_save_figure_pixels_equal_savefig(tmp_path):
    fig = Figure(figsize=(3.0, 2.0), dpi=DPI)
    ax = fig.subplots()
    x = np.linspace(0, 1, 30)
    ax.plot(x, np.sin(6 * x), label="sin")
    ax.pcolormesh(np.outer(x, x), cmap="magma_r")
    ax.legend()
    ax.set_title("title")
    path = tmp_path / "sub" / "f.png"  # the folder is made
    save_figure(fig, path)
    ours = _decode(path.read_bytes()).convert("RGBA")
    theirs = io.BytesIO()
    fig.savefig(theirs, format="png", dpi=DPI)
    theirs = _decode(theirs.getvalue()).convert("RGBA")
    assert ours.size == theirs.size
    assert np.array_equal(np.asarray(ours), np.asarray(theirs))
    assert _decode(path.read_bytes()).info["Software"].startswith("Matplotlib version")


def test_save_figure_keeps_savefig_for_other_formats(tmp_path):
    fig = Figure(figsize=(2.0, 2.0))
    fig.subplots().plot([0, 1], [1, 0])
    save_figure(fig, tmp_path / "f.svg")
    assert (tmp_path / "f.svg").read_text().lstrip().startswith("<?xml")
