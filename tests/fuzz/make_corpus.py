#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/;
docs/testing.md, "Fuzzing"). Run from anywhere: /usr/bin/python3
tests/fuzz/make_corpus.py. The scenario corpus is the shipped scenarios
(tools/sim/scenarios/*.yaml) plus a generated world of each family, written
by `spot generate --family F --world 0 --out ...` when a spot binary is
given as the first argument; the others are built here (the planner's frame
format is documented in fuzz_planner_step.cc)."""
import pathlib
import shutil
import struct
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
CORPUS = HERE / "corpus"


def out(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def npy(shape, values, dtype="<f4", version=1):
    header = "{'descr': '%s', 'fortran_order': False, 'shape': (%s), }" % (
        dtype, ", ".join(str(s) for s in shape) + ("," if len(shape) == 1 else ""))
    pre = 10 if version == 1 else 12
    header += " " * ((64 - (pre + len(header) + 1) % 64) % 64) + "\n"
    magic = b"\x93NUMPY" + bytes([version, 0])
    size = struct.pack("<H", len(header)) if version == 1 else struct.pack("<I", len(header))
    fmt = "<%d%s" % (len(values), "f" if dtype.endswith("4") else "d")
    return magic + size + header.encode() + struct.pack(fmt, *values)


def scenarios(spot):
    for f in sorted((ROOT / "tools/sim/scenarios").glob("*.yaml")):
        d = CORPUS / "scenario"
        d.mkdir(parents=True, exist_ok=True)
        shutil.copy(f, d / f.name)
    if spot:
        for fam in ("street", "corridors", "corner", "forest"):
            subprocess.run([spot, "generate", "--family", fam, "--world", "0", "--out",
                            str(CORPUS / "scenario" / ("generated_%s_0.yaml" % fam))], check=True)


def npys():
    out("npy", "f4_3x4.npy", npy((3, 4), [0.1 * k for k in range(12)]))
    out("npy", "f8_2x2.npy", npy((2, 2), [1.0, 0.5, 0.25, 0.0], "<f8"))
    out("npy", "v2_1x5.npy", npy((1, 5), [1, 1, 0, 0, 1], "<f4", version=2))


TRAJ = """knot_span: 0.5
control_points:
  - [0, 0, 1]
  - [0.5, 0, 1]
  - [1, 0.2, 1]
  - [1.5, 0.5, 1]
  - [2, 1, 1]
"""
OBS = """obstacles:
  - position: [1.0, 1.0]
    velocity: [0.5, -0.2]
    covariance: [0.01, 0.0, 0.01]
    age: 0.5
    radius: 0.3
  - position: [-1, 0.5]
"""


def kernel_inputs():
    out("kernel_inputs", "trajectory_only.txt", TRAJ)
    out("kernel_inputs", "trajectory_and_obstacles.txt", TRAJ + "%%\n" + OBS)


# Planner frames (fuzz_planner_step.cc's format).
def num(v):
    """The int16/100 encoding (tag 0), or a special tag."""
    if v != v:
        return bytes([250])
    if v == float("inf"):
        return bytes([251])
    return bytes([0]) + struct.pack("<h", int(round(v * 100)))


def nums(*vs):
    return b"".join(num(v) for v in vs)


def code(metres):
    """A pixel/bin code: 0 → no return, else 5 + metres / 0.05."""
    if metres is None:
        return 0
    return min(255, 6 + int(round(metres / 0.05)) - 1)


def wall_image(distance):
    # A valid 32×18 image (kind bit 6): a wall `distance` m ahead in the
    # lower rows, nothing above.
    px = bytearray()
    for v in range(18):
        for u in range(32):
            px.append(code(distance) if v >= 6 else 0)
    return bytes(px)


def step(t_dt, pos, vel, yaw, goal, frames):
    b = num(t_dt) + nums(*pos) + nums(*vel) + nums(0, 0, 0) + num(yaw) + nums(*goal)
    b += bytes([len(frames)])
    for f in frames:
        b += f
    return b


def frame_depth(dt, cam, distance, detections=(), mask=False):
    kind = 64 | (32 if mask else 0)
    b = num(dt) + nums(*cam) + bytes([kind]) + wall_image(distance)
    if mask:
        b += bytes([1 if k % 7 == 0 else 0 for k in range(32 * 18)])
    b += bytes([len(detections)])
    for d in detections:
        b += nums(*d)
    return b


def frame_returns(dt, cam, ranges, detections=()):
    b = num(dt) + nums(*cam) + bytes([1]) + bytes(code(r) for r in ranges)
    b += bytes([len(detections)])
    for d in detections:
        b += nums(*d)
    return b


def planner():
    goal = (8, 0, 1)
    seq = bytes([0]) + nums(0, 0, 1)
    for k in range(4):
        x = 0.3 * k
        seq += step(0.1, (x, 0, 1), (1, 0, 0), 0, goal,
                    [frame_depth(0, (x, 0, 1, 0), 3.0 - x, [(x + 2, 1, 0.0025, 0, 0.0025, 0.3)])])
    out("planner_step", "depth_wall.bin", seq)
    seq = bytes([1 | 4]) + nums(0, 0, 1)
    for k in range(3):
        ranges = [2.0 + 0.02 * b if b % 10 else None for b in range(87)]
        seq += step(0.1, (0.2 * k, 0, 1), (1, 0, 0), 0.1 * k, goal,
                    [frame_returns(0, (0.2 * k, 0, 1, 0.1 * k), ranges)])
    out("planner_step", "returns.bin", seq)
    seq = bytes([2 | 8]) + nums(0, 0, 1)
    seq += step(0.1, (0, 0, 1), (0, 0, 0), 0, goal,
                [frame_depth(0, (0, 0, 1, 0), 2.0, [(1.5, 0, 0.0025, 0, 0.0025, 0.3)], mask=True),
                 frame_depth(0.03, (0, 0, 1, 0), 2.0, [(1.4, 0, 0.0025, 0, 0.0025, 0.3)])])
    seq += step(0.1, (0.1, 0, 1), (1, 0, 0), 0, goal, [])
    out("planner_step", "two_frames_mask.bin", seq)


def cli():
    for name, args in {
        "eval": ["eval", "--scenario", "corner", "--methods", "spot,ego", "--trials", "1",
                 "--jobs", "2", "--out", "out/x"],
        "run": ["run", "--scenario", "corner", "--method", "spot", "--seed", "1", "--trace",
                "t.csv"],
        "kernels": ["kernels", "urgency", "--grid", "g.npy", "--origin", "0", "0",
                    "--resolution", "0.1", "--trajectory", "t.yaml"],
        "generate": ["generate", "--family", "corner", "--world", "17", "--out", "c.yaml"],
        "merge": ["merge", "a/results.json", "b/results.json", "--out", "m"],
        "help": ["eval", "--help"],
        "version": ["--version"],
        "profile": ["profile"],
        "info": ["info"],
        "family": ["eval", "--family", "all", "--worlds", "5", "--shard", "0/4"],
    }.items():
        out("cli", name + ".args", "\0".join(args))


if __name__ == "__main__":
    scenarios(sys.argv[1] if len(sys.argv) > 1 else None)
    npys()
    kernel_inputs()
    planner()
    cli()
