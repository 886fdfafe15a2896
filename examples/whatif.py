#!/usr/bin/env python3
"""What-if study in Python: sweep the primary suspension stiffness k1 and the wheelset
mass m_w of a train, and plot the ground vibration next to the line.

For every (k1, m_w) the screening of railvib (Kouroussis et al. 2015, in the frequency
domain) gives, at each receiver, the peak particle velocity per axle load PPV/N and the
one-third octave band spectrum; the figure shows PPV/N and the largest 8-80 Hz band (the
band maximum of `railvib screen`'s band-max column: the largest one-third octave band
level as a pass-by rms) against k1, one line per m_w.

The Screening is built once: its first run of the speed builds the site's tables (about
a second, more on a cold Green's function cache), and every what-if after it re-evaluates
only the vehicle (milliseconds).

    PYTHONPATH=build/python /usr/bin/python3 examples/whatif.py --out whatif.png
    python3 examples/whatif.py --vehicle eurostar --speed-kmh 250 --distance 20

(after `cmake --install`, Debian's python3 finds railvib without PYTHONPATH; see README).
"""

import argparse
import sys

import numpy as np

import railvib

BAND_LOW_HZ, BAND_HIGH_HZ = 8.0, 80.0  # nominal one-third octave band centres of the band maximum
REF_VELOCITY = 1e-9  # [m/s], dB re 1e-9 m/s (ISO 1683), as bands.csv


def main():
    ap = argparse.ArgumentParser(description="sweep k1 and m_w and plot PPV/N and the 8-80 Hz band maximum")
    ap.add_argument("--vehicle", default="thalys", help="built-in name or .toml path")
    ap.add_argument("--site", default="mevergnies")
    ap.add_argument("--speed-kmh", type=float, default=150.0)
    ap.add_argument("--distance", type=float, default=10.0, help="receiver plotted [m] (one of the four screened)")
    ap.add_argument("--k1-factors", default="0.5,0.7,0.85,1,1.2,1.5,2", help="k1 / preset value, comma-separated")
    ap.add_argument("--mw-factors", default="0.8,1,1.2", help="m_w / preset value, comma-separated")
    ap.add_argument("--out", default="whatif.png", help="figure file (PNG, SVG or PDF)")
    args = ap.parse_args()

    distances = sorted({5.0, 10.0, 20.0, 40.0, args.distance})
    receiver = distances.index(args.distance)
    speed = args.speed_kmh / 3.6  # SI everywhere: m/s
    k1_factors = [float(x) for x in args.k1_factors.split(",")]
    mw_factors = [float(x) for x in args.mw_factors.split(",")]

    base = railvib.load_vehicle(args.vehicle)
    screening = railvib.Screening(args.site)
    k1_key, mw_key = "primary_stiffness_N_per_m", "wheelset_mass_kg"
    k1_0 = base.bogie_types[0][k1_key]
    mw_0 = base.bogie_types[0][mw_key]

    rows = []  # one per (m_w, k1): PPV/N and band maximum at the plotted receiver
    for fm in mw_factors:
        for fk in k1_factors:
            veh = base.copy()
            for bt in veh.bogie_types:  # every bogie type scaled alike (power cars and trailers)
                bt[k1_key] = bt[k1_key] * fk
                bt[mw_key] = bt[mw_key] * fm
            # A ground-only what-if: no rail deflection/ballast force spectra (half the time).
            res = screening.run(veh, speed_m_per_s=speed, distances_m=distances, track_spectra=False,
                                bands=(BAND_LOW_HZ, BAND_HIGH_HZ))
            rows.append({
                "k1_N_per_m": k1_0 * fk,
                "m_w_kg": mw_0 * fm,
                "axle_load_N": res.axle_load_N,
                "ppv_m_per_s": res.ppv_m_per_s[receiver],
                "ppv_per_axle_load_m_per_s_per_N": res.ppv_per_axle_load_m_per_s_per_N[receiver],
                "band_max_m_per_s": res.band_max_pass_by_rms_m_per_s[receiver],  # [m/s], pass-by rms
            })
    print(f"{base.name} at {args.speed_kmh:g} km/h, {args.site}, receiver at {args.distance:g} m; "
          f"caches: {screening.cache_stats()}")
    print(f"{'k1 [MN/m]':>10s} {'m_w [kg]':>9s} {'PPV/N [um/s/kN]':>16s} {'8-80 Hz max [dB]':>17s}")
    for r in rows:
        print(f"{r['k1_N_per_m'] / 1e6:10.3f} {r['m_w_kg']:9.0f} {r['ppv_per_axle_load_m_per_s_per_N'] * 1e9:16.4f} "
              f"{20 * np.log10(r['band_max_m_per_s'] / REF_VELOCITY):17.2f}")

    import matplotlib
    matplotlib.use("Agg")  # a file, no display needed
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    for fm in mw_factors:
        sel = [r for r in rows if r["m_w_kg"] == mw_0 * fm]
        k1 = np.array([r["k1_N_per_m"] for r in sel]) / 1e6
        label = f"m_w = {mw_0 * fm:.0f} kg"
        top.plot(k1, [r["ppv_per_axle_load_m_per_s_per_N"] * 1e9 for r in sel], "o-", label=label)
        bottom.plot(k1, [20 * np.log10(r["band_max_m_per_s"] / REF_VELOCITY) for r in sel], "o-", label=label)
    for ax in (top, bottom):
        ax.axvline(k1_0 / 1e6, color="0.6", lw=0.8, ls="--")
        ax.grid(True, alpha=0.3)
        ax.legend()
    top.set_ylabel("PPV / N [(um/s) / kN]")
    bottom.set_ylabel(f"max one-third octave band\n{BAND_LOW_HZ:g}-{BAND_HIGH_HZ:g} Hz [dB re 1e-9 m/s]")
    bottom.set_xlabel("primary stiffness k1 [MN/m] (dashed: the preset's)")
    top.set_title(f"{base.name}, {args.speed_kmh:g} km/h, {args.site}, d = {args.distance:g} m")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
