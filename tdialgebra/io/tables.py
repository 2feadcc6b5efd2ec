"""Result tables as CSV and JSON, each written atomically (:func:`orbits.base.atomic.atomic_output`), and the Delta t
table read back, validated (``tqtdi catalog rank --dt-table``)."""

import csv
import json

from orbits.base.atomic import atomic_output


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


#: Largest --dt-table file [bytes] (the table of every catalogued combination is a few hundred kB).
MAX_DT_TABLE_BYTES = 16 * 1024 * 1024
#: Largest ``|Delta t|`` [s] a table may hold: a combination's Delta t is a difference of sums of light times, at most
#: the number of links (<= 48 in the catalogs) times the longest light time (orbits.base.validate.LIGHT_TIME_S).
MAX_TABLE_DT_S = 48 * 34.0


def read_dt_table(path, entries=()):
    """``{name: max |Delta t|}`` [s] from a 'tqtdi dt --all' table (CSV with columns name, max_abs_dt_s, or the JSON
    list of rows), validated: UTF-8 text of bounded size, every row a name and a finite max_abs_dt_s in
    [0, MAX_TABLE_DT_S], no name twice, and at least one name of the catalog (else it is not a table of ours)."""
    import io
    import os

    from orbits.base import validate as v
    from orbits.base.errors import InputError

    path = v.input_path(path, "--dt-table")
    if not isinstance(entries, (list, tuple)):
        raise InputError(f"entries = {entries!r:.60}; allowed: a list of catalog entries")
    what = f"--dt-table {path!r}"
    allowed = "a 'tqtdi dt --all --csv FILE.csv' or '--json-out FILE.json' table (name, max_abs_dt_s)"
    if not os.path.lexists(path):
        raise InputError(f"{what} does not exist (make one with 'tqtdi dt --all --csv FILE')")
    raw = v.read_input(path, "--dt-table", MAX_DT_TABLE_BYTES)  # a regular file: not a FIFO, device or folder
    if path.lower().endswith(".json"):
        rows = v.loads_json(raw, what)
    else:
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputError(f"{what} is not UTF-8 text (byte {exc.start}); allowed: {allowed}") from None
        try:
            reader = csv.DictReader(io.StringIO(text))
            rows = list(reader)
            header = reader.fieldnames or []
        except csv.Error as exc:
            raise InputError(f"{what} is not CSV ({exc}); allowed: {allowed}") from None
        if "name" not in header or "max_abs_dt_s" not in header:
            raise InputError(f"{what} has columns {[str(h)[:30] for h in header[:8]]}; allowed: {allowed}")
    if not isinstance(rows, list) or not rows:
        raise InputError(f"{what} holds no rows; allowed: {allowed}")
    from tdialgebra.io.catalog import load_catalog

    known = {e["name"] for e in entries} | {e["name"] for e in load_catalog()}
    out = {}
    for k, row in enumerate(rows):
        if not isinstance(row, dict) or not isinstance(row.get("name"), str) or "max_abs_dt_s" not in row:
            raise InputError(f"{what}: row {k + 1} is {str(row)[:60]!r}; allowed: rows of {allowed}")
        name, value = row["name"], row["max_abs_dt_s"]
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            value = None
        number = v.check_number(value, f"{what}: row {k + 1} ({name[:40]!r}) max_abs_dt_s", 0.0, MAX_TABLE_DT_S, "s")
        if name in out:
            raise InputError(f"{what}: {name[:40]!r} appears twice (rows {list(out).index(name) + 1} and {k + 1}); "
                             f"allowed: one row per combination")
        out[name] = number
    if not any(name in known for name in out):
        raise InputError(f"{what} names no catalogued combination (first row {next(iter(out))[:40]!r}); "
                         f"allowed: {allowed}")
    return out
