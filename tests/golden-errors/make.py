#!/usr/bin/env python3
"""Make the damaged conformance streams of tests/golden-errors/ from the golden streams.

    python3 tests/golden-errors/make.py      (tests/golden/make.sh runs it)

Every case is a golden stream of tests/golden/ with one precise defect, made here at
the chunk level (docs/FORMAT.md: 8-byte magic, then chunks tag[4] + u32 LE length +
payload + u32 LE CRC-32 of tag, length and payload, with zlib's CRC-32).  Where a
case must get past the checksums (an unknown chunk, a newer version), the CRC is
recomputed.  The expected outcome of each case is written down here from the
definition of the format, not from what the decoder does, into EXPECTED:

    NAME STATUS LEVELS [TEXT]

STATUS is what vt_decoder_finish returns (a VT_E_* name, or VT_OK), LEVELS what
vt_decoder_levels_done returns then, TEXT (optional, the rest of the line) a piece of
vt_decoder_errmsg that says where the problem is.  tests/golden/golden_errors.c checks
them with the library, tests/golden/golden_test.sh through `voroterra decode`.

The same script writes the seed corpus of the decoder fuzz target,
tests/fuzz/corpus/fuzz_decoder/seed-*: two control bytes (see fuzz_decoder.c) and a
valid, truncated or damaged stream, and the reproducers of two findings of the
fuzzer that are made from golden streams (see the end of main); other crash-*
reproducers are left alone.
"""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
GOLDEN = os.path.join(ROOT, "tests", "golden")
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus", "fuzz_decoder")
MAGIC = b"\x89VTZ\r\n\x1a\n"


class Chunk:
    def __init__(self, tag, payload, offset):
        self.tag, self.payload, self.offset = tag, payload, offset

    def raw(self, crc=None):
        head = self.tag + struct.pack("<I", len(self.payload))
        if crc is None:
            crc = zlib.crc32(head + self.payload)
        return head + self.payload + struct.pack("<I", crc)


def chunk(tag, payload):
    return Chunk(tag, payload, -1).raw()


def parse(data):
    """The chunks of a well-formed stream, checked as strictly as a decoder would."""
    assert data[:8] == MAGIC, "not a stream"
    out, at = [], 8
    while at < len(data):
        tag = data[at:at + 4]
        (n,) = struct.unpack_from("<I", data, at + 4)
        payload = data[at + 8:at + 8 + n]
        (crc,) = struct.unpack_from("<I", data, at + 8 + n)
        assert crc == zlib.crc32(data[at:at + 8 + n]), "golden stream with a bad CRC"
        out.append(Chunk(tag, payload, at))
        at += 12 + n
    assert out[0].tag == b"HEAD" and out[-1].tag == b"END ", "golden stream layout"
    return out


def join(chunks):
    return MAGIC + b"".join(c if isinstance(c, bytes) else c.raw() for c in chunks)


def flip(data, offset, bit):
    b = bytearray(data)
    b[offset] ^= 1 << bit
    return bytes(b)


def find_once(data, needle):
    """The offset of a header field found by its value (robust to layout changes)."""
    at = data.find(needle)
    assert at >= 0 and data.find(needle, at + 1) < 0, "field %r not unique" % needle
    return at


def load(name):
    with open(os.path.join(GOLDEN, name + ".vtz"), "rb") as f:
        data = f.read()
    return data, parse(data)


