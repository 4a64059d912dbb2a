#!/usr/bin/env python3
"""Writes the seed corpus tests/data/packet_corpus/ for the Space Packet decoder fuzzer.

Each file is one datagram: valid packets (built with an independent bit-by-bit CRC-16-CCITT)
and one of each malformation the decoder must name. Deterministic: rerunning rewrites the
same bytes. Usage: python3 fuzz/make_seed_corpus.py [OUTDIR]
"""
import os
import sys


def crc16(data, crc=0xFFFF):
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


def packet(apid, payload, tc=False, sec=False, seq=0, flags=3, version=0, length=None):
    w0 = (version << 13) | (int(tc) << 12) | (int(sec) << 11) | apid
    w1 = (flags << 14) | seq
    dl = len(payload) + 1 if length is None else length
    body = w0.to_bytes(2, "big") + w1.to_bytes(2, "big") + dl.to_bytes(2, "big") + payload
    return body + crc16(body).to_bytes(2, "big")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(__file__), "..", "tests", "data", "packet_corpus")
    os.makedirs(out, exist_ok=True)
    good = packet(0x123, bytes([1, 2, 3]), seq=5)
    cases = {
        "valid_tm_apid123.bin": good,
        "valid_tc_sechdr_maxapid.bin": packet(0x7FF, bytes(range(16)), tc=True, sec=True,
                                              seq=0x3FFF, flags=1),
        "valid_empty_payload.bin": packet(0x010, b""),
        "valid_large_payload.bin": packet(0x042, bytes((i * 37) & 0xFF for i in range(1000))),
        "empty.bin": b"",
        "one_octet.bin": b"\x01",
        "header_only.bin": good[:6],
        "truncated_by_one.bin": good[:-1],
        "extended_by_one.bin": good + b"\x00",
        "bad_version.bin": packet(0x123, bytes([1, 2, 3]), version=5),
        "bad_crc.bin": good[:-1] + bytes([good[-1] ^ 0x01]),
        "length_field_max.bin": packet(0x123, bytes([1, 2, 3]), length=0xFFFF),
        "length_field_zero.bin": packet(0x123, b"", length=0),
    }
    for name, data in cases.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
