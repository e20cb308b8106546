#!/usr/bin/env python3
"""Writes the seeds of fuzz_png (tests/fuzz/fuzz_png.cpp): [u8 flags][PNG bytes], flags bit 0 "fix
the IHDR CRC", bit 1 "16x8 RGB" (else 16x8 grey). Standard library only.
  make_png_seeds.py OUT_DIR"""
import struct
import sys
import zlib

W, H = 16, 8


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png(width, height, depth, colour, samples_per_pixel, interlace=0, extra=b""):
    ihdr = struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, interlace)
    row_bytes = width * samples_per_pixel * depth // 8
    rows = b"".join(b"\x00" + bytes((x * 7 + y * 31) % 251 for x in range(row_bytes)) for y in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"IDAT", zlib.compress(rows)) +
            chunk(b"IEND", b""))


def main(out):
    grey = png(W, H, 8, 0, 1)
    seeds = {
        "grey-16x8": b"\x00" + grey,
        "rgb-16x8": b"\x02" + png(W, H, 8, 2, 3),
        "grey-16bit": b"\x00" + png(W, H, 16, 0, 1),
        "grey-interlaced": b"\x01" + png(W, H, 8, 0, 1, interlace=1),
        "palette": b"\x02" + png(W, H, 8, 3, 1, extra=chunk(b"PLTE", bytes(range(256)) * 3)),
        "grey-truncated": b"\x00" + grey[: len(grey) // 2],
        "huge-header": b"\x01" + png(30000, 30000, 8, 0, 1)[:33] + grey[33:],
    }
    for name, data in seeds.items():
        with open(f"{out}/{name}", "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main(sys.argv[1])
