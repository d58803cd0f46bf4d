#!/usr/bin/env python3
"""Issues 13 and 34's hostile inputs through the uavrhc program (and uavrhc-ompl beside it):
exit status, wall seconds, message.

Usage: bench/hostile_inputs.py [path/to/uavrhc]   (default build/app/uavrhc)
Prints a Markdown table; each answer is expected within 5 s (the tests assert the exit status
and the message; timings live here).
"""
import base64
import json
import os
import struct
import subprocess
import sys
import tempfile
import time

UAVRHC = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "build/app/uavrhc")
work = tempfile.mkdtemp(prefix="uavrhc_hostile_")


def write(name, data):
    path = os.path.join(work, name)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    return path


def scene(patch=None, name=None):
    s = {"map": {"min": [0, 0, 0], "max": [100, 100, 50]},
         "buildings": [{"name": "wall", "box": {"min": [49, 0, 0], "max": [51, 100, 100]}}],
         "start": {"position": [10, 50, 10]}, "goal": {"position": [90, 50, 10]},
         "planner": {"time_limit_s": 5}}
    for k, v in (patch or {}).items():
        if isinstance(v, dict) and isinstance(s.get(k), dict):
            s[k].update(v)
        else:
            s[k] = v
    scene.n = getattr(scene, "n", 0) + 1
    return write(name or f"scene{scene.n}.json", json.dumps(s))


CUBE = "".join(f"v {40 + 20 * (i & 1)} {40 + 20 * ((i >> 1) & 1)} {30 * ((i >> 2) & 1)}\n"
               for i in range(8)) + \
    "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n"
HEADER = "k,t,x,y,z,vx,vy,vz,ax,ay,az\n"
through = write("through.csv", HEADER + "".join(
    f"{k},{k},{10 + 10 * k},50,10,10,0,0,0,0,0\n" for k in range(8)))

BUF = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<3I", 0, 1, 2)


