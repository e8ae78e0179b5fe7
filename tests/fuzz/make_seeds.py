#!/usr/bin/env python3
"""Writes the committed seed corpora of the libFuzzer targets (tests/fuzz/corpus_NAME/) from the
project's real formats: CAN frames as the encoders write them (checked against the hand-computed
frame of tests/unit/test_codec.cpp), lines of runtime/ecu/erm-ecu.conf, a trimmed
runtime/models/vae.thresholds.json, sim/scenarios/scenario_1.json, safetensors, PNG, dataset
files, shared-memory camera headers. Each seed is small and named for what it reaches; the
record layouts are the ones the targets' header comments describe.

    usage: make_seeds.py REPO_ROOT [TARGET...]     (default: every target but model_blob)

corpus_model_blob/ is not written here (its seeds predate this script). Re-running the script
rewrites the seeds it owns and leaves any other file in the directories alone.
"""

import json
import math
import struct
import sys
import zlib
from pathlib import Path

REPO = Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
FUZZ = REPO / "tests" / "fuzz"


def write(target, name, data):
    d = FUZZ / f"corpus_{target}"
    d.mkdir(exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    (d / name).write_bytes(data)


# ---- can_codec --------------------------------------------------------------------------------

IDS = [0x110, 0x111, 0x120, 0x130, 0x140]  # policy, trigger, actuator, vehicle, erm status


def crc8_j1850(data, previous=0):
    reg = previous ^ 0xFF
    for b in data:
        reg ^= b
        for _ in range(8):
            reg = ((reg << 1) ^ 0x1D) & 0xFF if reg & 0x80 else (reg << 1) & 0xFF
    return reg ^ 0xFF


assert crc8_j1850(b"123456789") == 0x4B


def seal(can_id, body, counter):
    """Bytes 0..5, counter, CRC over the data ID (low, high) and bytes 0..6."""
    data = bytes(body[:6]) + bytes([counter & 0x0F])
    return data + bytes([crc8_j1850(data, crc8_j1850(bytes([can_id & 0xFF, can_id >> 8])))])


def fraction(a):
    a = 0.0 if not math.isfinite(a) else min(max(a, 0.0), 1.0)
    return int(math.floor(a * 65535 + 0.5))


def policy(a1, a2, counter):
    return seal(0x110, struct.pack("<HH", fraction(a1), fraction(a2)) + b"\0\0", counter)


def trigger(on, counter):
    return seal(0x111, bytes([1 if on else 0, 0, 0, 0, 0, 0]), counter)


def actuator(a1, a2, state, step, echo, counter):
    return seal(0x120, struct.pack("<HHBB", fraction(a1), fraction(a2), min(state, 2) | min(step, 30) << 2, echo), counter)


def vehicle(speed, yaw, steer, counter):
    return seal(0x130, struct.pack("<Hhh", round(speed / 0.01), round(yaw / 0.0001), round(steer / 0.0001)), counter)


def erm_status(state, step, error, margin, armed, faults, misses, counter):
    e = 0xFFFF if error is None else round(error / 0.25)
    m = -32768 if margin is None else round(margin / 0.25)
    b4 = min(state, 2) | min(step, 30) << 2 | (0x80 if armed else 0)
    return seal(0x140, struct.pack("<HhBB", e, m, b4, (faults & 15) | (misses & 15) << 4), counter)


# The frame tests/unit/test_codec.cpp writes out by hand.
assert policy(0.25, 0.75, 5) == bytes([0x00, 0x40, 0xFF, 0xBF, 0x00, 0x00, 0x05, 0xD9])


def frame_record(data, index=None, can_id=None, length=8, extended=False, fd=False, brs=False, reseal=False, reset=False,
                 tail=None):
    flags = (1 if extended else 0) | (2 if fd else 0) | (4 if brs else 0) | (8 if reseal else 0) | (64 if reset else 0)
    rec = b""
    if can_id is not None:
        flags |= 16
        rec = struct.pack("<I", can_id)
    else:
        rec = bytes([index])
    if tail is not None:
        flags |= 32
        payload = (bytes(data) + bytes(tail))[:64].ljust(64, b"\0")
    else:
        payload = bytes(data)
    return bytes([flags]) + rec + bytes([length]) + payload


def can_codec():
    t = "can_codec"
    decode = bytes([2 << 4])  # decode, max_delta 2
    real = {
        "policy": (0, policy(0.25, 0.75, 5)),
        "trigger": (1, trigger(True, 12)),
        "actuator": (2, actuator(1.0, 0.0, 1, 30, 0xC3, 15)),
        "actuator_safe": (2, actuator(0.0, 0.5, 2, 0, 0, 0)),
        "vehicle": (3, vehicle(8.33, -0.05, 0.12, 3)),
        "erm_status": (4, erm_status(0, 0, 12.5, -3.25, True, 0, 2, 7)),
        "erm_status_none": (4, erm_status(2, 0, None, None, False, 0x0F, 15, 9)),
    }
    for name, (index, data) in real.items():
        write(t, f"decode_{name}", decode + frame_record(data, index))
    # A stream of policy commands: ok, ok, some lost, repeated, wrong sequence, after a reset.
    stream = b"".join(frame_record(policy(0.5, 0.5, c), 0) for c in (0, 1, 3, 3, 9))
    stream += frame_record(policy(0.5, 0.5, 4), 0, reset=True)
    write(t, "decode_counter_stream", decode + stream)
    pol = policy(0.5, 0.5, 1)
    bad_crc = pol[:7] + bytes([pol[7] ^ 0x01])
    write(t, "decode_crc_mismatch", decode + frame_record(bad_crc, 0))
    write(t, "decode_counter_high_nibble", decode + frame_record(pol[:6] + b"\x21\x00", 0, reseal=True))
    write(t, "decode_reserved_policy", decode + frame_record(pol[:4] + b"\x01\x00\x01\x00", 0, reseal=True))
    write(t, "decode_reserved_trigger", decode + frame_record(b"\x03\0\0\0\0\0\x01\0", 1, reseal=True))
    write(t, "decode_reserved_actuator", decode + frame_record(b"\0\0\0\x80\x80\0\x01\0", 2, reseal=True))
    write(t, "decode_state_out_of_range", decode + frame_record(b"\0\0\0\x80\x03\0\x01\0", 4, reseal=True))
    write(t, "decode_step_out_of_range", decode + frame_record(b"\0\0\0\x80\x7C\0\x01\0", 2, reseal=True))
    write(t, "decode_wrong_length", decode + frame_record(pol, 0, length=7))
    write(t, "decode_fd_64", decode + frame_record(pol, 0, length=64, fd=True, brs=True, tail=b"\xAA" * 56))
    write(t, "decode_extended", decode + frame_record(pol, 0, extended=True))
    write(t, "decode_other_id", decode + frame_record(pol, can_id=0x7FF))
    write(t, "decode_replayed_on_other_id", decode + frame_record(pol, 2))  # policy bytes on 0x120
    # Encode records: message, counter, fields (doubles as raw bits).
    d = lambda x: struct.pack("<d", x)
    nan, inf = float("nan"), float("inf")
    enc = bytes([1])
    write(t, "encode_policy_edges", enc + bytes([0, 5]) + d(0.25) + d(0.75) + bytes([0, 17]) + d(nan) + d(-inf)
          + bytes([0, 3]) + d(0.5 / 65535) + d(1 - 0.5 / 65535))
    write(t, "encode_trigger", enc + bytes([1, 28, 1]))
    write(t, "encode_actuator_clamped", enc + bytes([2, 15]) + d(1.7) + d(-0.3) + bytes([200, 99, 0xC3]))
    write(t, "encode_vehicle_edges", enc + bytes([3, 1]) + d(8.33) + d(-0.05) + d(0.12) + bytes([3, 2]) + d(1e9) + d(-4.0)
          + d(nan) + bytes([3, 2]) + d(0.005) + d(3.27675) + d(-3.27685))
    write(t, "encode_erm_status_edges", enc + bytes([4, 7, 1, 30]) + d(12.5) + d(-3.25) + bytes([1, 0xFF, 0xFF])
          + bytes([4, 8, 9, 31]) + d(inf) + d(nan) + bytes([0, 0, 0]) + bytes([4, 9, 0, 0]) + d(1e6) + d(-1e6) + bytes([0, 3, 16]))


# ---- ecu_config -------------------------------------------------------------------------------


def ecu_config():
    t = "ecu_config"
    conf = (REPO / "runtime" / "ecu" / "erm-ecu.conf").read_text()
    lines = [l for l in conf.splitlines() if l.strip() and not l.lstrip().startswith("#")]
    write(t, "erm-ecu.conf", conf)
    write(t, "erm-ecu.conf_with_ule", conf + "detector.ule = 40           # e_t\n")
    # The detector block and the response block alone, then with a --set list after the NUL.
    detector = "\n".join(l for l in lines if l.startswith(("detector.", "corridor.", "camera."))) + "\n"
    response = "\n".join(l for l in lines if l.startswith(("response.", "failsafe.", "loop.", "rt."))) + "\n"
    write(t, "detector_block", detector)
    write(t, "response_block", response)
    write(t, "paper_rule_set", "detector.ule = 35\n\0detector.signal=whole_frame,detector.rule=extrapolate,detector.window=15,"
          "detector.horizon=7,detector.confirm=3")
    write(t, "set_responders", "detector.ule = 1.48\n\0response.responder=hold:0.5:0.25 , response.seed=7,response.steps=12")
    write(t, "set_only", "\0 detector.ule=40, model.path=runtime/models/vae.safetensors,rt.cpu=-1,,")
    write(t, "bom_crlf", "\ufeffdetector.ule = 40\r\nmodel.path = m.ermq\r\n")
    write(t, "err_given_twice", "detector.ule = 40\ndetector.ule = 41\n")
    write(t, "err_not_assignment", "detector.ule 40\n")
    write(t, "err_unknown_parameter", "detector.ulee = 40\n")
    write(t, "err_out_of_range", "detector.window = 80\nloop.period_ms = 0.5\n")
    write(t, "err_not_a_number", "detector.ule = 4O\n")
    write(t, "err_choice", "response.first_action = sideways\n")
    write(t, "err_flag", "rt.lock_memory = yes\n")
    write(t, "err_responder", "response.responder = hold:2:0\n")
    write(t, "err_validate_confirm", "detector.ule = 40\ndetector.horizon = 2\ndetector.confirm = 5\n")
    write(t, "err_validate_median", "detector.ule = 40\ndetector.median = 4\n")
    write(t, "err_set_twice", "\0detector.ule=40,detector.ule=41")


# ---- json, thresholds -------------------------------------------------------------------------


def thresholds_doc():
    return json.loads((REPO / "runtime" / "models" / "vae.thresholds.json").read_text())


def trimmed_thresholds(locations="AB"):
    doc = thresholds_doc()
    doc["locations"] = {k: v for k, v in doc["locations"].items() if k in locations}
    doc.pop("source", None)
    doc["product_detector"].pop("calibration", None)
    return doc


def safetensors_header():
    raw = (REPO / "runtime" / "models" / "vae.safetensors").open("rb").read(8 + 65536)
    n = struct.unpack("<Q", raw[:8])[0]
    return raw[8:8 + n].decode().rstrip(" ")


def json_seeds():
    t = "json"
    write(t, "thresholds.json", json.dumps(trimmed_thresholds("A"), indent=2) + "\n")
    write(t, "scenario_1.json", (REPO / "sim" / "scenarios" / "scenario_1.json").read_text())
    card = json.loads((REPO / "runtime" / "models" / "vae.card.json").read_text())
    write(t, "card_dataset.json", json.dumps({"format": card["format"], "dataset": card["dataset"]}, indent=2))
    header = json.loads(safetensors_header())
    small = dict(list(header.items())[:3])
    write(t, "safetensors_header.json", json.dumps(small, separators=(",", ":")))
    write(t, "numbers.json", '[0, -0, 1.5e-3, -2E+400, 9007199254740993, -9223372036854775808, 1e-400, 123456789012345678901234]')
    write(t, "strings.json", '["\\u00e9\\ud83d\\ude00", "caf\u00e9 \U0001f600", "\\b\\f\\n\\r\\t\\/\\\\\\"", ""]')
    write(t, "bom_nested.json", "\ufeff" + "[" * 40 + "{}" + "]" * 40)
    write(t, "err_too_deep.json", "[" * 300)
    write(t, "err_duplicate_key.json", '{"a": 1, "a": 2}')
    write(t, "err_trailing_comma.json", '{"a": [1, 2,], }')
    write(t, "err_lone_surrogate.json", '"\\udc00 \\ud800x"')
    write(t, "err_bad_utf8.json", b'"\xc0\xaf \xed\xa0\x80 \xf4\x90\x80\x80"')
    write(t, "err_truncated_escape.json", '"abc\\u12')
    write(t, "err_leading_zero.json", "[01]")


def thresholds():
    t = "thresholds"
    keys = {"ule": 0, "ule_detector": 1, "ule_product": 2, "n": 3}
    def seed(name, key, location, doc):
        text = doc if isinstance(doc, str) else json.dumps(doc, indent=2) + "\n"
        write(t, name, bytes([keys[key] | (ord(location) - ord("A")) << 2]) + text.encode())
    seed("vae_thresholds_product_A", "ule_product", "A", trimmed_thresholds("ABCDE"))
    seed("vae_thresholds_ule_B", "ule", "B", trimmed_thresholds("AB"))
    seed("vae_thresholds_detector_E", "ule_detector", "E", trimmed_thresholds("CE"))
    seed("missing_location", "ule", "C", trimmed_thresholds("A"))
    doc = trimmed_thresholds("A")
    doc["product_detector"]["persistence_count"] = 2
    seed("product_block_differs", "ule_product", "A", doc)
    doc = trimmed_thresholds("A")
    doc["locations"]["A"]["ule"] = 0
    seed("ule_zero", "ule", "A", doc)
    doc = trimmed_thresholds("A")
    doc["locations"]["a"] = doc["locations"].pop("A")
    seed("lower_case_location", "ule", "A", doc)
    doc = trimmed_thresholds("A")
    doc["format"] = "erm-thresholds/2"
    seed("wrong_format", "ule", "A", doc)
    seed("not_json", "ule", "A", "format = erm-thresholds/1\n")


# ---- safetensors ------------------------------------------------------------------------------

DTYPES = ["BOOL", "U8", "I8", "F8_E5M2", "F8_E4M3", "F8_E8M0", "I16", "U16", "F16", "BF16", "I32", "U32", "F32", "F64",
          "I64", "U64"]
DTYPE_SIZE = dict(zip(DTYPES, [1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 4, 4, 4, 8, 8, 8]))


def safetensors_file(tensors, metadata=None):
    """The Python library's layout: descending dtype rank, then name; metadata first; padded to 8."""
    order = sorted(tensors, key=lambda t: (-DTYPES.index(t[1]), t[0]))
    header, data = {}, b""
    if metadata:
        header["__metadata__"] = metadata
    for name, dtype, shape, payload in order:
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [len(data), len(data) + len(payload)]}
        data += payload
    text = json.dumps(header, separators=(",", ":"), ensure_ascii=False).encode()
    text += b" " * (-len(text) % 8)
    return struct.pack("<Q", len(text)) + text + data


