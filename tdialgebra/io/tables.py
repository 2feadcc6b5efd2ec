"""Result tables as CSV and JSON."""

import csv
import json


def write_table(rows, csv_path=None, json_path=None):
    """Write the dt table as CSV and/or JSON."""
    if csv_path:
        with open(csv_path, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["name"])
            w.writeheader()
            w.writerows(rows)
    if json_path:
        with open(json_path, "w") as fh:
            json.dump(rows, fh, indent=1)
            fh.write("\n")