def main():
    holes, hc = load("holes")  # HEAD, MASK, LEVL x 3, END
    points, pc = load("points")  # HEAD, LEVL x 3, END
    assert [c.tag for c in hc] == [b"HEAD", b"MASK"] + [b"LEVL"] * 3 + [b"END "]
    assert [c.tag for c in pc] == [b"HEAD"] + [b"LEVL"] * 3 + [b"END "]
    head, mask, l0, l1, l2, end = hc
    ver_minor = struct.unpack_from("<H", head.payload, 2)[0]

    def with_head(payload):
        return join([Chunk(b"HEAD", payload, 0)] + hc[1:])

    cases = []  # name, bytes, status, levels, text

    def case(name, data, status, levels, text=""):
        cases.append((name, data, status, levels, text))

    case("empty", b"", "VT_E_TRUNCATED", 0, "magic (byte 0)")
    case("bad_magic", flip(holes, 1, 1), "VT_E_CORRUPT", 0, "magic")
    case("text_mode_magic", holes[:4] + b"\n" + holes[6:], "VT_E_CORRUPT", 0, "magic")
    case("magic_only", MAGIC, "VT_E_TRUNCATED", 0, "header (byte 8)")
    case("trunc_in_header", holes[:head.offset + 8 + len(head.payload) // 2],
         "VT_E_TRUNCATED", 0, "header")
    case("trunc_in_mask", holes[:mask.offset + 8 + len(mask.payload) // 2],
         "VT_E_TRUNCATED", 0, "byte")
    case("trunc_in_level2", holes[:l2.offset + 8 + len(l2.payload) // 2],
         "VT_E_TRUNCATED", 2, "level 2")
    case("trunc_before_end", holes[:end.offset], "VT_E_TRUNCATED", 3, "end chunk")
    case("flip_in_header", flip(holes, head.offset + 8 + 60, 3), "VT_E_CORRUPT", 0,
         "header chunk at byte 8: checksum")
    case("flip_in_header_crc", flip(holes, head.offset + 8 + len(head.payload), 0),
         "VT_E_CORRUPT", 0, "header chunk at byte 8: checksum")
    case("flip_in_mask", flip(holes, mask.offset + 8, 5), "VT_E_CORRUPT", 0, "checksum")
    case("flip_in_level1", flip(holes, l1.offset + 8 + len(l1.payload) // 2, 6),
         "VT_E_CORRUPT", 1, "level chunk at byte %d: checksum" % l1.offset)
    case("length_out_of_bounds",
         holes[:l1.offset + 4] + struct.pack("<I", 0xFFFFFFFF) + holes[l1.offset + 8:],
         "VT_E_CORRUPT", 1, "byte %d" % l1.offset)
    case("unknown_critical_chunk", join(hc[:3] + [chunk(b"XTRA", b"\x01\x02\x03")] + hc[3:]),
         "VT_E_UNSUPPORTED", 1, "'XTRA' at byte %d" % l1.offset)
    newer = bytearray(head.payload)
    struct.pack_into("<H", newer, 0, 2)
    case("newer_major_version", with_head(bytes(newer)), "VT_E_UNSUPPORTED", 0, "version 2")
    case("levels_swapped", join(hc[:3] + [l2, l1, end]), "VT_E_CORRUPT", 1, "level 1")
    case("mask_missing", join(hc[:1] + hc[2:]), "VT_E_CORRUPT", 0, "mask")
    case("trailing_garbage", holes + b"\xff" * 16, "VT_E_CORRUPT", 3, "")
    case("trailing_chunk", holes + chunk(b"LEVL", b""), "VT_E_CORRUPT", 3, "after the end chunk")
    # The same defect as bytes too few to form a chunk (four zeros; a stray newline, as
    # a text-mode copy or `echo >>` leaves).  Whether the decoder sees it must not
    # depend on how the bytes were fed.
    case("trailing_bytes", holes + b"\x00\x00\x00\x00", "VT_E_CORRUPT", 3, "after the end chunk")
    case("trailing_newline", holes + b"\n", "VT_E_CORRUPT", 3, "after the end chunk")
    case("points_trunc_in_level1", points[:pc[2].offset + 20], "VT_E_TRUNCATED", 1, "level 1")
    case("points_flip_in_level0", flip(points, pc[1].offset + 8 + 9, 2), "VT_E_CORRUPT", 0,
         "level chunk at byte %d: checksum" % pc[1].offset)
    # Valid streams a reader of this version MUST accept: ancillary chunks (a lowercase
    # first letter) anywhere after the header, and a newer minor version with header
    # fields this version does not know.
    case("ok_ancillary_chunks",
         join(hc[:1] + [chunk(b"note", b"ancillary")] + hc[1:3] + [chunk(b"xtra", b"")] + hc[3:5] +
              [chunk(b"ztag", b"\x00" * 7)] + hc[5:]), "VT_OK", 3)
    # a georeference record (u32 length + text after the name; format 1.0 writers leave
    # it empty): valid when it is text, corrupt with a NUL byte
    at = find_once(head.payload, b"\x05holes") + 6  # u8 name_len, name, u32 georef_len
    assert struct.unpack_from("<I", head.payload, at)[0] == 0, "golden with a georeference"

    def with_georef(text):
        return with_head(head.payload[:at] + struct.pack("<I", len(text)) + text +
                         head.payload[at + 4:])

    case("ok_georef", with_georef(b"crs=EPSG:32610\nunits=m\n"), "VT_OK", 3)
    case("georef_with_nul", with_georef(b"crs=EPSG\x0032610\n"), "VT_E_CORRUPT", 0, "NUL")
    # a value step so large that heights k*q (|k| < 2^30) overflow to infinity: the
    # stream is impossible (no encoder writes q beyond its amplitude), and decoding it
    # must neither give infinite heights nor convert infinities to integers
    caldera, cc = load("caldera")
    huge = bytearray(cc[0].payload)
    struct.pack_into("<d", huge, find_once(huge, struct.pack("<d", 0.5)), 1e305)  # q = 0.5
    case("huge_value_step", join([Chunk(b"HEAD", bytes(huge), 0)] + cc[1:]), "VT_E_CORRUPT", 0)
    minor = bytearray(head.payload)
    struct.pack_into("<H", minor, 2, ver_minor + 1)
    case("ok_newer_minor_version", with_head(bytes(minor) + b"\x01\x02\x03\x04\x05"), "VT_OK", 3)

    for f in os.listdir(HERE):
        if f.endswith(".vtz"):
            os.remove(os.path.join(HERE, f))
    with open(os.path.join(HERE, "EXPECTED"), "w") as f:
        f.write("# name status levels_done [text in the error message]   (made by make.py)\n")
        for name, data, status, levels, text in cases:
            with open(os.path.join(HERE, name + ".vtz"), "wb") as g:
                g.write(data)
            f.write(("%s %s %d %s" % (name, status, levels, text)).rstrip() + "\n")

    # Fuzz seeds: control bytes (split, callback / max level) + stream.
    # ctl 0x20: the target recomputes the CRCs, so that mutations reach the decoder.
    seeds = [
        ("grid", 0x01, 0x20, "grid"),
        ("holes", 0x0E, 0xA1, "holes"),
        ("caldera", 0x03, 0x70, "caldera"),
        ("points", 0x00, 0x20, "points"),
        ("points_dec", 0x01, 0x82, "points_dec"),
    ]
    os.makedirs(CORPUS, exist_ok=True)
    for f in os.listdir(CORPUS):
        if f.startswith("seed-"):
            os.remove(os.path.join(CORPUS, f))

    def seed(name, split, ctl, data):
        assert len(data) + 2 < 4096
        with open(os.path.join(CORPUS, "seed-" + name), "wb") as g:
            g.write(bytes([split, ctl]) + data)

    for name, split, ctl, golden in seeds:
        seed(name, split, ctl, load(golden)[0])
    seed("empty", 0x00, 0x00, b"")
    # damaged payloads with their CRCs recomputed by the target (ctl 0x20)
    for name, split, ctl in [("trunc_in_level2", 0x02, 0x00), ("flip_in_level1", 0x01, 0x20),
                             ("flip_in_mask", 0x03, 0x20), ("points_trunc_in_level1", 0x0A, 0x00),
                             ("unknown_critical_chunk", 0x01, 0x00),
                             ("ok_ancillary_chunks", 0x02, 0x00),
                             ("ok_newer_minor_version", 0x03, 0x81),
                             ("ok_georef", 0x02, 0x20),
                             ("trailing_chunk", 0x01, 0x00)]:
        data = [c for c in cases if c[0] == name][0][1]
        seed(name, split, ctl, data)
    # Reproducers of findings of the fuzz target, rebuilt here because a format change
    # invalidates hand-made bytes (other crash-* files, found by the fuzzer, stay as
    # they are): trailing bytes after the end chunk that only a 1-byte feed notices,
    # and a value step so large that heights overflow (UB converting them to int64).
    for name, split, ctl, case_name in [("crash-split-trailing-newline", 0x01, 0x00,
                                         "trailing_newline"),
                                        ("crash-huge-value-step", 0x00, 0x00,
                                         "huge_value_step")]:
        data = [c for c in cases if c[0] == case_name][0][1]
        with open(os.path.join(CORPUS, name), "wb") as g:
            g.write(bytes([split, ctl]) + data)
    print("make.py: %d error streams, %d fuzz seeds" % (len(cases), len(seeds) + 10))


if __name__ == "__main__":
    main()