def f32(*values):
    return struct.pack(f"<{len(values)}f", *values)


def safetensors():
    t = "safetensors"
    raw = lambda b: b"\0" + b  # mode 0: the file as it is
    write(t, "vae_like_f32", raw(safetensors_file([
        ("encoder.conv1.bias", "F32", [4], f32(0.5, -1.25, 3.0e-8, 65504.0)),
        ("encoder.conv1.weight", "F32", [2, 1, 1, 2], f32(1, 2, 3, 4)),
        ("decoder.fc.bias", "F32", [1], f32(float("nan")))], {"format": "pt", "erm": "vae"})))
    write(t, "mixed_dtypes", raw(safetensors_file([
        ("a", "F64", [2], struct.pack("<2d", 1.0, -2.0)), ("b", "I64", [1], struct.pack("<q", -5)),
        ("c", "BF16", [3], b"\x80\x3f" * 3), ("d", "U8", [2, 2], b"\1\2\3\4"), ("e", "BOOL", [1], b"\1"),
        ("f", "F8_E4M3", [1], b"\x38")])))
    write(t, "scalar_and_empty", raw(safetensors_file([("scalar", "F32", [], f32(7.0)), ("empty", "F32", [0, 3], b""),
                                                       ("empty2", "I16", [4, 0], b"")])))
    write(t, "metadata_only", raw(safetensors_file([], {"k\n": "v\u00e9"})))
    # The real VAE header over a buffer cut short.
    header = safetensors_header().encode()
    write(t, "vae_header_truncated", raw(struct.pack("<Q", len(header)) + header + b"\0" * 16))
    # Built mode (1, padded: 3): header JSON, NUL, buffer.
    write(t, "built_two_tensors", b"\3" + b'{"x":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},'
          b'"y":{"dtype":"U16","shape":[2],"data_offsets":[4,8]}}' + b"\0" + f32(1.0) + b"\1\0\2\0")
    write(t, "err_hole", b"\1" + b'{"x":{"dtype":"U8","shape":[1],"data_offsets":[1,2]}}\0\0\0')
    write(t, "err_overlap", b"\1" + b'{"x":{"dtype":"U8","shape":[2],"data_offsets":[0,2]},'
          b'"y":{"dtype":"U8","shape":[1],"data_offsets":[1,2]}}\0\0\0')
    write(t, "err_size", b"\1" + b'{"x":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}}\0' + b"\0" * 8)
    write(t, "err_overflow", b"\1" + b'{"x":{"dtype":"F64","shape":[4294967296,4294967296],"data_offsets":[0,0]}}\0')
    write(t, "err_unknown_dtype", b"\1" + b'{"x":{"dtype":"F12","shape":[],"data_offsets":[0,0]}}\0')
    write(t, "err_header_length", raw(struct.pack("<Q", 1 << 40) + b"{}"))
    write(t, "err_short", raw(b"\2\0\0"))


