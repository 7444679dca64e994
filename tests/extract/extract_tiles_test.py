#!/usr/bin/python3
"""scripts/extract-tiles on a LocalCluster: a run whose tile kills its worker fails that tile
and keeps the others, the same command resumes (the tiles written are not run again; the
resumed tile fails once more and is retried), and the merged map equals the map of one
utrench-extract run over the whole file, arc by arc (same ids, geometry within 1 mm,
attributes within 1e-6 m); and the same tiles through scripts/extract-tiles.sbatch (its
array tasks run by hand) merge to the same map.

  extract_tiles_test.py --bin-dir BUILD/extract --script scripts/extract-tiles
Exit 0 passed, 1 failed, 77 skipped (no python3-distributed, or no UT_DATA_DIR data).
"""

import argparse
import math
import os
import shutil
import sqlite3
import struct
import subprocess
import sys
import tempfile

SKIP = 77


def tile_of(lon, lat, z):
    n = 2.0 ** z
    r = math.radians(lat)
    return int((lon + 180.0) / 360.0 * n), int((1.0 - math.log(math.tan(r) + 1.0 / math.cos(r)) / math.pi) / 2.0 * n)


def linestring(blob):
    """Vertices of a GeoPackage geometry blob holding a WKB LineString."""
    assert blob[:2] == b"GP", "not a GeoPackage geometry"
    flags = blob[3]
    env = {0: 0, 1: 32, 2: 48, 3: 48, 4: 64}[(flags >> 1) & 7]
    wkb = blob[8 + env:]
    order = "<" if wkb[0] == 1 else ">"
    kind, n = struct.unpack(order + "II", wkb[1:9])
    assert kind == 2, f"WKB type {kind} is not a LineString"
    xy = struct.unpack(order + "%dd" % (2 * n), wkb[9:9 + 16 * n])
    return list(zip(xy[0::2], xy[1::2]))


def arcs_of(path):
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    con.row_factory = sqlite3.Row
    rows = {r["arc_id"]: dict(r) for r in con.execute("SELECT * FROM ut_arcs")}
    con.close()
    return rows


