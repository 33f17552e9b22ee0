"""Tests of zrm_pin.show.figures._common: save_png writes the same bytes for the same figure, pixels only."""

from __future__ import annotations

from zrm_pin.show.figures import plot_trajectory, save_png


def _png_chunks(data: bytes) -> list[bytes]:
    """Return the chunk types of a PNG file, read from its bytes (signature, then length, type, data, CRC)."""
    import struct

    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    kinds, at = [], 8
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        kinds.append(data[at + 4:at + 8])
        at += 12 + length
    return kinds


def test_save_png_gives_the_same_bytes_for_the_same_figure_with_no_text(runs, tmp_path):
    """Two figures built alike and saved apart are byte-identical PNGs holding pixels only (no text or time chunk)."""
    res = runs["small"]
    paths = [tmp_path / "one.png", tmp_path / "two.png"]
    for path in paths:
        save_png(plot_trajectory(res.t, res.q, res.tau, res.wrench[:, 5], "same", tau_max=1.0), path)
    first, second = (p.read_bytes() for p in paths)
    assert first == second
    kinds = _png_chunks(first)
    assert kinds[0] == b"IHDR" and kinds[-1] == b"IEND" and b"IDAT" in kinds
    assert not {b"tEXt", b"zTXt", b"iTXt", b"tIME"} & set(kinds), kinds