# ---- scenario ---------------------------------------------------------------------------------


def scenario():
    t = "scenario"
    for i in range(1, 10):
        write(t, f"scenario_{i}.json", bytes([i]) + (REPO / "sim" / "scenarios" / f"scenario_{i}.json").read_bytes())
    base = json.loads((REPO / "sim" / "scenarios" / "scenario_1.json").read_text())

    def edit(name, change):
        doc = json.loads(json.dumps(base))
        change(doc)
        write(t, name, b"\7" + json.dumps(doc, indent=1).encode())

    def cylinder(d):
        d["obstacle"]["parts"] = [{"cylinder": {"radius_m": 0.3, "height_m": 1.2, "offset_m": [0, 0, 0]}, "colour_rgb": [200, 40, 30]}]
        d["ego"].pop("target_speed_kmh")
    edit("cylinder_default_speed", cylinder)
    edit("err_lateral_outside_lane", lambda d: d["obstacle"].update(lateral_offset_m=1.7))
    edit("err_start_not_beyond_trigger", lambda d: d.update(manual_trigger_distance_m=55))
    edit("err_episode_too_short", lambda d: d.update(episode_s=10))
    edit("err_slowest_speed", lambda d: d["randomisation"].update(speed_kmh=[-19.5, 0]))
    edit("err_azimuth_span", lambda d: d["randomisation"].update(sun_azimuth_deg=[-300, 300]))
    edit("err_lo_above_hi", lambda d: d["randomisation"].update(haze=[0.5, 0.1]))
    edit("err_both_shapes", lambda d: d["obstacle"]["parts"][0].update(cylinder={"radius_m": 1, "height_m": 1, "offset_m": [0, 0, 0]}))
    edit("err_too_many_parts", lambda d: d["obstacle"].update(parts=d["obstacle"]["parts"] * 4))
    edit("err_type_label", lambda d: d["obstacle"].update(type="Car 2"))
    edit("err_unknown_field", lambda d: d.update(weather="rain"))
    edit("err_format", lambda d: d.update(format="erm-scenario/2"))
    edit("err_colour", lambda d: d["obstacle"]["parts"][0].update(colour_rgb=[256, 0, 0.5]))