def compare(want_path, got_path):
    want, got = arcs_of(want_path), arcs_of(got_path)
    problems = []
    if set(want) != set(got):
        problems.append(f"ids differ: {len(set(want) - set(got))} missing, {len(set(got) - set(want))} extra")
    for arc_id in sorted(set(want) & set(got)):
        w, g = want[arc_id], got[arc_id]
        for key, wv in w.items():
            if key in ("fid", "geom"):
                continue
            gv = g[key]
            if isinstance(wv, float):
                tol = 1e-9 if key.startswith("coverage") else 1e-6
                same = abs(wv - gv) <= tol
            else:
                same = wv == gv
            if not same:
                problems.append(f"arc {arc_id}: {key} {wv!r} untiled, {gv!r} tiled")
        wl, gl = linestring(w["geom"]), linestring(g["geom"])
        if len(wl) != len(gl):
            problems.append(f"arc {arc_id}: {len(wl)} vertices untiled, {len(gl)} tiled")
            continue
        for (wx, wy), (gx, gy) in zip(wl, gl):
            d_m = math.hypot((gx - wx) * 111320.0 * math.cos(math.radians(wy)), (gy - wy) * 111320.0)
            if d_m > 1e-3:
                problems.append(f"arc {arc_id}: a vertex {d_m:.4f} m away")
                break
    return len(want), problems


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--bin-dir", required=True)
    p.add_argument("--script", required=True)
    p.add_argument("--default-data-dir", help="the build's UT_DATA_DIR, used when the environment has none")
    args = p.parse_args()
    try:
        import distributed  # noqa: F401
    except ImportError:
        print("SKIP: python3-distributed is not installed (scripts/install-deps)")
        return SKIP
    data = os.environ.get("UT_DATA_DIR") or args.default_data_dir or os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "data")
    pbf = os.path.join(data, "osm", "helsinki-center-2019.osm.pbf")
    if not os.path.exists(pbf):
        print(f"SKIP: real data absent: {pbf} (set UT_DATA_DIR)")
        return SKIP
    tmp = tempfile.mkdtemp(prefix="ut_extract_tiles_", dir=os.environ.get("TMPDIR") or "/tmp")
    try:
        return run(args, pbf, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run(args, pbf, tmp):
    failures = []

    def check(ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    extract = os.path.join(args.bin_dir, "utrench-extract")
    whole = os.path.join(tmp, "whole.gpkg")
    subprocess.run([extract, "--osm", pbf, "-q", "-o", whole], check=True)

    zoom = 15
    x, y = tile_of(24.9410, 60.1690, zoom)  # Kamppi/Kluuvi: a tile with many arcs
    victim = f"{zoom}/{x}/{y}"
    out_dir = os.path.join(tmp, "run")
    merged = os.path.join(tmp, "merged.gpkg")
    cmd = [sys.executable, args.script, "--zoom", str(zoom), "--out-dir", out_dir, "-o", merged, "--workers", "2",
           "--retries", "1", "--bin-dir", args.bin_dir, "--", "--osm", pbf, "--threads", "1"]
    base_env = dict(os.environ)

    # Run 1: the victim's task kills its worker process; with no failures allowed Dask gives
    # up on it (KilledWorker), the other tiles are written, the run exits 1 without merging.
    env = dict(base_env, UT_EXTRACT_TILES_FAIL=victim, UT_EXTRACT_TILES_FAIL_MODE="exit",
               DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="0")
    r1 = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(r1.stdout)
    check(r1.returncode == 1, f"run 1 with a killed worker exits 1 (got {r1.returncode})")
    failed_line = [ln for ln in r1.stdout.splitlines() if "tiles failed:" in ln]
    check(bool(failed_line) and victim in failed_line[0], "run 1 names the failed tile")
    check(not os.path.exists(merged), "run 1 merged nothing")
    tiles_dir = os.path.join(out_dir, "tiles")
    written = sorted(os.listdir(tiles_dir))
    victim_file = victim.replace("/", "-") + ".gpkg"
    check(victim_file not in written and len(written) >= 3, f"run 1 wrote other tiles ({len(written)}), not the victim")
    check(not any(".tmp" in n for n in written), "no temp file left in the tiles")
    mtimes = {n: os.stat(os.path.join(tiles_dir, n)).st_mtime_ns for n in written}

    # Run 2, the same command: resumes. The victim fails once more (an exception this time)
    # and is retried; the tiles of run 1 are not run again.
    once = os.path.join(tmp, "once")
    os.makedirs(once)
    env = dict(base_env, UT_EXTRACT_TILES_FAIL=victim, UT_EXTRACT_TILES_FAIL_MODE="raise",
               UT_EXTRACT_TILES_FAIL_ONCE=once)
    r2 = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(r2.stdout)
    check(r2.returncode == 0, f"run 2 resumes and finishes (exit {r2.returncode})")
    with open(os.path.join(out_dir, "tiles.txt")) as f:
        total = len(f.read().split())
    # (tasks queued on the killed worker are lost with it: they are missing too)
    check(f"{len(written)} already done, {total - len(written)} to run" in r2.stdout, "run 2 runs only the missing tiles")
    check(os.path.exists(os.path.join(once, victim_file.replace(".gpkg", ".failed"))), "the victim failed once in run 2")
    check(all(os.stat(os.path.join(tiles_dir, n)).st_mtime_ns == m for n, m in mtimes.items()),
          "run 2 left the tiles of run 1 untouched")
    if os.path.exists(merged):
        n, problems = compare(whole, merged)
        for line in problems[:10]:
            print("  " + line)
        check(not problems, f"the merged map equals the untiled one ({n} arcs)")
    else:
        check(False, "run 2 wrote the merged map")

    # The same tiles as a Slurm array job: the tasks simulated here (SLURM_ARRAY_TASK_ID,
    # no slurmctld), then the driver finds every tile done and merges.
    sbatch = os.path.join(os.path.dirname(os.path.abspath(args.script)), "extract-tiles.sbatch")
    slurm_dir = os.path.join(tmp, "slurm")
    slurm_merged = os.path.join(tmp, "slurm.gpkg")
    listing = [sys.executable, args.script, "--zoom", str(zoom), "--out-dir", slurm_dir, "--bin-dir", args.bin_dir,
               "--", "--osm", pbf, "--threads", "1"]
    r3 = subprocess.run(listing[:6] + ["--list-tiles"] + listing[6:], stdout=subprocess.PIPE,
                        stderr=subprocess.STDOUT, text=True)
    check(r3.returncode == 0, f"--list-tiles (exit {r3.returncode})")
    per = 4
    tasks = (total + per - 1) // per
    ok = True
    for task in range(tasks):
        env = dict(base_env, SLURM_ARRAY_TASK_ID=str(task), UT_TILES_PER_TASK=str(per), UT_BIN_DIR=args.bin_dir)
        r = subprocess.run(["bash", sbatch, slurm_dir], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
        ok = ok and r.returncode == 0
        if r.returncode != 0:
            print(r.stdout)
    check(ok, f"the {tasks} array tasks ran")
    r4 = subprocess.run(listing[:6] + ["-o", slurm_merged] + listing[6:], stdout=subprocess.PIPE,
                        stderr=subprocess.STDOUT, text=True)
    check(r4.returncode == 0 and f"{total} already done, 0 to run" in r4.stdout,
          "after the array job the driver runs no tile and merges")
    if os.path.exists(slurm_merged):
        n, problems = compare(whole, slurm_merged)
        check(not problems, f"the array job's merged map equals the untiled one ({n} arcs)")
    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
