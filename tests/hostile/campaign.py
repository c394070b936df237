#!/usr/bin/env python3
"""A hostile-input campaign against the command line, run by hand (not by CI: it takes minutes).

Generates new hand-made cases of the thirteen classes of docs/hostile-inputs.md (round three, and lod), runs each as
its own process under a timeout (20 s) and an address-space cap (4 GB, `ulimit -v`), and reports every case
that is a defect:
  - killed by a signal, timed out, or exited 10 (internal error);
  - a non-zero exit whose standard error is not exactly one line starting "impostor: error: ", or holds a
    raw control character;
  - an exit status other than the case's expected one (when it names one);
  - anything left beside the output (*.tmp-*, *.trial-*, *.old-*), or an output written by a failed run;
  - a bake that exited 0 leaving an atlas `impostor info` rejects;
  - a file the case said must survive (batch data loss) gone or changed.

  python3 tests/hostile/campaign.py [--impostor build/apps/impostor] [--keep DIR] [--only CLASS]

Exit status 0 when no case is a defect; the summary prints cases and defects per class.
"""
import argparse
import base64
import json
import os
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time

TETRA_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TETRA_F = [(1, 3, 2), (1, 2, 4), (1, 4, 3), (2, 3, 4)]


def obj(vs=TETRA_V, vertex_extra=None, faces=TETRA_F):
    lines = []
    for i, (x, y, z) in enumerate(vs):
        extra = vertex_extra(i) if vertex_extra else ""
        lines.append(f"v {x!r} {y!r} {z!r}{extra}")
    lines += [f"f {a} {b} {c}" for a, b, c in faces]
    return "\n".join(lines) + "\n"


def gltf_doc(positions=TETRA_V, patch=None):
    pos = struct.pack(f"<{3 * len(positions)}f", *[c for v in positions for c in v])
    idx = struct.pack("<12H", *[i - 1 for f in TETRA_F for i in f])
    buf = pos + idx
    d = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
         "buffers": [{"byteLength": len(buf), "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
         "bufferViews": [{"buffer": 0, "byteLength": len(pos)}, {"buffer": 0, "byteOffset": len(pos), "byteLength": 24}],
         "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3"},
                       {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}]}
    if patch:
        patch(d)
    return d


def glb(doc, version=2):
    text = json.dumps(doc).encode()
    text += b" " * ((4 - len(text) % 4) % 4)
    return struct.pack("<4sII", b"glTF", version, 20 + len(text)) + struct.pack("<I4s", len(text), b"JSON") + text


class Campaign:
    def __init__(self, exe, root):
        self.exe = os.path.abspath(exe)
        self.root = root
        self.cases = []  # (class, name, fn)
        self.results = {}

    def case(self, klass, name):
        def wrap(fn):
            self.cases.append((klass, name, fn))
            return fn
        return wrap

    # Runs impostor ARGS (a list) in `cwd` under the caps; (status, stdout, stderr, seconds, peak MiB).
    def run(self, args, cwd, env_extra=None, timeout=20):
        env = dict(os.environ)
        env.update(env_extra or {})

        def limits():
            resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        t0 = time.time()
        p = subprocess.Popen([self.exe] + args, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             preexec_fn=limits)
        try:
            out, err = p.communicate(timeout=timeout)
            status = p.returncode
        except subprocess.TimeoutExpired:
            p.kill()
            out, err = p.communicate()
            status = "timeout"
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
        return status, out.decode("utf-8", "replace"), err.decode("utf-8", "replace"), time.time() - t0, peak


def check(c, cwd, args, expect=None, env=None, out=None, survive=(), timeout=20, info_if_ok=True):
    """Runs one command; the list of defects found."""
    before = {p: open(p, "rb").read() for p in survive}
    status, stdout, stderr, seconds, peak = c.run(args, cwd, env, timeout)
    defects = []
    if status == "timeout":
        defects.append(f"timed out after {timeout} s")
    elif status < 0:
        defects.append(f"killed by signal {-status}")
    elif status == 10:
        defects.append("internal error: " + stderr.strip()[:200])
    elif expect is not None and status not in (expect if isinstance(expect, (list, tuple)) else [expect]):
        defects.append(f"exit {status}, expected {expect}: {stderr.strip()[:200]}")
    if isinstance(status, int) and status > 0:
        lines = stderr.split("\n")
        if not (len(lines) == 2 and lines[1] == "" and lines[0].startswith("impostor: error: ")):
            if "batch" not in args[:1]:
                defects.append(f"not one error line: {stderr[:300]!r}")
        if any(ord(ch) < 32 and ch != "\n" for ch in stderr):
            defects.append(f"a raw control character in: {stderr[:300]!r}")
    if out:
        parent = os.path.dirname(os.path.abspath(os.path.join(cwd, out))) or "."
        for name in os.listdir(parent):
            if ".tmp-" in name or ".trial-" in name or ".old-" in name:
                defects.append(f"left {name}")
        target = os.path.join(cwd, out)
        if isinstance(status, int) and status != 0 and os.path.exists(target) and "batch" not in args[:1]:
            defects.append("a failed run left its output")
        if status == 0 and info_if_ok and args[0] == "bake":
            s2, _, e2, _, _ = c.run(["info", target], cwd)
            if s2 != 0:
                defects.append(f"bake exited 0 but info rejects the atlas: {e2.strip()[:200]}")
    for p, data in before.items():
        if not os.path.exists(p) or open(p, "rb").read() != data:
            defects.append(f"{p} was lost or changed")
    if peak > 4096:
        defects.append(f"peak {peak:.0f} MiB")
    return defects


