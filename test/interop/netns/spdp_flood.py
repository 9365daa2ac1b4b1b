#!/usr/bin/env python3
"""An intruder flooding DDS discovery: RTPS SPDP announcements (DATA(p), RTPS 2.3), each from a new
participant (a fresh GUID prefix), sent by unicast to the metatraffic ports of the participants a
host may run (participant ids 0..N-1 of one domain), as fast as allowed, for a time.

    spdp_flood.py --target IP --domain D [--ids N] [--seconds S] [--rate PARTICIPANTS_PER_S]
                  [--locator IP]

Only what an intruder on the robot's link knows is used: its address and the domain id (the
ports follow from them, RTPS 9.6.1.1). The announced locators point at --locator (default the
target; the test gives the intruder's own address), a port nobody listens on. Prints one JSON line
with what it sent. Used by interop_secure_deploy_test; it sends only to the namespace the test made.
"""
import argparse
import json
import os
import socket
import struct
import time

PID_SENTINEL = 0x0001
PID_PARTICIPANT_LEASE_DURATION = 0x0002
PID_DOMAIN_ID = 0x000F
PID_PROTOCOL_VERSION = 0x0015
PID_VENDORID = 0x0016
PID_DEFAULT_UNICAST_LOCATOR = 0x0031
PID_METATRAFFIC_UNICAST_LOCATOR = 0x0032
PID_PARTICIPANT_GUID = 0x0050
PID_BUILTIN_ENDPOINT_SET = 0x0058

ENTITYID_PARTICIPANT = b"\x00\x00\x01\xc1"
ENTITYID_SPDP_WRITER = b"\x00\x01\x00\xc2"
ENTITYID_SPDP_READER = b"\x00\x01\x00\xc7"
VENDOR = b"\x01\x99"  # not a registered vendor: nobody's vendor-specific parameters apply


def param(pid, value):
    pad = (4 - len(value) % 4) % 4
    return struct.pack("<HH", pid, len(value) + pad) + value + b"\x00" * pad


def locator(ip, port):
    return struct.pack("<iI", 1, port) + b"\x00" * 12 + socket.inet_aton(ip)


def spdp(prefix, sn, domain, ip, port, lease_s):
    params = b"".join([
        param(PID_PROTOCOL_VERSION, b"\x02\x03"),
        param(PID_VENDORID, VENDOR),
        param(PID_PARTICIPANT_GUID, prefix + ENTITYID_PARTICIPANT),
        param(PID_DOMAIN_ID, struct.pack("<I", domain)),
        param(PID_METATRAFFIC_UNICAST_LOCATOR, locator(ip, port)),
        param(PID_DEFAULT_UNICAST_LOCATOR, locator(ip, port + 1)),
        param(PID_PARTICIPANT_LEASE_DURATION, struct.pack("<iI", lease_s, 0)),
        # participant announcer/detector, publications and subscriptions announcer/detector
        param(PID_BUILTIN_ENDPOINT_SET, struct.pack("<I", 0x3F)),
        struct.pack("<HH", PID_SENTINEL, 0),
    ])
    payload = b"\x00\x03\x00\x00" + params  # PL_CDR_LE
    body = struct.pack("<HH", 0, 16) + ENTITYID_SPDP_READER + ENTITYID_SPDP_WRITER + struct.pack("<iI", 0, sn) + payload
    data = struct.pack("<BBH", 0x15, 0x05, len(body)) + body  # DATA, little endian, data present
    return b"RTPS\x02\x03" + VENDOR + prefix + data


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--target", required=True)
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--ids", type=int, default=16, help="participant ids 0..N-1 to reach")
    ap.add_argument("--seconds", type=float, default=30)
    ap.add_argument("--rate", type=float, default=2000, help="new participants per second")
    ap.add_argument("--locator", default=None, help="address the fake participants announce")
    ap.add_argument("--lease", type=int, default=300, help="lease duration they announce, s")
    a = ap.parse_args()
    ports = [7400 + 250 * a.domain + 10 + 2 * i for i in range(a.ids)]
    loc = a.locator or a.target
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4 << 20)
    start = time.monotonic()
    sent = participants = errors = 0
    while True:
        now = time.monotonic()
        if now - start >= a.seconds:
            break
        # Pace by participants announced so far, not by sleeping a fixed time per packet.
        due = int((now - start) * a.rate)
        if participants >= due:
            time.sleep(0.001)
            continue
        prefix = os.urandom(12)
        msg = spdp(prefix, 1, a.domain, loc, 17900, a.lease)
        participants += 1
        for p in ports:
            try:
                s.sendto(msg, (a.target, p))
                sent += 1
            except OSError:
                errors += 1  # ICMP port unreachable from an earlier send: the port is not open
    print(json.dumps({"participants": participants, "datagrams": sent, "errors": errors,
                      "seconds": round(time.monotonic() - start, 2)}))


if __name__ == "__main__":
    main()
