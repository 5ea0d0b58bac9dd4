#!/usr/bin/env python3
"""Puts the same crop of two or more renders side by side, magnified with nearest-neighbour
pixels, for before/after pictures in the docs (the renders come from `yamidama render`).
    tools/crop-compare.py a.png b.png [c.png ...] out.png X Y W H SCALE
Only the standard library: PNG (8-bit RGBA, as the renderer writes) is decoded and encoded here."""
import struct
import sys
import zlib


def read_png(path):
    d = open(path, "rb").read()
    i, w, h, data = 8, 0, 0, b""
    while i < len(d):
        n = struct.unpack(">I", d[i:i + 4])[0]
        kind, body = d[i + 4:i + 8], d[i + 8:i + 8 + n]
        if kind == b"IHDR":
            w, h = struct.unpack(">II", body[:8])
        elif kind == b"IDAT":
            data += body
        i += 12 + n
    raw, bpp = zlib.decompress(data), 4
    stride, rows, prev, pos = w * bpp, [], bytearray(w * bpp), 0
    for _ in range(h):
        f, line = raw[pos], bytearray(raw[pos + 1:pos + 1 + stride])
        pos += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, rows


def write_png(path, w, h, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


paths, out_path = sys.argv[1:-6], sys.argv[-6]
x0, y0, cw, ch, s = (int(v) for v in sys.argv[-5:])
images = [read_png(p)[2] for p in paths]
gap = 4
rows = []
for y in range(ch * s):
    row = bytearray()
    for k, img in enumerate(images):
        for x in range(cw * s):
            sx, sy = x0 + x // s, y0 + y // s
            row += img[sy][sx * 4:sx * 4 + 4]
        if k + 1 < len(images):
            row += bytes([255, 255, 255, 255]) * gap
    rows.append(row)
write_png(out_path, cw * s * len(images) + gap * (len(images) - 1), ch * s, rows)
