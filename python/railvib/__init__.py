"""railvib: railway ground vibration from rolling stock, in Python.

The vehicle/track/soil model of Kouroussis et al. (2015), "Modelling the environmental
effects of railway vibrations from different types of rolling stock", through a thin
binding of railvib's C++ library (the `railvib` CLI's library): the same presets, the same
computations, the same numbers. Units are SI everywhere (m, s, N, kg, Hz); names carry
their unit as the preset keys and CSV columns do (``speed_m_per_s``, ``ppv_m_per_s``).

Presets (keys as `railvib preset dump` lists them)::

    import railvib
    veh = railvib.load_vehicle("thalys", overrides={"bogie_types[0].wheelset_mass_kg": 2100})
    veh.bogie_types[0].primary_stiffness_N_per_m = 1.5e6    # checked against its bound
    site = railvib.load_site("mevergnies")

Screening, warm (the site's tables are built on the first run of a speed, then reused)::

    scr = railvib.Screening(site)
    res = scr.run(veh, speed_m_per_s=150 / 3.6, distances_m=[5, 10, 20, 40])
    res.ppv_m_per_s, res.band_rms_m_per_s, res.to_dataframe("summary")

The other commands: modes, receptance, greens, fit_attenuation (and fit, over a table),
sensitivity, tune, verify, assess (an uncertainty study). Errors are railvib.ConfigError /
railvib.PresetError (ValueError subclasses) and railvib.NumericalError. See README.md, "Python".
"""

from ._core import (  # noqa: F401  (the public API)
    __version__,
    AssessResult,
    ConfigError,
    Error,
    GreensSettings,
    GroundTransferSettings,
    InternalError,
    NumericalError,
    Preset,
    PresetError,
    PresetTable,
    PresetTableArray,
    Screening,
    ScreeningSettings,
    ScreenResult,
    SensitivityResult,
    Site,
    TrainTrackSettings,
    TuneResult,
    Vehicle,
    VerifyResult,
    assess,
    builtin_presets,
    clear_table_cache,
    fit_attenuation,
    greens,
    load_site,
    load_vehicle,
    modes,
    preset_text,
    receptance,
    screen_json,
    sensitivity,
    tune,
    verify,
    write_screen,
)

__all__ = [
    "AssessResult", "assess", "ConfigError", "Error", "GreensSettings", "GroundTransferSettings", "InternalError", "NumericalError", "Preset",
    "PresetError", "PresetTable", "PresetTableArray", "Screening", "ScreeningSettings", "ScreenResult", "SensitivityResult",
    "Site", "TrainTrackSettings", "TuneResult", "Vehicle", "VerifyResult", "builtin_presets", "clear_table_cache", "fit",
    "fit_attenuation", "greens", "load_site", "load_vehicle", "modes", "preset_text", "receptance",
    "screen_json", "sensitivity", "to_dataframe", "tune", "verify", "write_screen",
]


def to_dataframe(results, table="summary"):
    """Several results' to_dataframe(table) in one pandas.DataFrame (rows in order), as the
    CLI's summary.csv files of a sweep concatenate."""
    import pandas as pd

    frames = [r.to_dataframe(table) for r in results]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def _rows_of(data):
    """Rows (dicts) of a table given as a list of dicts, a pandas.DataFrame, a dict of
    columns or a path to a CSV file (read with the csv module; numbers become floats)."""
    import csv
    import os

    if isinstance(data, (str, os.PathLike)):
        with open(data, newline="") as f:
            rows = [r for r in csv.DictReader(line for line in f if line.strip() and not line.startswith("#"))]
        return rows
    if hasattr(data, "to_dict") and hasattr(data, "columns"):  # pandas.DataFrame
        return data.to_dict("records")
    if isinstance(data, dict):
        keys = list(data)
        n = len(data[keys[0]]) if keys else 0
        return [{k: data[k][i] for k in keys} for i in range(n)]
    return list(data)


def fit(data, x_column="distance_m", y_column="ppv_m_per_s", group_columns=None, **options):
    """`railvib fit`: attenuation fits of a level against distance, one per group.

    data: rows as a list of dicts (e.g. ScreenResult.to_records()), a pandas.DataFrame, a
    dict of columns, or the path of a CSV file such as `railvib screen`'s summary.csv.
    Groups (the CLI's --group-column): by default the 'vehicle' column and, if present,
    'speed_m_per_s' (one curve per train and speed; speeds are labelled in km/h as the
    CLI's); [] for one group; or a list of column names. options: those of
    railvib.fit_attenuation (model, n_fixed, d_ref_m (default 10 m), loss, loss_scale,
    confidence).

    Returns {"groups": [{"group": label, **fit_attenuation(...), "distances", "values"}]},
    the shape of `railvib fit --json`.
    """
    rows = _rows_of(data)
    if not rows:
        raise ConfigError("fit: no data rows")
    if group_columns is None:
        group_columns = [c for c in ("vehicle", "speed_m_per_s") if c in rows[0]] if "vehicle" in rows[0] else []
    for c in [x_column, y_column, *group_columns]:
        if c not in rows[0]:
            raise ConfigError(f"fit: no column '{c}' (columns: {', '.join(rows[0])})")

    def label(row):
        parts = []
        for c in group_columns:
            v = row[c]
            parts.append(f"{float(v) * 3.6:.0f} km/h" if c == "speed_m_per_s" else str(v))
        return " ".join(parts) or "all"

    groups = {}
    for i, row in enumerate(rows):
        d, y = float(row[x_column]), float(row[y_column])
        for v, c in ((d, x_column), (y, y_column)):
            if not v > 0.0 or v != v or v == float("inf"):
                raise ConfigError(f"fit: data row {i + 1}, column '{c}': value '{row[c]}' must be > 0 "
                                  "(the fit is in log space)")
        g = groups.setdefault(label(row), ([], []))
        g[0].append(d)
        g[1].append(y)
    out = []
    for name, (d, y) in groups.items():
        try:
            f = fit_attenuation(d, y, **options)
        except ConfigError as e:
            raise ConfigError(f"fit: group '{name}' (column '{y_column}' against '{x_column}'): {e}") from None
        out.append({"group": name, "distances": d, "values": y, **f})
    return {"x_column": x_column, "y_column": y_column, "groups": out}
