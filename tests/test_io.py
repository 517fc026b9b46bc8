import os

import numpy as np
import pytest
from PIL import Image

from nakawari.io import InputError, read_image, write_bytes_atomic, write_png


def test_png_round_trip_uint8_and_uint16(tmp_path):
    rgb = np.random.default_rng(0).integers(0, 256, (7, 9, 3), dtype=np.uint8)
    write_png(tmp_path / "rgb.png", rgb)
    assert np.array_equal(read_image(tmp_path / "rgb.png"), rgb)
    lab = np.arange(63, dtype=np.uint16).reshape(7, 9) * 1000
    write_png(tmp_path / "lab.png", lab)
    back = np.asarray(Image.open(tmp_path / "lab.png"))
    assert back.dtype == np.uint16 and np.array_equal(back, lab)


def test_atomic_write_leaves_no_temporary_and_keeps_old_file_on_failure(tmp_path, monkeypatch):
    target = tmp_path / "f.bin"
    write_bytes_atomic(target, b"old")

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        write_bytes_atomic(target, b"new")
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.bin"]


def test_written_files_are_world_readable(tmp_path):
    write_bytes_atomic(tmp_path / "x", b"1")
    assert (tmp_path / "x").stat().st_mode & 0o044 == 0o044


def test_zero_pixel_image_is_refused(tmp_path, monkeypatch):
    p = tmp_path / "z.png"
    Image.new("RGB", (1, 1)).save(p)
    class Fake:
        size = (0, 5)
        def __enter__(self): return self
        def __exit__(self, *a): return False
    monkeypatch.setattr("nakawari.io._images.Image.open", lambda _: Fake())
    with pytest.raises(InputError, match="0 pixels"):
        read_image(p)


def test_transparent_lines_in_alpha_come_out_dark(tmp_path):
    a = np.zeros((4, 4, 4), np.uint8)
    a[1, :, 3] = 255  # an opaque black row on a transparent sheet
    Image.fromarray(a, "RGBA").save(tmp_path / "t.png")
    im = read_image(tmp_path / "t.png")
    assert (im[1] == 0).all() and (im[0] == 255).all()
