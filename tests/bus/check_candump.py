#!/usr/bin/python3
"""An outside decoder reads our bus: a candump log (erm-ecu --log, erm-sim ecu --log, candump -L)
is parsed by python-can, each frame decoded with erm.dbc by canmatrix (Debian's packages, not our
codec), and every signal of erm's frames compared with the run's telemetry (CSV, one row per
tick). The k-th ActuatorCommand and ErmStatus answer telemetry row k.

Every line must be candump's format (else: the file and line named), every frame as long as the
DBC says, and sealed as the DBC's Crc and AliveCounter signals say (CRC-8 SAE J1850 over the ID's
low and high byte, then bytes 0..6; the DBC's layout of both checked first): a damaged frame or a
DBC that no longer describes the bus fails here, before any signal is compared.

Exit 0 when every signal matches; else 1, with one line naming the first problem (never a
traceback).
"""
import argparse
import csv
import math
import re
import sys

import can
import canmatrix
import canmatrix.formats

STATES = {"monitoring": 0, "responding": 1, "failsafe": 2}
ACTION_TOLERANCE = 0.5 / 65535 + 1e-9  # half a u16 step
ERROR_TOLERANCE = 0.125 + 1e-9         # half of ErmStatus's 0.25
MARGIN_MIN, MARGIN_MAX = -8191.75, 8191.75  # DetectionMargin's range (raw -32768 means none)


LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S{1,15}) ([0-9A-F]{3}|[0-9A-F]{8})#(#[0-9A-F])?((?:[0-9A-F]{2})*)$")
ERROR_FLAG = 0x20000000  # candump's error frames: ID with CAN_ERR_FLAG


class Problem(Exception):
    pass


def fail(message):
    print("check_candump: " + message)
    sys.exit(1)


def crc8(data):  # SAE J1850: polynomial 0x1D, initial 0xFF, final XOR 0xFF
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def check_layout(db, dbc):
    """Every frame carries Crc at bits 56..63 and AliveCounter at 48..51, little-endian, unsigned."""
    for frame in db.frames:
        for name, start, size in (("Crc", 56, 8), ("AliveCounter", 48, 4)):
            s = frame.signal_by_name(name)
            if s is None or s.start_bit != start or s.size != size or not s.is_little_endian or s.is_signed:
                raise Problem(f"{dbc}: {frame.name}.{name}: expected {start}|{size}@1+, the bus's seal")


def check_lines(log):
    """candump's format, line by line, before python-can reads the file."""
    with open(log) as f:
        for n, line in enumerate(f, 1):
            if not LINE.match(line.rstrip("\n")):
                raise Problem(f"{log}:{n}: not a candump -L line: {line.rstrip()[:80]!r}")


def check_frame(message, frame, where):
    data = bytes(message.data)
    if len(data) != frame.size:
        raise Problem(f"{where}: {frame.name} of {len(data)} bytes, the DBC says {frame.size}")
    if crc8([message.arbitration_id & 0xFF, message.arbitration_id >> 8] + list(data[:7])) != data[7]:
        raise Problem(f"{where}: {frame.name}: CRC 0x{data[7]:02X} does not seal the frame")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dbc", required=True)
    parser.add_argument("--log", required=True, help="candump log (candump -L format)")
    parser.add_argument("--telemetry", required=True, help="the run's telemetry CSV")
    parser.add_argument("--lockstep", action="store_true", help="also: the frame echo is the tick mod 256")
    parser.add_argument("--times", action="store_true", help="also: the frames' times are their ticks' (a log on the simulation's time line)")
    args = parser.parse_args()

    try:
        check(args)
    except Problem as e:
        fail(str(e))
    except Exception as e:  # noqa: BLE001 -- one line, never a traceback
        fail(f"{type(e).__name__}: {e}")


def check(args):
    db = canmatrix.formats.loadp_flat(args.dbc)
    check_layout(db, args.dbc)
    check_lines(args.log)
    with open(args.telemetry, newline="") as f:
        rows = list(csv.DictReader(f))
    frames = {"ActuatorCommand": [], "ErmStatus": []}
    for n, message in enumerate(can.CanutilsLogReader(args.log), 1):
        if message.is_error_frame or message.arbitration_id & ERROR_FLAG:
            continue
        frame = db.frame_by_id(canmatrix.ArbitrationId(message.arbitration_id))
        if frame is None:
            raise Problem(f"{args.log}: ID 0x{message.arbitration_id:X} is not in {args.dbc}")
        check_frame(message, frame, f"{args.log}:{n}")
        signals = {name: s.phys_value for name, s in frame.decode(bytes(message.data)).items()}
        raw = {name: s.raw_value for name, s in frame.decode(bytes(message.data)).items()}
        if frame.name in frames:
            frames[frame.name].append((message.timestamp, signals, raw))

    for name, seen in frames.items():
        if len(seen) != len(rows):
            raise Problem(f"{len(seen)} {name} frames in {args.log}, {len(rows)} ticks in {args.telemetry}")

    def expect(ok, k, name, signal, got, want):
        if not ok:
            raise Problem(f"tick {k}: {name}.{signal} = {got}, telemetry says {want}")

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
