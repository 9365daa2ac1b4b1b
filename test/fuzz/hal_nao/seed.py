#!/usr/bin/env python3
"""Writes one LoLA sensor frame (896 bytes, msgpack, float32 values) built by hand: the seed
corpus of the decoder fuzzer."""
import struct
import sys


def s(text):
    b = text.encode()
    return bytes([0xa0 | len(b)]) + b


def arr(n):
    return bytes([0x90 | n]) if n < 16 else b"\xdc" + struct.pack(">H", n)


def floats(key, values):
    return s(key) + arr(len(values)) + b"".join(b"\xca" + struct.pack(">f", v) for v in values)


out = bytes([0x8d])
out += floats("Stiffness", [1.0] * 25) + floats("Position", [0.1 * i for i in range(25)])
out += floats("Temperature", [30.0] * 25) + floats("Current", [0.1] * 25)
out += floats("Battery", [0.9, 0.0, -1.2, 31.0]) + floats("Accelerometer", [0.0, 0.0, -9.81])
out += floats("Gyroscope", [0.0] * 3) + floats("Angles", [0.0] * 2) + floats("Sonar", [0.5, 1.2])
out += floats("FSR", [0.6] * 8) + floats("Touch", [0.0] * 14)
out += s("Status") + arr(25) + bytes([0] * 25)
out += s("RobotConfig") + arr(4) + s("P0000074A05S94F00014") + s("6.0.0") + s("P0000073A07S94F00049") + s("6.0.0")
assert len(out) == 896, len(out)
with open(sys.argv[1], "wb") as f:
    f.write(out)