def build(c):
    w = lambda d, name, data: (open(os.path.join(d, name), "wb" if isinstance(data, bytes) else "w").write(data), os.path.join(d, name))[1]

    # ---- class 1: batch data loss ----
    for stem in ["..", ".", "...", ". .", ".. "]:
        @c.case(1, f"batch stem {stem!r}")
        def _(d, stem=stem):
            # The folder above the root is an earlier atlas (what the first campaign lost), the root beside it.
            w(d, "other.obj", obj([(2 * x, y, z) for x, y, z in TETRA_V]))
            c.run(["bake", "other.obj", "-o", "p", "--resolution", "16", "-q"], d)
            os.makedirs(os.path.join(d, "p", "root"))
            keep = [os.path.join(d, "p", "manifest.json"), w(d, "p/root/keep", "y")]
            w(d, stem + ".obj", obj())
            w(d, "jobs.jsonl", json.dumps({"input": stem + ".obj"}) + "\n")
            return check(c, d, ["batch", "jobs.jsonl", "-o", "p/root", "--resolution", "16", "-q"], [0, 13], survive=keep) + \
                check(c, d, ["batch", ".", "-o", "p/root", "--resolution", "16", "-q"], [0, 13], survive=keep)
    for out in ["x/..", "./", "x/./..", "/tmp", "", "../p"]:
        @c.case(1, f"batch output {out!r}")
        def _(d, out=out):
            os.makedirs(os.path.join(d, "p", "root"))
            keep = [w(d, "p/keep", "x"), w(d, "p/root/keep", "y")]
            w(d, "t.obj", obj())
            w(d, "jobs.jsonl", json.dumps({"input": "t.obj", "output": out}) + "\n")
            return check(c, d, ["batch", "jobs.jsonl", "-o", "p/root", "--resolution", "16", "-q"], [13], survive=keep)

    # ---- class 2: crashes ----
    for word in ["nan", "-nan", "inf", "1e999", "NaN"]:
        @c.case(2, f"OBJ colour {word}")
        def _(d, word=word):
            w(d, "c.obj", obj(vertex_extra=lambda i: f" {word} 0 0" if i == 1 else " 1 0 0"))
            return check(c, d, ["bake", "c.obj", "-o", "out", "--resolution", "16"], [4, 6], out="out")
        @c.case(2, f"OFF colour {word}")
        def _(d, word=word):
            w(d, "c.off", "COFF\n4 4 0\n0 0 0 1 0 0\n1 0 0 %s 0 0\n0 1 0 1 0 0\n0 0 1 1 0 0\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n" % word)
            return check(c, d, ["bake", "c.off", "-o", "out", "--resolution", "16"], [4, 6], out="out")
    for ptype, fmt in [("double", "d"), ("float", "f")]:
        @c.case(2, f"binary PLY {ptype} colour NaN")
        def _(d, ptype=ptype, fmt=fmt):
            hdr = ("ply\nformat binary_little_endian 1.0\nelement vertex 4\n" + "".join(f"property {ptype} {n}\n" for n in "x y z red green blue".split()) +
                   "element face 4\nproperty list uchar int vertex_indices\nend_header\n").encode()
            body = b"".join(struct.pack("<6" + fmt, x, y, z, float("nan") if i == 2 else 1.0, 0, 0) for i, (x, y, z) in enumerate(TETRA_V))
            body += b"".join(struct.pack("<B3i", 3, a - 1, b - 1, cc - 1) for a, b, cc in TETRA_F)
            w(d, "c.ply", hdr + body)
            return check(c, d, ["bake", "c.ply", "-o", "out", "--resolution", "16"], [4, 6], out="out")
    for depth, order in [(300, "child-first"), (5000, "parent-first"), (60000, "child-first")]:
        @c.case(2, f"node chain {depth} {order}")
        def _(d, depth=depth, order=order):
            def patch(doc):
                n = depth
                if order == "child-first":
                    nodes = [{"mesh": 0}] + [{"children": [i - 1]} for i in range(1, n)]
                    doc["scenes"] = [{"nodes": [n - 1]}]
                else:
                    nodes = [{"children": [i + 1]} for i in range(n - 1)] + [{"mesh": 0}]
                    doc["scenes"] = [{"nodes": [0]}]
                doc["nodes"] = nodes
            w(d, "chain.gltf", json.dumps(gltf_doc(patch=patch)))
            return check(c, d, ["bake", "chain.gltf", "-o", "out", "--resolution", "16"], [4], out="out")
    for n, where in [(2000, "extras"), (70000, "materials"), (300000, "asset")]:
        @c.case(2, f"{n} nested brackets in {where}")
        def _(d, n=n, where=where):
            text = json.dumps(gltf_doc())
            deep = "[" * n + "]" * n
            text = text[:-1] + f', "{where}_x": {deep}}}'
            w(d, "deep.gltf", text)
            w(d, "deep.glb", glb(gltf_doc())[:0] + glb({})[:0] + b"")
            return check(c, d, ["bake", "deep.gltf", "-o", "out", "--resolution", "16"], [4], out="out")
    @c.case(2, "a 100 MB manifest")
    def _(d):
        w(d, "t.obj", obj())
        c.run(["bake", "t.obj", "-o", "a", "--resolution", "16", "-q"], d)
        m = json.load(open(os.path.join(d, "a", "manifest.json")))
        m["zzz"] = [0] * (50 << 20)
        json.dump(m, open(os.path.join(d, "a", "manifest.json"), "w"))
        return check(c, d, ["info", "a"], [7, 9])

    # ---- class 3: hangs ----
    for ext in ["obj", "ply", "off", "stl", "gltf", "glb"]:
        @c.case(3, f"FIFO .{ext}")
        def _(d, ext=ext):
            os.mkfifo(os.path.join(d, "p." + ext))
            return check(c, d, ["bake", "p." + ext, "-o", "out"], [3], out="out")
        @c.case(3, f"/dev/urandom as .{ext}")
        def _(d, ext=ext):
            os.symlink("/dev/urandom", os.path.join(d, "r." + ext))
            return check(c, d, ["bake", "r." + ext, "-o", "out"], [3], out="out")
    @c.case(3, "FIFO job file, FIFO frame, FIFO verify mesh, FIFO environment")
    def _(d):
        for n in ["jobs.jsonl", "f1.obj", "m.obj", "env.exr"]:
            os.mkfifo(os.path.join(d, n))
        w(d, "f0.obj", obj())
        w(d, "list.txt", "f0.obj\nf1.obj\n")
        w(d, "t.obj", obj())
        c.run(["bake", "t.obj", "-o", "a", "--resolution", "16", "-q"], d)
        return (check(c, d, ["batch", "jobs.jsonl", "-o", "root"], [3]) + check(c, d, ["bake", "list.txt", "-o", "out"], [3], out="out") +
                check(c, d, ["verify", "m.obj", "a", "--views", "1", "--size", "16x16"], [3]) +
                check(c, d, ["preview", "a", "-o", "p.png", "--size", "16x16", "--mode", "reflective", "--env", "env.exr"], [3, 4]) +
                (["the batch left its root"] if os.path.exists(os.path.join(d, "root")) else []))
    for n in [70000, 1000000, 4000000]:
        @c.case(3, f"an OBJ face of {n} vertices")
        def _(d, n=n):
            w(d, "f.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf" + " 1 2 3" * (n // 3) + "\n")
            return check(c, d, ["bake", "f.obj", "-o", "out"], [4], out="out")

    # ---- class 4: gigabytes from a kilobyte ----
    for count in [10 ** 6, 10 ** 8, 2 ** 28, 2 ** 31]:
        @c.case(4, f"sparse-only accessor of {count}")
        def _(d, count=count):
            def patch(doc):
                doc["accessors"].append({"componentType": 5126, "count": count, "type": "VEC3",
                                         "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5123}, "values": {"bufferView": 0}}})
                doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 2
                del doc["meshes"][0]["primitives"][0]["indices"]
            w(d, "s.gltf", json.dumps(gltf_doc(patch=patch)))
            return check(c, d, ["bake", "s.gltf", "-o", "out", "--resolution", "16"], [4, 6, 7], out="out")
    for side in [16000, 60000]:
        @c.case(4, f"an unused {side}^2 image")
        def _(d, side=side):
            png = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR" + struct.pack(">II", side, side) + b"\x08\x06\0\0\0"
            open(os.path.join(d, "big.png"), "wb").write(png)
            w(d, "i.gltf", json.dumps(gltf_doc(patch=lambda doc: doc.update(images=[{"uri": "big.png"}]))))
            return check(c, d, ["bake", "i.gltf", "-o", "out", "--resolution", "16"], [0], out="out")
    for res in [8192, 16384]:
        @c.case(4, f"an atlas declaring {res}^2")
        def _(d, res=res):
            w(d, "t.obj", obj())
            c.run(["bake", "t.obj", "-o", "a", "--resolution", "16", "-q", "--axes", "1"], d)
            m = json.load(open(os.path.join(d, "a", "manifest.json")))
            m["resolution"] = res
            m["atlas"] = {"width": res, "height": res}
            m["frames"]["tile_size"] = res
            json.dump(m, open(os.path.join(d, "a", "manifest.json"), "w"))
            return check(c, d, ["preview", "a", "-o", "p.png", "--size", "16x16"], [7, 9])

    # ---- class 5: files read from outside the atlas folder ----
    for target in ["/etc/shadow", "/etc/passwd", "../outside.png", "../../../../../../etc/hostname"]:
        @c.case(5, f"a layer linked to {target}")
        def _(d, target=target):
            w(d, "t.obj", obj())
            c.run(["bake", "t.obj", "-o", "a", "--resolution", "16", "-q"], d)
            shutil.copy(os.path.join(d, "a", "depth_0.png"), os.path.join(d, "outside.png"))
            for f in ["depth_0.png", "normal_0.png"]:
                p = os.path.join(d, "a", f)
                if os.path.exists(p):
                    os.remove(p)
                    os.symlink(target, p)
                    break
            return check(c, d, ["preview", "a", "-o", "p.png", "--size", "16x16"], [9])
    @c.case(5, "a manifest linked out of its folder")
    def _(d):
        w(d, "t.obj", obj())
        c.run(["bake", "t.obj", "-o", "a", "--resolution", "16", "-q"], d)
        shutil.move(os.path.join(d, "a", "manifest.json"), os.path.join(d, "m.json"))
        os.symlink(os.path.join(d, "m.json"), os.path.join(d, "a", "manifest.json"))
        return check(c, d, ["info", "a"], [9]) + check(c, d, ["preview", "a", "-o", "p.png", "--size", "16x16"], [9])

    # ---- class 6: batch duplicates and wrap-around ----
    for pair in [("a", "a/"), ("a/b", "a//b"), ("a", "a/b"), ("a/b", "a"), ("x/y/", "x/y")]:
        @c.case(6, f"batch outputs {pair}")
        def _(d, pair=pair):
            w(d, "t.obj", obj())
            w(d, "jobs.jsonl", "".join(json.dumps({"input": "t.obj", "output": o}) + "\n" for o in pair))
            defects = check(c, d, ["batch", "jobs.jsonl", "-o", "root", "--resolution", "16", "-q", "--report", "r.jsonl"], [13])
            reps = [json.loads(l) for l in open(os.path.join(d, "r.jsonl"))]
            if sum(r["status"] == "ok" for r in reps) != 1:
                defects.append(f"{sum(r['status'] == 'ok' for r in reps)} of the two baked")
            return defects
    for key in ["resolution", "layers", "max_layers", "padding", "gutter", "frames"]:
        for v in [2 ** 32 + 32, -2 ** 32 + 4, 2 ** 63, 1e19]:
            @c.case(6, f"batch {key} = {v}")
            def _(d, key=key, v=v):
                w(d, "t.obj", obj())
                w(d, "jobs.jsonl", json.dumps({"input": "t.obj", key: v}) + "\n")
                return check(c, d, ["batch", "jobs.jsonl", "-o", "root", "-q"], [13])

    # ---- class 7: exit 0 with an atlas info rejects ----
    for args in [["--time-range", "inf,inf"], ["--time-range", "nan,1"], ["--time-range", "-inf,0"], ["--fps", "1e-320"],
                 ["--sequence-fps", "1e-320"], ["--sequence-fps", "1e300"]]:
        @c.case(7, " ".join(args))
        def _(d, args=args):
            w(d, "f0.obj", obj())
            w(d, "f1.obj", obj())
            w(d, "l.txt", "f0.obj\nf1.obj\n")
            return check(c, d, ["bake", "l.txt", "-o", "out", "--resolution", "16"] + args, [2], out="out")
    for scale in [1e-300, 1e-200, 1e-160, 1e200]:
        @c.case(7, f"a tetrahedron of edge {scale}")
        def _(d, scale=scale):
            w(d, "t.obj", obj([(x * scale, y * scale, z * scale) for x, y, z in TETRA_V]))
            return check(c, d, ["bake", "t.obj", "-o", "out", "--resolution", "16"], [0, 6], out="out")

    # ---- class 8: float-to-int overflow in frame counts ----
    for args in [["--time-range", "0,1e300", "--fps", "30"], ["--time-range", "0,1e20"], ["--fps", "1e300"], ["--fps", "1e20"]]:
        @c.case(8, " ".join(args))
        def _(d, args=args):
            w(d, "f0.obj", obj())
            w(d, "f1.obj", obj())
            w(d, "l.txt", "f0.obj\nf1.obj\n")
            return check(c, d, ["bake", "l.txt", "-o", "out", "--resolution", "16"] + args, [2], out="out")
    for end in [1e9, 1e30]:
        @c.case(8, f"a clip keyed at 0 and {end} s")
        def _(d, end=end):
            times = struct.pack("<2f", 0.0, end)
            moves = struct.pack("<6f", 0, 0, 0, 1, 0, 0)
            def patch(doc):
                b = base64.b64decode(doc["buffers"][0]["uri"].split(",")[1]) + times + moves
                doc["buffers"][0] = {"byteLength": len(b), "uri": "data:application/octet-stream;base64," + base64.b64encode(b).decode()}
                doc["bufferViews"] += [{"buffer": 0, "byteOffset": 72, "byteLength": 8}, {"buffer": 0, "byteOffset": 80, "byteLength": 24}]
                doc["accessors"] += [{"bufferView": 2, "componentType": 5126, "count": 2, "type": "SCALAR"},
                                     {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC3"}]
                doc["animations"] = [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}], "samplers": [{"input": 2, "output": 3}]}]
            w(d, "clip.gltf", json.dumps(gltf_doc(patch=patch)))
            return check(c, d, ["bake", "clip.gltf", "-o", "out", "--resolution", "16", "--animation", "0"], [2], out="out")

    # ---- class 9: corrupt input baked silently ----
    @c.case(9, "BOM before the first OBJ vertex")
    def _(d):
        w(d, "b.obj", b"\xef\xbb\xbf" + obj().encode())
        defects = check(c, d, ["bake", "b.obj", "-o", "out", "--resolution", "16", "-q"], [0], out="out")
        if not os.path.exists(os.path.join(d, "out", "manifest.json")):
            return defects + ["no atlas"]
        m = json.load(open(os.path.join(d, "out", "manifest.json")))
        if m["source"]["vertices"] != 4:
            defects.append(f"{m['source']['vertices']} vertices of 4")
        return defects
    for count in ["2.5", "3.000001", "-3", "1e10"]:
        @c.case(9, f"PLY list count {count}")
        def _(d, count=count):
            w(d, "p.ply", "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 4\nproperty list float int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                          f"3 0 2 1\n3 0 1 3\n{count} 0 3 2\n3 1 2 3\n")
            return check(c, d, ["bake", "p.ply", "-o", "out", "--resolution", "16"], [4], out="out")
    for n in [1, 2, 4, 5]:
        @c.case(9, f"an STL facet of {n} vertices")
        def _(d, n=n):
            verts = "".join(f"vertex {i} {i % 2} 0\n" for i in range(n))
            w(d, "s.stl", f"solid s\nfacet normal 0 0 1\nouter loop\n{verts}endloop\nendfacet\nendsolid s\n")
            return check(c, d, ["bake", "s.stl", "-o", "out", "--resolution", "16"], [4], out="out")
    for key, v in [("byteStride", -12), ("byteStride", 3), ("byteStride", 256), ("byteOffset", -4), ("byteLength", -1)]:
        @c.case(9, f"bufferView {key} {v}")
        def _(d, key=key, v=v):
            w(d, "g.gltf", json.dumps(gltf_doc(patch=lambda doc: doc["bufferViews"][0].update({key: v}))))
            return check(c, d, ["bake", "g.gltf", "-o", "out", "--resolution", "16"], [4], out="out")
    for key, v in [("byteOffset", -4), ("count", 0), ("count", -1), ("componentType", 5124)]:
        @c.case(9, f"accessor {key} {v}")
        def _(d, key=key, v=v):
            w(d, "g.gltf", json.dumps(gltf_doc(patch=lambda doc: doc["accessors"][0].update({key: v}))))
            return check(c, d, ["bake", "g.gltf", "-o", "out", "--resolution", "16"], [4], out="out")
    for version in [0, 1, 3]:
        @c.case(9, f"GLB version {version}")
        def _(d, version=version):
            w(d, "g.glb", glb(gltf_doc(), version))
            return check(c, d, ["bake", "g.glb", "-o", "out", "--resolution", "16"], [4], out="out")
    for layers in ["0", "1", "3", "66", "-2"]:
        @c.case(9, f"--layers {layers}")
        def _(d, layers=layers):
            w(d, "t.obj", obj())
            return check(c, d, ["bake", "t.obj", "-o", "out", "--layers", layers], [2], out="out")

    # ---- class 10: one clear line ----
    for name in ["a\nb.obj", "a\rb.obj", "\x1b[31mred.obj", "del\x7f.obj", "tab\t.obj"]:
        @c.case(10, f"a name {name!r}")
        def _(d, name=name):
            w(d, name, "not a mesh\n")
            return check(c, d, ["bake", name, "-o", "out"], [6], out="out")
    @c.case(10, "a batch folder file named to forge a line")
    def _(d):
        os.makedirs(os.path.join(d, "in"))
        w(d, "in/x\nimpostor: error: forged.obj", "junk\n")
        status, out, err, _, _ = c.run(["batch", "in", "-o", "root"], d)
        return [f"forged: {err!r}"] if any(l.startswith("impostor: error: forged") for l in err.split("\n")) else []
    @c.case(10, "a 10 MB batch key, a 5000-character path")
    def _(d):
        w(d, "t.obj", obj())
        w(d, "jobs.jsonl", json.dumps({"input": "t.obj", "k" * (10 << 20): 1}) + "\n")
        status, out, err, _, _ = c.run(["batch", "jobs.jsonl", "-o", "root"], d)
        defects = [f"{len(err)} bytes of error"] if len(err) > 4000 else []
        status, out, err, _, _ = c.run(["bake", "x/" * 2500 + "m.obj", "-o", "out"], d)
        return defects + ([f"{len(err)} bytes of error"] if len(err) > 2000 else [])
    @c.case(10, "a clip name with an escape sequence")
    def _(d):
        doc = gltf_doc()
        doc["animations"] = [{"name": "\x1b[2J\x07", "channels": [], "samplers": []}]
        w(d, "c.gltf", json.dumps(doc))
        return check(c, d, ["bake", "c.gltf", "-o", "out", "--animation", "nope"], [2], out="out")
    for cut in [0.3, 0.7]:
        @c.case(10, f"preview --env of a PNG cut at {cut}")
        def _(d, cut=cut):
            w(d, "t.obj", obj())
            c.run(["bake", "t.obj", "-o", "a", "--resolution", "16", "-q"], d)
            b = open(os.path.join(d, "a", "depth_0.png"), "rb").read()
            w(d, "e.png", b[: int(len(b) * cut)])
            return check(c, d, ["preview", "a", "-o", "p.png", "--size", "16x16", "--mode", "reflective", "--env", "e.png"], [4])

    # ---- class 11: misleading errors ----
    for word in ["0x1p0", "0X1.8p1", "1e", "--1", "1.2.3", "½"]:
        @c.case(11, f"OBJ coordinate {word!r}")
        def _(d, word=word):
            w(d, "h.obj", f"v {word} 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
            status, out, err, _, _ = c.run(["bake", "h.obj", "-o", "out"], d)
            return [] if status == 4 and "not a decimal number" in err else [f"exit {status}: {err.strip()[:200]}"]
    for scale, off in [(1e300, 0.0), (1.0, 1e15), (1.0, 1e14)]:
        @c.case(11, f"a tetrahedron of edge {scale} at {off}")
        def _(d, scale=scale, off=off):
            w(d, "t.obj", obj([(x * scale + off, y * scale, z * scale) for x, y, z in TETRA_V]))
            status, out, err, _, _ = c.run(["bake", "t.obj", "-o", "out", "--resolution", "16"], d)
            return [f"misleading: {err.strip()[:200]}"] if "zero-size" in err else []

    # ---- class 12: debris ----
    for jobs in ["missing.jsonl", "fifo.jsonl", "dir/missing.jsonl"]:
        @c.case(12, f"batch {jobs}")
        def _(d, jobs=jobs):
            if jobs.startswith("fifo"):
                os.mkfifo(os.path.join(d, jobs))
            defects = check(c, d, ["batch", jobs, "-o", "root/sub"], [3])
            return defects + (["left the root"] if os.path.exists(os.path.join(d, "root")) else [])

    # ---- class 13: impostor lod and the GL's choice (added 2026-12-22) ----
    small = ["--screen-sizes", "16", "--views", "1", "--impostor-resolution", "16", "-q"]
    for opt, v in [("--screen-sizes", "0"), ("--screen-sizes", "16,99999"), ("--screen-sizes", ""),
                   ("--screen-sizes", "16,,32"), ("--ratios", "1"), ("--ratios", "nan"), ("--ratios", "-0.5"),
                   ("--impostor-resolution", "8"), ("--views", "-1"), ("--target", "iou=2"), ("--cost", "gpu")]:
        @c.case(13, f"lod {opt} {v!r}")
        def _(d, opt=opt, v=v):
            w(d, "t.obj", obj())
            args = ["lod", "t.obj", "-o", "out"] + small
            i = args.index(opt) if opt in args else -1
            if i >= 0:
                args[i + 1] = v
            else:
                args += [opt, v]
            defects = check(c, d, args, [2], out="out")
            status, out, err, _, _ = c.run(args, d)
            return defects + ([f"names the mesh for a bad option: {err.strip()[:200]}"] if "t.obj" in err else [])
    for mesh, expect in [("/dev/urandom as .obj", [4, 6]), ("an empty .obj", [6]), ("a missing .obj", [3])]:
        @c.case(13, f"lod of {mesh}")
        def _(d, mesh=mesh, expect=expect):
            if "urandom" in mesh:
                w(d, "m.obj", os.urandom(4000))
            elif "empty" in mesh:
                w(d, "m.obj", "")
            return check(c, d, ["lod", "m.obj", "-o", "out"] + small, expect, out="out")
    for out in [".", "..", "file", "notempty"]:
        @c.case(13, f"lod -o {out!r} over what it did not write")
        def _(d, out=out):
            w(d, "t.obj", obj())
            os.makedirs(os.path.join(d, "notempty"))
            keep = [w(d, "file", "x"), w(d, "notempty/keep", "y")]
            return check(c, d, ["lod", "t.obj", "-o", out] + small, [8], survive=keep)
    @c.case(13, "lod -o an earlier chain, interrupted by a bad option")
    def _(d):
        w(d, "t.obj", obj())
        c.run(["lod", "t.obj", "-o", "out"] + small, d)
        keep = [os.path.join(d, "out", "lod.json")]
        return check(c, d, ["lod", "t.obj", "-o", "out", "--ratios", "2"] + small, [2], survive=keep)
    for way, env, expect in [("--gl vulkan", None, 2), ("IMPOSTOR_GL=vulkan", {"IMPOSTOR_GL": "vulkan"}, 11),
                             ("IMPOSTOR_GL=", {"IMPOSTOR_GL": ""}, 0), ("--gl EGL", None, 2)]:
        @c.case(13, f"preview and lod with {way}")
        def _(d, way=way, env=env, expect=expect):
            w(d, "t.obj", obj())
            c.run(["bake", "t.obj", "-o", "a", "--resolution", "16", "-q"], d)
            extra = way.split() if way.startswith("--") else []
            out = "p.png" if expect else None
            return check(c, d, ["preview", "a", "-o", "p.png", "--size", "16x16", "-q"] + extra, [expect], env=env, out=out) + \
                check(c, d, ["lod", "t.obj", "-o", "l"] + small + extra, [expect], env=env, out="l" if expect else None)

    # ---- class 14: the shader data's KTX2 files (added 2026-12-22, manifest version 3) ----
    def spoil_ktx2(d, name, how):
        """Bakes a two-axis atlas into d/a and spoils its file `name` `how`; the atlas folder."""
        w(d, "t.obj", obj())
        c.run(["bake", "t.obj", "-o", "a", "--resolution", "16", "--axes", "2", "-q"], d)
        f = os.path.join(d, "a", name)
        data = open(f, "rb").read()
        if how == "truncated":
            open(f, "wb").write(data[: len(data) // 2])
        elif how == "empty":
            open(f, "wb").write(b"")
        elif how == "zero header":
            open(f, "wb").write(b"\0" * 80 + data[80:])
        elif how == "huge width":
            open(f, "wb").write(data[:20] + (1 << 30).to_bytes(4, "little") + data[24:])
        elif how == "levels lie":
            open(f, "wb").write(data[:96] + (1 << 40).to_bytes(8, "little") + data[104:])
        elif how == "zstd garbage":
            open(f, "wb").write(data[:-8] + os.urandom(8))
        elif how == "another file":
            os.replace(os.path.join(d, "a", "shader_union_grid.ktx2"), f)
        elif how == "/dev/zero":
            os.remove(f)
            os.symlink("/dev/zero", f)
        elif how == "fifo":
            os.remove(f)
            os.mkfifo(f)
        elif how == "outside":
            os.remove(f)
            os.symlink("/etc/hostname", f)
        elif how == "missing":
            os.remove(f)
        return "a"
    for name in ["shader_pyramid.ktx2", "shader_smooth_mask.ktx2", "shader_bounds.ktx2", "shader_normal_mips.ktx2"]:
        for how in ["truncated", "empty", "zero header", "huge width", "levels lie", "zstd garbage", "another file",
                    "/dev/zero", "fifo", "outside", "missing"]:
            if name != "shader_pyramid.ktx2" and how not in ("truncated", "another file", "huge width"):
                continue
            @c.case(14, f"preview with {name} {how}")
            def _(d, name=name, how=how):
                atlas = spoil_ktx2(d, name, how)
                defects = check(c, d, ["preview", atlas, "-o", "p.png", "--size", "16x16", "-q"], [9], out="p.png")
                status, out, err, _, _ = c.run(["preview", atlas, "-o", "p.png", "--size", "16x16", "-q"], d)
                return defects + ([f"does not name the file: {err.strip()[:200]}"] if name not in err else [])
    for edit in ["file ../x", "reach bilinear", "union width 3", "bounds NaN", "block a string"]:
        @c.case(14, f"preview with shader_data {edit}")
        def _(d, edit=edit):
            import json
            atlas = spoil_ktx2(d, "shader_pyramid.ktx2", "none")
            mf = os.path.join(d, atlas, "manifest.json")
            m = json.load(open(mf))
            if edit == "file ../x":
                m["shader_data"]["pyramid"]["file"] = "../x"
            elif edit == "reach bilinear":
                m["shader_data"]["pyramid"]["reach"] = "bilinear"
            elif edit == "union width 3":
                m["shader_data"]["union_grid"]["width"] = 3
            elif edit == "block a string":
                m["shader_data"] = "everything"
            else:
                import struct, subprocess as sp
                f = os.path.join(d, atlas, "shader_bounds.ktx2")
                # an uncompressed bounds file whose first value is NaN, written by the campaign itself
                data = open(f, "rb").read()
                n = int.from_bytes(data[88:96], "little")
                raw = sp.run(["zstd", "-dc"], input=data[int.from_bytes(data[80:88], "little"):][:n], capture_output=True).stdout
                raw = struct.pack("<f", float("nan")) + raw[4:]
                head = bytearray(data[:int.from_bytes(data[80:88], "little")])
                head[44:48] = (0).to_bytes(4, "little")
                while len(head) % 16:
                    head += b"\0"
                head[80:88] = len(head).to_bytes(8, "little")
                head[88:96] = len(raw).to_bytes(8, "little")
                open(f, "wb").write(bytes(head) + raw)
            json.dump(m, open(mf, "w"))
            return check(c, d, ["preview", atlas, "-o", "p.png", "--size", "16x16", "-q"], [9], out="p.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--impostor", default=os.path.join(os.path.dirname(__file__), "..", "..", "build", "apps", "impostor"))
    ap.add_argument("--keep", help="keep the cases' folders under this folder")
    ap.add_argument("--only", type=int, help="run one class")
    a = ap.parse_args()
    root = a.keep or tempfile.mkdtemp(prefix="impostor-campaign-")
    c = Campaign(a.impostor, root)
    build(c)
    per_class, failures = {}, []
    t0 = time.time()
    for k, (klass, name, fn) in enumerate(c.cases):
        if a.only and klass != a.only:
            continue
        d = os.path.join(root, f"{k:03d}")
        os.makedirs(d)
        try:
            defects = fn(d)
        except Exception as e:  # a broken case is reported, not hidden
            defects = [f"the case itself failed: {e!r}"]
        n, bad = per_class.get(klass, (0, 0))
        per_class[klass] = (n + 1, bad + (1 if defects else 0))
        if defects:
            failures.append((klass, name, defects))
    for klass, name, defects in failures:
        print(f"class {klass}: {name}: " + "; ".join(defects))
    total = sum(n for n, _ in per_class.values())
    print(f"{total} cases in {time.time() - t0:.0f} s, {len(failures)} defects")
    for klass in sorted(per_class):
        n, bad = per_class[klass]
        print(f"  class {klass:2d}: {n:3d} cases, {bad} defects")
    if not a.keep:
        shutil.rmtree(root, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