def gltf(mutate, name):
    d = {"asset": {"version": "2.0"},
         "buffers": [{"uri": name + ".bin", "byteLength": 48}],
         "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36,
                                                           "byteLength": 12}],
         "accessors": [{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 3},
                       {"bufferView": 1, "componentType": 5125, "type": "SCALAR", "count": 3}],
         "meshes": [{"name": "m", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
         "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    buf = mutate(d)
    write(name + ".bin", buf if isinstance(buf, bytes) else BUF)
    write(name + ".gltf", json.dumps(d))
    return scene({"buildings": [{"mesh": name + ".gltf", **d.pop("_entry", {})}]})


def long_name(d):
    d["meshes"][0]["name"] = "a" * 30000
    d["_entry"] = {"exclude": ".*b"}


def count62(d):
    d["accessors"][1]["count"] = 2 ** 62


def index4e9(d):
    return BUF[:40] + struct.pack("<I", 4000000000) + BUF[44:]


def negative_offset(d):
    d["bufferViews"][1]["byteOffset"] = -36


def sparse(d):
    d["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    d["accessors"][0]["sparse"] = {"count": 2, "indices": {"bufferView": 1, "byteOffset": 10 ** 6,
                                                           "componentType": 5125},
                                   "values": {"bufferView": 0}}


def dag(d):
    d["nodes"] = [{"mesh": 0, **({"children": [(i // 2) * 2 + 2, (i // 2) * 2 + 3]}
                                 if i + 3 < 62 else {})} for i in range(62)]
    d["scenes"] = [{"nodes": [0, 1]}]


def chain300(d):
    d["nodes"] = [{"mesh": 0, **({"children": [i + 1]} if i + 1 < 300 else {})}
                  for i in range(300)]


fifo = os.path.join(work, "fifo.json")
os.mkfifo(fifo)
nan_obj = write("nan.obj", CUBE + "v nan nan nan\nf 1 2 9\n")
nan16 = write("nan16.obj", CUBE + "v nan nan nan\n" * 16 +
              "".join(f"f {9 + i} {10 + i} {11 + i}\n" for i in range(14)))
noise = write("noise.obj", bytes((i * 1103515245 + 12345) >> 16 & 255 for i in range(4096)))
write("cube.obj", CUBE)
fast = write("fast.csv", HEADER + "0,0,0,50,10,1e18,0,0,0,0,0\n1,1,1e18,50,10,1e18,0,0,0,0,0\n")
bom = write("bom.csv", "\ufeff" + HEADER + "0,0,10,50,10,0,0,0,0,0,0\n")
deep = write("deep.json", "[" * 100000 + "]" * 100000)
big = write("big.json", open(scene()).read().replace("100, 100, 50", "100, 100, 1e400"))
out = os.path.join(work, "out")

cases = [
    ("OBJ cube with a NaN vertex, verify", ["verify", scene({"buildings": [{"mesh": "nan.obj"}]}),
                                            through]),
    ("OBJ with 16 NaN vertices, verify", ["verify", scene({"buildings": [{"mesh": "nan16.obj"}]}),
                                          through]),
    ("1e18 m/s through a wall, verify", ["verify", scene(), fast]),
    ("scene nested 100,000 deep", ["boxes", deep]),
    ("glTF name of 30,000 chars, exclude .*b", ["boxes", gltf(long_name, "long")]),
    ("glTF accessor count 2^62", ["boxes", gltf(count62, "count")]),
    ("glTF uint32 index 4e9", ["boxes", gltf(index4e9, "index")]),
    ("glTF byteOffset -36", ["boxes", gltf(negative_offset, "negative")]),
    ("glTF bogus sparse + extensionsRequired", ["boxes", gltf(sparse, "sparse")]),
    ("glTF node DAG of 2^30 paths", ["boxes", gltf(dag, "dag")]),
    ("glTF node chain 300 deep (valid)", ["boxes", gltf(chain300, "chain")]),
    ("v_max 1e-3, fixed", ["run", scene({"vehicle": {"v_max": 1e-3}}), "--strategy", "fixed",
                           "--horizon", "5", "--no-render", "--out", out]),
    ("start velocity above v_max", ["run", scene({"start": {"velocity": [12, 0, 0]}}),
                                    "--no-render", "--out", out]),
    ("v_max 1e-320", ["run", scene({"vehicle": {"v_max": 1e-320}}), "--no-render", "--out", out]),
    ("a_max 1e-320", ["run", scene({"vehicle": {"a_max": 1e-320}}), "--no-render", "--out", out]),
    ("dt 1e-320", ["run", scene({"planner": {"dt": 1e-320}}), "--no-render", "--out", out]),
    ("goal 9e5 m away", ["run", scene({"map": {"min": [-1e6, -1e6, 0], "max": [1e6, 1e6, 50]},
                                       "goal": {"position": [9e5, 50, 10]}}),
                         "--no-render", "--out", out]),
    ("FIFO as scene", ["boxes", fifo]),
    ("1e400 in a scene", ["boxes", big]),
    ("weights 1e308", ["run", scene({"planner": {"weights": {"a": 1e308}}}), "--no-render",
                       "--out", out]),
    ("planner.threads 1000", ["run", scene({"planner": {"threads": 1000}}), "--no-render",
                              "--out", out]),
    ("null in vehicle.radius", ["boxes", scene({"vehicle": {"radius": None}})]),
    ("random bytes as .obj", ["boxes", scene({"buildings": [{"mesh": "noise.obj"}]})]),
    ("scale 1e308", ["boxes", scene({"buildings": [{"mesh": "cube.obj", "scale": 1e308}]})]),
    ("--time-limit nan", ["run", scene(), "--time-limit", "nan", "--out", out]),
    ("--size 4294968896x1200", ["render", scene(), "--size", "4294968896x1200", "--out",
                                out + ".png"]),
    ("--size 1600x1200junk", ["render", scene(), "--size", "1600x1200junk", "--out",
                              out + ".png"]),
    ("CSV with a UTF-8 BOM (valid)", ["verify", scene(), bom]),
]

# Issue 34 (the second round; the world module's cases are its own).
OMPL = os.path.join(os.path.dirname(UAVRHC), "uavrhc-ompl")
block = scene({"buildings": [{"name": "block", "box": {"min": [45, 45, 0], "max": [55, 55, 30]}}]})
taken = os.path.join(work, "taken")
os.makedirs(os.path.join(taken, "viewer.html"))
locked = os.path.join(work, "locked")
os.makedirs(locked)
os.symlink(os.path.join(work, "lock_target"), os.path.join(locked, ".uavrhc.lock"))
latin = os.path.join(work.encode(), b"caf\xe9.json")
with open(latin, "wb") as f:
    f.write(open(block, "rb").read())
spec = write("dup.json", json.dumps({"scenes": [block], "overrides": {"planner": {"max_steps": [40, 40.0]}}}))
fixed8 = ["--strategy", "fixed", "--horizon", "8", "--no-render"]
cases += [
    ("--horizon 2147483647", ["run", block, "--strategy", "fixed", "--horizon", "2147483647",
                              "--out", out]),
    ("--horizon 10000", ["run", block, "--strategy", "fixed", "--horizon", "10000", "--out", out]),
    ("--horizons 5,5,5", ["compare", block, "--horizons", "5,5,5", "--out", out]),
    ("--horizons with 1,000 entries", ["compare", block, "--horizons",
                                       ",".join(str(i % 200 + 1) for i in range(1000)),
                                       "--out", out]),
    ("--title not UTF-8, view", ["view", block, "--title", b"bad\xff", "--out", out + ".html"]),
    ("scene file name not UTF-8, boxes --json", ["boxes", latin, "--json"]),
    ("viewer.html is a folder, run", ["run", block] + fixed8 + ["--out", taken]),
    ("dangling .uavrhc.lock link, run", ["run", block] + fixed8 + ["--out", locked]),
    ("override axis [40, 40.0], sweep plan", ["sweep", "plan", spec, "--out", out + "_sweep"]),
]
if os.path.exists(OMPL):
    cases += [(f"uavrhc-ompl {a}", [OMPL, block, *a.split(), "--out", out + "_ompl"])
              for a in ("--time nan", "--seed -1", "--seed 18446744073709551616")]

print("| case | exit | wall s | message |")
print("|---|---|---|---|")
slowest = 0.0
for name, args in cases:
    t0 = time.monotonic()
    try:
        argv = args if args[0] == OMPL else [UAVRHC] + args
        r = subprocess.run(argv, capture_output=True, timeout=60)
        code = r.returncode
        text = (r.stderr.strip() or r.stdout.strip()).decode(errors="backslashreplace")
    except subprocess.TimeoutExpired:
        code, text = "timeout", "no answer within 60 s"
    wall = time.monotonic() - t0
    slowest = max(slowest, wall)
    text = text.splitlines()[0] if text else ""
    text = text.replace(work + "/", "").replace("|", "\\|")
    if len(text) > 110:
        text = text[:107] + "..."
    print(f"| {name} | {code} | {wall:.2f} | {text} |")
print(f"\nslowest answer: {slowest:.2f} s ({len(cases)} cases)")
