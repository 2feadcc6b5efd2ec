"""Result tables as CSV and JSON, each written atomically (:func:`orbits.atomic.atomic_output`)."""

import csv
import json

from orbits.atomic import atomic_output


def write_table(rows, csv_path=None, json_path=None, inputs=()):
    """Write the dt table as CSV and/or JSON (each file complete or not replaced at all)."""
    if csv_path:
        with atomic_output(csv_path, inputs=inputs) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["name"])
            w.writeheader()
            w.writerows(rows)
    if json_path:
        with atomic_output(json_path, inputs=inputs) as tmp, open(tmp, "w", encoding="utf-8") as fh:
            json.dump(rows, fh, indent=1)
            fh.write("\n")