# ---- number_file ------------------------------------------------------------------------------


def number_file():
    t = "number_file"
    whole, e_t, x, bounded = 0, 1, 2, 4
    seed = lambda name, mode, text: write(t, name, bytes([mode]) + text.encode())
    seed("errors_txt", whole, "# e_t per frame (erm-model detect)\n25.6339\n33.932\n1.4805423728436535\n\n12288\n")
    seed("errors_bounded", whole | bounded, "0\n+7.5\n1e3\n12288\n")
    seed("csv_e_t", e_t | bounded, "# erm-sim error-profile\nframe,distance_m,e_t\n0,60.0,25.5\n1,59.2, 26.25 \n2,58.4,27\n")
    seed("csv_x_crlf_bom", x, "\ufeffx,y\r\n1.5,2\r\n-3,4\r\n")
    seed("csv_trailing_comma", e_t, "e_t,\n5,\n,\n")
    seed("no_newline_at_end", whole, "42")
    seed("err_not_a_number", whole, "1\n2\nthree\n")
    seed("err_out_of_range", whole | bounded, "1\n-0.5\n")
    seed("err_above_range", whole | bounded, "12288.5\n")
    seed("err_no_column", e_t, "a,b\n1,2\n")
    seed("err_no_value_in_column", x, "a,x\n1,2\n3\n")
    seed("err_no_values", whole, "# nothing\n\n  \n")
    seed("err_inf_nan", whole, "inf\nnan\n1e999\n")


