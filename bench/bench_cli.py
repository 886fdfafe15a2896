#!/usr/bin/env python3
"""Whole-process speed of railvib as a user runs it (issue 18): wall time from the shell,
median of repeats, and peak memory, against the targets.

  python3 bench/bench_cli.py [--railvib build/railvib] [--repeat 5] [--cold] [--layered]
                             [--receivers] [--no-warm] [--assess] [--assess-samples N]

Warm runs share one cache directory, filled by a first untimed run of each command; --cold
also times first runs in a fresh cache directory (homogeneous site), --layered the first
run on the layered test site (mevergnies_layered, the default receivers and 10/40/100 m, fresh
cache each repeat: issue 12's and 18's layered speed item), and --receivers the 200-receiver memory case (long when
cold: every receiver is built); --no-warm skips the warm commands. --assess times `railvib assess`
(issue 19): 1000 samples of the vehicle keys, unevenness level and seed (one site, warm cache),
and the issue's target study on the homogeneous site varying E, rho, pad stiffness, m_w and the
level (presets/uncertainty/soil_track_vehicle.toml: every sample a new site) with
--assess-samples samples (default 1000), its time scaled to 1000 samples when fewer are run
(after one untimed sample, which puts the similar soils' reference Green's table on disk). CPU time (user + system, all threads) is reported beside
the wall time: on a shared machine it varies less. Nothing here is a
test: the targets are reported, not asserted (timed tests would fail on a busy machine).
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def run(cmd, env):
    """(wall seconds, peak RSS in MB, CPU seconds) of one whole process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode(errors="replace")
    proc.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"bench_cli: {' '.join(cmd)} failed:\n{err}")
    return wall, usage.ru_maxrss / 1024.0, usage.ru_utime + usage.ru_stime


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--railvib", default="build/railvib", help="the railvib binary (default build/railvib)")
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per warm command (default 5)")
    ap.add_argument("--cold", action="store_true", help="also time first runs in a fresh cache")
    ap.add_argument("--layered", action="store_true",
                    help="also time first runs on the layered test site (--repeat fresh caches)")
    ap.add_argument("--receivers", action="store_true", help="also the 200-receiver memory case")
    ap.add_argument("--no-warm", action="store_true", help="skip the warm commands")
    ap.add_argument("--assess", action="store_true", help="also the railvib assess studies (issue 19)")
    ap.add_argument("--assess-samples", type=int, default=1000,
                    help="samples of the site-varying assess study (scaled to 1000 in the report)")
    a = ap.parse_args()
    exe = os.path.abspath(a.railvib)
    warm_dir = tempfile.mkdtemp(prefix="railvib_bench_warm_")
    env = dict(os.environ, RAILVIB_CACHE_DIR=warm_dir)
    study = ["screen", "--vehicle", "thalys,eurostar,ice,freight", "--speed", "150,300"]
    warm = [
        ("railvib screen", ["screen"], 0.25),
        ("screen, 4 trains x 2 speeds", study, 2.0),
        ("verify, Thalys, 150 km/h", ["verify"], 10.0),
        ("tune (default)", ["tune"], 5.0),
    ]
    rows = []
    try:
        if a.cold:
            cold_dir = tempfile.mkdtemp(prefix="railvib_bench_cold_")
            wall, rss, cpu = run([exe, "screen"], dict(os.environ, RAILVIB_CACHE_DIR=cold_dir))
            shutil.rmtree(cold_dir, ignore_errors=True)
            rows.append(("cold first run (homogeneous)", wall, rss, 3.0, "s", cpu))
        if a.layered:
            # The default receivers (5, 10, 20, 40 m), and 10/40/100 m: a receiver at 100 m
            # sums the remainder over 100 m more track on each side, and its row of the
            # Green's table reaches 100 m further.
            for label, distances in (("cold first run (layered)", None),
                                     ("cold first run (layered, 10/40/100 m)", "10,40,100")):
                layered = [exe, "screen", "--site", "mevergnies_layered"]
                if distances:
                    layered += ["--distances", distances]
                samples = []
                for _ in range(a.repeat):
                    cold_dir = tempfile.mkdtemp(prefix="railvib_bench_cold_")
                    samples.append(run(layered, dict(os.environ, RAILVIB_CACHE_DIR=cold_dir)))
                    shutil.rmtree(cold_dir, ignore_errors=True)
                rows.append((label, statistics.median(s[0] for s in samples),
                             max(s[1] for s in samples), 5.0, "s", statistics.median(s[2] for s in samples)))
        for name, args, target in ([] if a.no_warm else warm):
            run([exe] + args, env)  # fills the cache
            samples = [run([exe] + args, env) for _ in range(a.repeat)]
            rows.append((name, statistics.median(s[0] for s in samples), max(s[1] for s in samples), target, "s",
                         statistics.median(s[2] for s in samples)))
        if a.assess:
            fast = [exe, "assess", "--uncertainty", "vehicle_unevenness", "--quiet"]
            run(fast + ["--samples", "2"], env)  # fills the cache for the site
            wall, rss, cpu = run(fast + ["--samples", "1000"], env)
            rows.append(("assess 1000 (vehicle, level, seed)", wall, rss, 60.0, "s", cpu))
            n = max(1, a.assess_samples)
            # --no-elasticities: the first-order probes are a fixed cost per study (7 sites here),
            # not a per-sample one, so they must not be scaled by 1000 / n.
            # One untimed sample first: it builds the similar soils' reference Green's table
            # (once per site, speed and receivers, then on disk), a fixed cost of the study
            # that must not be scaled by 1000 / n either.
            soil_study = [exe, "assess", "--uncertainty", "soil_track_vehicle", "--quiet", "--no-elasticities"]
            run(soil_study + ["--samples", "1"], env)
            wall, rss, cpu = run(soil_study + ["--samples", str(n), "--sample-seed", "2"], env)
            scale = 1000.0 / n
            label = "assess 1000 (E,rho,k_p,m_w,level)" + ("" if n == 1000 else f" x{scale:g}")
            rows.append((label, wall * scale, rss, 60.0, "s", cpu * scale))
        if a.receivers:
            d = ",".join(f"{2.0 + i * 0.5:g}" for i in range(200))
            wall, rss, cpu = run([exe, "screen", "--distances", d, "--max-memory-gb", "8"], env)
            rows.append(("200 receivers (peak memory)", rss / 1024.0, rss, 2.0, "GB", cpu))
    finally:
        shutil.rmtree(warm_dir, ignore_errors=True)
    print(f"{'command':34s} {'measured':>10s} {'target':>8s}  {'peak RSS MB':>11s}  {'CPU s':>7s}  ok")
    for name, value, rss, target, unit, cpu in rows:
        ok = "yes" if value < target else "NO"
        print(f"{name:34s} {value:8.3f} {unit:1s} {target:6.2f} {unit:1s}  {rss:11.0f}  {cpu:7.2f}  {ok}")


if __name__ == "__main__":
    main()
