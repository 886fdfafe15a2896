#!/usr/bin/env python3
"""Re-pin the `regression` checks of a validation case from a report's metrics.csv.

    scripts/repin-validation.py validation/<case_id> <report_dir>/<case_id>/metrics.csv "why"

Only `value = ...` lines of `kind = "regression"` checks change; the tolerances, the
bounds and the comments stay. The header line of the regression block records why and
when. A regression pin detects change, not correctness: re-pin only after the change is
understood, and say so in the case's README.
"""
import csv
import datetime
import re
import sys


def main():
    case_dir, metrics_csv, why = sys.argv[1], sys.argv[2], sys.argv[3]
    computed = {}
    # metrics.csv holds the checked metrics, computed.csv the others (new pins).
    for name in (metrics_csv, metrics_csv.replace("metrics.csv", "computed.csv")):
        try:
            with open(name, newline="") as f:
                computed.update({row["metric"]: float(row["value"]) for row in csv.DictReader(f)})
        except FileNotFoundError:
            pass
    path = case_dir.rstrip("/") + "/expected.toml"
    text = open(path).read()
    blocks = text.split("[[check]]")
    changed = 0
    for i, b in enumerate(blocks):
        m = re.search(r'^metric = "([^"]+)"', b, re.M)
        if not m or 'kind = "regression"' not in b:
            continue
        name = m.group(1)
        if name not in computed:
            sys.exit(f"error: {metrics_csv} has no metric '{name}' (pinned in {path})")
        blocks[i] = re.sub(r"^value = .*$", f"value = {computed[name]:.6g}", b, count=1, flags=re.M)
        changed += 1
    text = "[[check]]".join(blocks)
    stamp = datetime.date.today().isoformat()
    text = re.sub(r"^# ---- regression: .*$",
                  f"# ---- regression: railvib's own values (re-pinned {stamp}: {why}), detect change, not correctness ----",
                  text, count=1, flags=re.M)
    open(path, "w").write(text)
    print(f"{path}: {changed} regression values re-pinned")


if __name__ == "__main__":
    main()