# ---- socketcan --------------------------------------------------------------------------------

CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_ERR_FLAG = 0x80000000, 0x40000000, 0x20000000
CAN_ERR_CRTL, CAN_ERR_BUSOFF, CAN_ERR_RESTARTED = 0x04, 0x40, 0x100
CANFD_BRS, CANFD_FDF = 0x01, 0x04
CLOCKS = struct.pack("<QQQ", 1_734_870_000_123_456_789, 1_734_870_000_200_000_000, 5_000_000_000)  # 77 ms old


def can_frame(can_id, data, length=None):
    return struct.pack("<IBBBB", can_id, len(data) if length is None else length, 0, 0, 0) + bytes(data).ljust(8, b"\0")[:8]


def canfd_frame(can_id, data, flags=CANFD_FDF, length=None):
    return struct.pack("<IBBBB", can_id, len(data) if length is None else length, flags, 0, 0) + bytes(data).ljust(64, b"\0")[:64]


def socketcan():
    t = "socketcan"
    classic, fd, to_kernel = b"\0", b"\2", b"\1"
    write(t, "classic_policy", classic + can_frame(0x110, policy(0.25, 0.75, 5)) + CLOCKS)
    write(t, "classic_vehicle", classic + can_frame(0x130, vehicle(8.33, -0.05, 0.12, 3)))
    write(t, "classic_extended", classic + can_frame(CAN_EFF_FLAG | 0x18DAF110, b"\x02\x10\x03"))
    write(t, "classic_empty", classic + can_frame(0x7FF, b""))
    write(t, "classic_remote", classic + can_frame(CAN_RTR_FLAG | 0x120, b"", length=8))
    write(t, "classic_len_9", classic + can_frame(0x140, erm_status(0, 0, 12.5, -3.25, True, 0, 2, 7), length=9))
    write(t, "error_bus_off", classic + can_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, b"\0" * 8))
    write(t, "error_passive", classic + can_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, b"\0\x30" + b"\0" * 6))
    write(t, "error_warning_overflow", classic + can_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, b"\0\x0D" + b"\0" * 6))
    write(t, "error_active", classic + can_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, b"\0\x40" + b"\0" * 6))
    write(t, "error_restarted", classic + can_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, b"\0" * 8))
    write(t, "fd_64_brs", fd + canfd_frame(0x130, bytes(range(64)), CANFD_FDF | CANFD_BRS) + CLOCKS)
    write(t, "fd_12", fd + canfd_frame(CAN_EFF_FLAG | 0x1ABCDE, bytes(range(12))))
    write(t, "fd_len_13", fd + canfd_frame(0x110, bytes(13)))
    write(t, "fd_len_65", fd + canfd_frame(0x110, bytes(64), length=65))
    # hal -> kernel records: id, flags, length, 64 data bytes.
    hal = lambda can_id, flags, data: to_kernel + struct.pack("<IBB", can_id, flags, len(data)) + bytes(data).ljust(64, b"\0")
    write(t, "hal_classic", hal(0x120, 0, actuator(1.0, 0.0, 1, 30, 0xC3, 15)) + CLOCKS)
    write(t, "hal_extended", hal(0x1FFFFFFF, 1, b"\xAA" * 3))
    write(t, "hal_fd_brs", hal(0x7FF, 6, bytes(range(48))))
    write(t, "hal_invalid_id", hal(0x800, 0, b""))


