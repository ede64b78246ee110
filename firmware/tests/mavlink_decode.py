#!/usr/bin/env python3
"""Independent decoder for the emulator tests: pymavlink's generated `common` dialect.

Reads a harness link log ("T_US BYTE" per line, the bytes the firmware sent on USART0) and
prints one JSON object per decoded message, stamped with the simulated time of its last byte.
A final {"summary": ...} line gives pymavlink's count of bytes it could not frame or check.
"""
import json
import sys

from pymavlink.dialects.v20 import common as mavlink


def main(path):
    mav = mavlink.MAVLink(None)
    mav.robust_parsing = True
    with open(path) as f:
        for line in f:
            t_us, byte = line.split()
            msgs = mav.parse_buffer(bytes([int(byte)])) or []
            for m in msgs:
                if m.get_type() == "BAD_DATA":
                    continue
                d = m.to_dict()
                d = {k: (bytes(v).decode("latin-1") if isinstance(v, (bytes, bytearray)) else v) for k, v in d.items()}
                print(json.dumps({
                    "t_us": float(t_us),
                    "type": m.get_type(),
                    "magic": m.get_msgbuf()[0],
                    "srcSystem": m.get_srcSystem(),
                    "srcComponent": m.get_srcComponent(),
                    "fields": d,
                }, default=list))
    print(json.dumps({"summary": {"receive_errors": mav.total_receive_errors}}))


if __name__ == "__main__":
    main(sys.argv[1])
