#!/usr/bin/env python3
"""Speed of a what-if in one Python process (issue 16): with railvib.Screening built once,
how long does a screening take after changing k1, d1, k2, d2 or m_w?

Run by hand (not from ctest: speed targets are measured, never asserted in tests):

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [--repetitions 30]

It warms the Screening with one run (the site's tables for this speed and these
receivers), then for each parameter times `repetitions` what-ifs, each a change of the
parameter on every bogie type (a new value every time, so nothing is memoised) followed
by Screening.run for 4 receivers (5, 10, 20, 40 m), Thalys at 150 km/h at Mevergnies,
excitation 'full'. It prints the median and the quartiles per parameter, and the time of
the first (cold) run for comparison; the target is a median under 10 ms. A run's time
includes the binding's work: the validation of the vehicle, the copy into C++, and the
result object (its numpy arrays are made when read: each run reads PPV/N and the 8-80 Hz
band maximum, as examples/whatif.py does).
"""

import argparse
import os
import statistics
import sys
import time

import railvib

TARGET_S = 10e-3

PARAMETERS = {  # issue 16's what-ifs: key of the bogie type, the paper's symbol
    "k1": "primary_stiffness_N_per_m",
    "d1": "primary_damping_N_s_per_m",
    "k2": "secondary_stiffness_N_per_m",
    "d2": "secondary_damping_N_s_per_m",
    "m_w": "wheelset_mass_kg",
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repetitions", type=int, default=30)
    ap.add_argument("--vehicle", default="thalys")
    ap.add_argument("--speed-kmh", type=float, default=150.0)
    ap.add_argument("--threads", type=int, default=0, help="ScreeningSettings.num_threads (0: all cores)")
    args = ap.parse_args()
    distances = [5.0, 10.0, 20.0, 40.0]
    speed = args.speed_kmh / 3.6

    t = time.perf_counter()
    scr = railvib.Screening("mevergnies", num_threads=args.threads)
    veh = railvib.load_vehicle(args.vehicle)
    first = scr.run(veh, speed_m_per_s=speed, distances_m=distances)
    cold = time.perf_counter() - t
    built = scr.cache_stats()
    print(f"railvib {railvib.__version__}, python {sys.version.split()[0]}, {os.cpu_count()} CPUs, "
          f"RAILVIB_CACHE_DIR={os.environ.get('RAILVIB_CACHE_DIR', '(default)')}")
    print(f"{args.vehicle} at {args.speed_kmh:g} km/h, receivers at {distances} m: first run {cold:.2f} s "
          f"(site tables; PPV at 10 m {first.ppv_m_per_s[1] * 1e3:.4f} mm/s)")
    ok = True
    for track_spectra in (True, False):
        print(f"\ntrack_spectra={track_spectra}" + ("" if track_spectra else
              " (ground response only, as the C++ bench BM_ScreenRetune and `railvib tune`)"))
        print(f"{'what-if':8s} {'median [ms]':>12s} {'q1 [ms]':>9s} {'q3 [ms]':>9s} {'min [ms]':>9s} "
              f"{'CPU [ms]':>9s}  target: median < 10 ms")
        for name, key in PARAMETERS.items():
            base = [bt[key] for bt in veh.bogie_types]
            times, cpu = [], []
            for i in range(args.repetitions):
                factor = 0.7 + 0.6 * (i + 1) / args.repetitions  # a different value every time
                t, c = time.perf_counter(), time.process_time()
                for bt, b in zip(veh.bogie_types, base):
                    bt[key] = b * factor
                res = scr.run(veh, speed_m_per_s=speed, distances_m=distances, track_spectra=track_spectra)
                # read what examples/whatif.py reads: PPV/N and the 8-80 Hz band maximum (its band
                # levels are computed on this first read; the dynamic share is not asked for)
                _ = res.ppv_per_axle_load_m_per_s_per_N, res.band_max_level_db
                times.append(time.perf_counter() - t)
                cpu.append(time.process_time() - c)
            for bt, b in zip(veh.bogie_types, base):
                bt[key] = b
            q1, med, q3 = statistics.quantiles(times, n=4)
            ok = ok and (track_spectra or med < TARGET_S)
            print(f"{name:8s} {med * 1e3:12.2f} {q1 * 1e3:9.2f} {q3 * 1e3:9.2f} {min(times) * 1e3:9.2f} "
                  f"{statistics.median(cpu) * 1e3:9.2f}  {'ok' if med < TARGET_S else 'slower'}")
    try:
        load = os.getloadavg()[0]
        print(f"\nload average (1 min) {load:.1f} on {os.cpu_count()} CPUs: wall times grow with other work; "
              "CPU is the process's CPU time over all its threads")
    except OSError:
        pass
    assert scr.cache_stats() == built, "a what-if built new cache parts"
    print("caches reused (cache_stats unchanged):", built)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
