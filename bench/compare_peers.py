#!/usr/bin/python3
"""For compare_peers.sh: `record` turns one run into a JSON line, `table` prints the table."""
import json
import re
import sys
from collections import defaultdict


def record(impl, label, mode, scale, seed, trees, load1, timefile, jsonfile):
    t = open(timefile).read()
    out = open(jsonfile).read().strip().splitlines()
    j = json.loads(out[-1]) if out else {}
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1))
    cpu = sum(float(re.search(k + r" \(seconds\): (\S+)", t).group(1))
              for k in ("User time", "System time"))
    el = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", t).group(1)
    proc = 0.0
    for part in el.split(":"):
        proc = proc * 60 + float(part)
    if impl == "touchaffect":
        acc = j["accuracy"]
        wall = j["timing"]["cv_s"]
        n = j["samples"]
    else:
        acc = float(j["accuracy"])
        wall = float(j["wall_s"])
        n = int(j.get("n", 0))
    print(json.dumps(dict(impl=impl, label=label, mode=mode, scale=float(scale), seed=int(seed),
                          trees=int(trees), n=n, accuracy=acc, wall_s=wall, proc_s=proc,
                          cpu_s=cpu, rss_mb=rss / 1024, load=float(load1))))


def table(path, data):
    rows = [json.loads(line) for line in open(path) if line.strip()]
    groups = defaultdict(list)
    for r in rows:
        groups[(r["label"], r["mode"], r["scale"], r["trees"], r["impl"])].append(r)
    print(f"data: {data}; wall_s = fit + predict over all folds (file read excluded), mean over seeds;"
          " ratio = ranger wall / this wall")
    hdr = (f"{'impl':12} {'label':8} {'mode':8} {'scale':>5} {'n':>7} {'trees':>5} {'seeds':>5} "
           f"{'acc':>6} {'wall_s':>8} {'ratio':>7} {'cpu_s':>8} {'rss_MB':>7} {'load':>5}")
    print(hdr)
    print("-" * len(hdr))
    keys = sorted({k[:4] for k in groups}, key=lambda k: (k[2], k[1] != "cv", k[0], k[3]))
    order = {"touchaffect": 0, "ranger": 1, "sklearn": 2}
    for key in keys:
        ranger = groups.get(key + ("ranger",))
        rw = sum(r["wall_s"] for r in ranger) / len(ranger) if ranger else None
        for impl in sorted({k[4] for k in groups if k[:4] == key}, key=lambda i: order.get(i, 9)):
            g = groups[key + (impl,)]
            m = lambda f: sum(r[f] for r in g) / len(g)
            ratio = f"{rw / m('wall_s'):7.1f}" if rw else f"{'-':>7}"
            print(f"{impl:12} {key[0]:8} {key[1]:8} {key[2]:5g} {g[0]['n']:7d} {key[3]:5d} "
                  f"{len(g):5d} {m('accuracy'):6.3f} {m('wall_s'):8.2f} {ratio} {m('cpu_s'):8.2f} "
                  f"{max(r['rss_mb'] for r in g):7.0f} {m('load'):5.1f}")
    # Scaling of our cost with n (same trees): exponent of wall ~ n^a between successive scales.
    ours = sorted((r for r in rows if r["impl"] == "touchaffect" and r["mode"] == "cv"
                   and r["trees"] != max(x["trees"] for x in rows)), key=lambda r: r["n"])
    if len(ours) >= 2:
        print("\nscaling (touchaffect, pooled emotion CV):")
        for a, b in zip(ours, ours[1:]):
            if b["n"] > a["n"]:
                import math
                e = math.log(b["wall_s"] / a["wall_s"]) / math.log(b["n"] / a["n"])
                nlogn = (b["n"] * math.log(b["n"])) / (a["n"] * math.log(a["n"]))
                print(f"  n {a['n']} -> {b['n']}: wall x{b['wall_s'] / a['wall_s']:.1f} "
                      f"(n log n predicts x{nlogn:.1f}; exponent {e:.2f})")


if __name__ == "__main__":
    if sys.argv[1] == "record":
        record(*sys.argv[2:])
    else:
        table(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else "")
