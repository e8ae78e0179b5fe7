#!/usr/bin/python3
"""An outside decoder reads our bus: a candump log (erm-ecu --log, erm-sim ecu --log, candump -L)
is parsed by python-can, each frame decoded with erm.dbc by canmatrix (Debian's packages, not our
codec), and every signal of erm's frames compared with the run's telemetry (CSV, one row per
tick). The k-th ActuatorCommand and ErmStatus answer telemetry row k.

Exit 0 when every signal matches; else 1, naming the first frame and signal that does not.
"""
import argparse
import csv
import math
import sys

import can
import canmatrix
import canmatrix.formats

STATES = {"monitoring": 0, "responding": 1, "failsafe": 2}
ACTION_TOLERANCE = 0.5 / 65535 + 1e-9  # half a u16 step
ERROR_TOLERANCE = 0.125 + 1e-9         # half of ErmStatus's 0.25
MARGIN_MIN, MARGIN_MAX = -8191.75, 8191.75  # DetectionMargin's range (raw -32768 means none)


def fail(message):
    print("check_candump: " + message)
    sys.exit(1)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dbc", required=True)
    parser.add_argument("--log", required=True, help="candump log (candump -L format)")
    parser.add_argument("--telemetry", required=True, help="the run's telemetry CSV")
    parser.add_argument("--lockstep", action="store_true", help="also: the frame echo is the tick mod 256")
    parser.add_argument("--times", action="store_true", help="also: the frames' times are their ticks' (a log on the simulation's time line)")
    args = parser.parse_args()

    db = canmatrix.formats.loadp_flat(args.dbc)
    with open(args.telemetry, newline="") as f:
        rows = list(csv.DictReader(f))
    frames = {"ActuatorCommand": [], "ErmStatus": []}
    for message in can.CanutilsLogReader(args.log):
        frame = db.frame_by_id(canmatrix.ArbitrationId(message.arbitration_id))
        if frame is None:
            fail(f"{args.log}: ID 0x{message.arbitration_id:X} is not in {args.dbc}")
        signals = {name: s.phys_value for name, s in frame.decode(bytes(message.data)).items()}
        raw = {name: s.raw_value for name, s in frame.decode(bytes(message.data)).items()}
        if frame.name in frames:
            frames[frame.name].append((message.timestamp, signals, raw))

    for name, seen in frames.items():
        if len(seen) != len(rows):
            fail(f"{len(seen)} {name} frames in {args.log}, {len(rows)} ticks in {args.telemetry}")

    def expect(ok, k, name, signal, got, want):
        if not ok:
            fail(f"tick {k}: {name}.{signal} = {got}, telemetry says {want}")

    for k, row in enumerate(rows):
        state = STATES[row["state"]]
        step = int(row["response_step"])
        error = float(row["error"]) if row["error"] else math.nan
        time_s = int(row["time_ns"]) / 1e9
        for name in frames:
            stamp, s, raw = frames[name][k]
            expect(int(s["SupervisorState"]) == state, k, name, "SupervisorState", s["SupervisorState"], row["state"])
            expect(int(s["ResponseStep"]) == step, k, name, "ResponseStep", s["ResponseStep"], step)
            expect(int(s["AliveCounter"]) == k % 16, k, name, "AliveCounter", s["AliveCounter"], k % 16)
            if args.times:
                expect(abs(stamp - time_s) < 1e-6, k, name, "(time)", stamp, time_s)
        _, a, _ = frames["ActuatorCommand"][k]
        for signal in ("A1", "A2"):
            want = float(row[signal.lower()])
            expect(abs(float(a[signal]) - want) <= ACTION_TOLERANCE, k, "ActuatorCommand", signal, a[signal], want)
        if args.lockstep:
            expect(int(a["FrameEcho"]) == k % 256, k, "ActuatorCommand", "FrameEcho", a["FrameEcho"], k % 256)
        _, e, e_raw = frames["ErmStatus"][k]
        if math.isnan(error):
            expect(e_raw["ErrorEt"] == 0xFFFF, k, "ErmStatus", "ErrorEt", e_raw["ErrorEt"], "none (raw 65535)")
        else:
            expect(abs(float(e["ErrorEt"]) - error) <= ERROR_TOLERANCE, k, "ErmStatus", "ErrorEt", e["ErrorEt"], error)
        if e_raw["DetectionMargin"] != -32768:
            margin = min(max(float(row["margin"]), MARGIN_MIN), MARGIN_MAX)  # sent clamped to the signal's range
            expect(abs(float(e["DetectionMargin"]) - margin) <= ERROR_TOLERANCE, k, "ErmStatus", "DetectionMargin",
                   e["DetectionMargin"], margin)
    print(f"check_candump: {len(rows)} ActuatorCommand and {len(rows)} ErmStatus frames decoded with canmatrix "
          f"match the telemetry signal by signal")


if __name__ == "__main__":
    main()