# ---- shm_camera -------------------------------------------------------------------------------

SHM_MAGIC, SHM_HEADER, SHM_SLOT, PIXELS = 0x45524D43, 64, 12352, 64 * 64 * 3


def shm_header(magic=SHM_MAGIC, version=1, slot_count=4, slot_bytes=SHM_SLOT, geometry=(64, 64, 3), pid=0, newest=0):
    return struct.pack("<IIIIIIIIQ", magic, version, slot_count, slot_bytes, *geometry, pid, newest).ljust(SHM_HEADER, b"\0")


def shm_slot(sequence, publication, timestamp_ns, pixels, seqlock=2, crc=None):
    pixels = bytes(pixels).ljust(PIXELS, b"\0")
    if crc is None:  # shm_frame_crc: the pixels, then sequence, timestamp, publication (LE)
        crc = zlib.crc32(struct.pack("<IqQ", sequence, timestamp_ns, publication), zlib.crc32(pixels))
    head = struct.pack("<IIIIQq", seqlock, crc, sequence, 0, publication, timestamp_ns)
    return (head + pixels).ljust(SHM_SLOT, b"\0")


def shm_camera():
    t = "shm_camera"
    exact, reseal, take_over = 2, 4, 8
    gradient = bytes((i * 7 + 1) & 0xFF for i in range(200))
    write = lambda target, name, data: globals()["write"](target, name, data.rstrip(b"\0"))  # the target reads zeros past the end
    write(t, "setup_empty", bytes([exact]) + shm_header())
    write(t, "one_frame", bytes([exact]) + shm_header(newest=1) + shm_slot(5, 1, 1_000_000_000, gradient))
    # Slot 1 holds publication 6 (slot (6 - 1) % 4 = 1): the frame lands after a slot of zeros.
    write(t, "frame_in_slot_1", bytes([exact]) + shm_header(newest=6) + b"\0" * SHM_SLOT
          + shm_slot(9, 6, 2_000_000_000, gradient[:64]))
    write(t, "frame_mid_write", bytes([exact]) + shm_header(newest=1) + shm_slot(5, 1, 0, gradient[:256], seqlock=3))
    write(t, "frame_bad_crc", bytes([exact]) + shm_header(newest=1) + shm_slot(5, 1, 0, gradient[:256], crc=0x12345678))
    write(t, "frame_resealed_16_slots", bytes([exact | reseal]) + shm_header(slot_count=16, newest=2)
          + b"\0" * SHM_SLOT + struct.pack("<IIIIQq", 2, 0, 1, 0, 2, 50_000_000) + gradient[:32])
    write(t, "take_over_dead_writer", bytes([exact | take_over]) + shm_header(pid=0x7FFFFFF0, newest=3))
    write(t, "take_over_launcher", bytes([exact | take_over | reseal]) + shm_header(newest=1) + shm_slot(1, 1, 7, b"\1"))
    write(t, "not_yet_magic_zero", bytes([exact]) + shm_header(magic=0))
    write(t, "bad_magic", bytes([exact]) + shm_header(magic=0x43524D45))
    write(t, "bad_version", bytes([exact]) + shm_header(version=2))
    write(t, "bad_geometry", bytes([exact]) + shm_header(geometry=(32, 32, 3)))
    write(t, "bad_slot_bytes", bytes([exact]) + shm_header(slot_bytes=SHM_SLOT - 64))
    write(t, "bad_slot_count_1", bytes([0]) + struct.pack("<I", SHM_HEADER + SHM_SLOT) + shm_header(slot_count=1))
    write(t, "bad_slot_count_17", bytes([0]) + struct.pack("<I", SHM_HEADER + 17 * SHM_SLOT) + shm_header(slot_count=17))
    write(t, "bad_size_short", bytes([0]) + struct.pack("<I", SHM_HEADER + 4 * SHM_SLOT - 1) + shm_header())
    write(t, "header_only", bytes([1]) + struct.pack("<I", SHM_HEADER) + shm_header())


