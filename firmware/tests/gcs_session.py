#!/usr/bin/env python3
"""An independent ground station (pymavlink) for the emulator tests.

    gcs_session.py PORT upload MISSION_JSON   upload the mission, ignoring the vehicle's first
                                              request for item 1 (so it must time out and ask
                                              again), set STEER_KP = 0.3, test the cut-down
                                              relay with COMMAND_LONG, then download
    gcs_session.py PORT download              download the mission and read STEER_KP

MISSION_JSON is a list of [lat_deg, lon_deg, alt_m]. Prints one JSON object with what the
vehicle answered. Connects to the simavr harness's TCP bridge of USART0.
"""
import json
import os
import sys
import time

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

TIMEOUT_S = 10


def connect(port):
    deadline = time.time() + TIMEOUT_S
    while True:
        try:
            return mavutil.mavlink_connection(
                f"tcp:127.0.0.1:{port}", source_system=255, source_component=190, autoreconnect=False
            )
        except OSError:
            if time.time() > deadline:
                raise
            time.sleep(0.1)


def wait(conn, types, timeout=TIMEOUT_S):
    m = conn.recv_match(type=types, blocking=True, timeout=timeout)
    if m is None:
        raise SystemExit(f"timed out waiting for {types}")
    return m


def upload(conn, mission):
    out = {"requests": []}
    conn.mav.mission_count_send(1, 1, len(mission), 0)
    dropped = False
    while True:
        m = wait(conn, ["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"])
        if m.get_type() == "MISSION_ACK":
            out["ack"] = m.type
            return out
        out["requests"].append([m.seq, time.time()])
        if m.seq == 1 and not dropped:
            dropped = True  # pretend the radio lost it: the vehicle must re-request
            continue
        lat, lon, alt = mission[m.seq]
        conn.mav.mission_item_int_send(
            1, 1, m.seq, mavutil.mavlink.MAV_FRAME_GLOBAL_INT, mavutil.mavlink.MAV_CMD_NAV_WAYPOINT,
            0, 1, 0, 0, 0, 0, int(round(lat * 1e7)), int(round(lon * 1e7)), alt, 0,
        )


def download(conn):
    conn.mav.mission_request_list_send(1, 1, 0)
    n = wait(conn, "MISSION_COUNT").count
    items = []
    for seq in range(n):
        conn.mav.mission_request_int_send(1, 1, seq, 0)
        it = wait(conn, "MISSION_ITEM_INT")
        items.append({"seq": it.seq, "lat_e7": it.x, "lon_e7": it.y, "alt_m": it.z, "frame": it.frame})
    conn.mav.mission_ack_send(1, 1, 0, 0)
    return items


def read_param(conn, name):
    conn.mav.param_request_read_send(1, 1, name.encode(), -1)
    while True:
        m = wait(conn, "PARAM_VALUE")
        if m.param_id == name:
            return m.param_value


def main():
    port, mode = int(sys.argv[1]), sys.argv[2]
    conn = connect(port)
    hb = wait(conn, "HEARTBEAT")
    result = {"heartbeat_type": hb.type, "mavlink2": conn.WIRE_PROTOCOL_VERSION == "2.0"}
    if mode == "upload":
        mission = json.loads(sys.argv[3])
        result["upload"] = upload(conn, mission)
        conn.mav.param_set_send(1, 1, b"STEER_KP", 0.3, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
        wait(conn, "PARAM_VALUE")
        # Ground test of the cut-down relay: MAV_CMD_DO_SET_RELAY(relay 0, on).
        conn.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_DO_SET_RELAY, 0, 0, 1, 0, 0, 0, 0, 0)
        ack = wait(conn, "COMMAND_ACK")
        result["relay_ack"] = [ack.command, ack.result]
    result["items"] = download(conn)
    result["steer_kp"] = read_param(conn, "STEER_KP")
    print(json.dumps(result))
    conn.close()


if __name__ == "__main__":
    main()