# ---- png --------------------------------------------------------------------------------------

ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]
CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}


def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def pack_row(samples, depth):
    if depth >= 8:
        return b"".join(v.to_bytes(depth // 8, "big") for v in samples)
    out, acc, bits = bytearray(), 0, 0
    for v in samples:
        acc, bits = acc << depth | v, bits + depth
        if bits == 8:
            out.append(acc)
            acc, bits = 0, 0
    if bits:
        out.append(acc << (8 - bits))
    return bytes(out)


def png(width, height, colour, depth, pixel, interlace=False, extra=b"", idat_transform=None, ihdr_size=None):
    """pixel(x, y) -> the samples of one pixel (a tuple of CHANNELS[colour] values)."""
    raw = b""
    passes = ADAM7 if interlace else [(0, 0, 1, 1)]
    for x0, y0, dx, dy in passes:
        xs, ys = range(x0, width, dx), range(y0, height, dy)
        if not xs or not ys:
            continue
        for y in ys:
            raw += b"\0" + pack_row([v for x in xs for v in pixel(x, y)], depth)
    idat = zlib.compress(raw, 9)
    if idat_transform:
        idat = idat_transform(idat)
    ihdr = struct.pack(">IIBBBBB", *(ihdr_size or (width, height)), depth, colour, 0, 0, 1 if interlace else 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


def png_seeds():
    t = "png"
    check = b"\1"
    none = b"\0"
    rgb = lambda x, y: ((x * 32) & 255, (y * 32) & 255, 128)
    write(t, "rgb8_8x8", none + png(8, 8, 2, 8, rgb))
    write(t, "rgb8_64x4_checked", check + png(64, 4, 2, 8, lambda x, y: (x * 4, y * 60, 255 - x * 4)))
    write(t, "rgb16_3x2", none + png(3, 2, 2, 16, lambda x, y: (x * 20000, y * 60000, 65535)))
    write(t, "gray1_9x3", none + png(9, 3, 0, 1, lambda x, y: ((x + y) & 1,)))
    write(t, "gray8_5x5", none + png(5, 5, 0, 8, lambda x, y: (x * 50,)))
    write(t, "gray16_2x2", none + png(2, 2, 0, 16, lambda x, y: (x * 65535,)))
    plte = chunk(b"PLTE", bytes([255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255]))
    write(t, "palette2_6x2", none + png(6, 2, 3, 2, lambda x, y: ((x + y) % 4,), extra=plte))
    write(t, "palette_trns_4x4", none + png(4, 4, 3, 8, lambda x, y: ((x * y) % 4,), extra=plte + chunk(b"tRNS", b"\0\x80")))
    write(t, "gray_alpha_4x3", none + png(4, 3, 4, 8, lambda x, y: (200, x * 80)))
    write(t, "rgba8_4x4_gamma", none + png(4, 4, 6, 8, lambda x, y: (255, 128, 0, y * 80),
                                         extra=chunk(b"gAMA", struct.pack(">I", 45455))))
    write(t, "rgb8_adam7_9x9", none + png(9, 9, 2, 8, rgb, interlace=True))
    write(t, "gray4_adam7_3x5", none + png(3, 5, 0, 4, lambda x, y: (x + y,), interlace=True))
    good = png(8, 8, 2, 8, rgb)
    write(t, "err_truncated_idat", none + good[:60])
    write(t, "err_bad_crc", none + good[:29] + bytes([good[29] ^ 1]) + good[30:])
    write(t, "err_zero_size", none + png(1, 1, 2, 8, rgb, ihdr_size=(0, 0)))
    write(t, "err_over_limit", none + png(1, 1, 2, 8, rgb, ihdr_size=(8192, 4096)))
    write(t, "err_over_check", check + png(1, 1, 2, 8, rgb, ihdr_size=(600, 1)))
    write(t, "err_short_idat", none + png(2, 2, 2, 8, rgb, ihdr_size=(64, 64)))
    write(t, "err_surplus_idat", none + png(2, 2, 2, 8, rgb, idat_transform=lambda d: zlib.compress(zlib.decompress(d) + b"\0" * 4000, 9)))
    write(t, "err_not_png", none + b"GIF89a\1\0\1\0")


# ---- dataset ----------------------------------------------------------------------------------

DATASET_RECORD = PIXELS + 16


def dataset_file(seed, frames):
    records = b"".join(bytes(pixels).ljust(PIXELS, b"\0")[:PIXELS] + struct.pack("<4f", *pose) for pixels, pose in frames)
    head = b"ERMDSET1" + struct.pack("<IIIIQQI", 1, 64, 64, 3, len(frames), seed, zlib.crc32(records))
    return head + struct.pack("<I", zlib.crc32(head)) + records


def dataset():
    t = "dataset"
    sky = bytes([90, 140, 220]) * 16 + bytes([60, 60, 60]) * 16
    write(t, "empty_seed_12", b"\0" + dataset_file(12, []))
    write(t, "one_frame", b"\0" + dataset_file(1, [(sky, (12.5, -3.25, 1.5707964, 5.56))]))
    write(t, "two_frames", b"\0" + dataset_file(2, [(sky, (0.0, 0.0, 0.0, 0.0)), (sky[::-1], (1.0, 0.1, -0.02, 5.5))]))
    # Repaired by the target (all four repairs): the first bytes of a frame and its pose only.
    write(t, "repaired_short", b"\x0f" + dataset_file(3, [])[:48] + sky)
    # The checks, each on a short file the target pads and repairs but for the one field.
    magic, pad, records_crc, header_crc = 1, 2, 4, 8

    def header(magic_text=b"ERMDSET1", version=1, geometry=(64, 64, 3), frames=1, crc=None, seal=True):
        head = magic_text + struct.pack("<IIIIQQI", version, *geometry, frames, 5, 0 if crc is None else crc)
        return head + struct.pack("<I", zlib.crc32(head) if seal else 0)

    write(t, "err_magic", bytes([pad | records_crc | header_crc]) + header(magic_text=b"ERMDSET2") + sky)
    write(t, "err_header_crc", bytes([magic | pad | records_crc]) + header(seal=False) + sky)
    write(t, "err_version", bytes([pad | records_crc | header_crc]) + header(version=2) + sky)
    write(t, "err_geometry", bytes([pad | records_crc | header_crc]) + header(geometry=(32, 64, 3)) + sky)
    write(t, "err_size", b"\0" + header(frames=1) + sky)
    write(t, "err_frame_count_huge", b"\0" + header(frames=1 << 60))
    write(t, "err_records_crc", bytes([magic | pad | header_crc]) + header(crc=0x1234) + sky)
    write(t, "err_short_header", b"\0" + header()[:20])


GENERATORS = {"png": png_seeds, "dataset": dataset, "shm_camera": shm_camera, "socketcan": socketcan, "number_file": number_file, "scenario": scenario, "can_codec": can_codec, "ecu_config": ecu_config, "json": json_seeds, "thresholds": thresholds,
              "safetensors": safetensors}

if __name__ == "__main__":
    wanted = sys.argv[2:] or list(GENERATORS)
    for name in wanted:
        GENERATORS[name]()
        print(f"make_seeds: corpus_{name}: {len(list((FUZZ / f'corpus_{name}').iterdir()))} files")
