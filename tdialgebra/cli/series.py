"""Series output of ``tqtdi dt --series FILE`` and ``tqtdi sensitivity --series FILE``: the arrays a command
computed, by column, in the format named by the file's extension.

* ``.csv``: a header of column names, then one row per sample (``repr`` precision, ``nan`` where undefined);
* ``.json``: ``{"columns": {name: [values]}, **meta}`` (``null`` where undefined);
* ``.npz``: one array per column (``numpy.load``), and the metadata as a JSON text array ``meta``.

Columns are named ``quantity`` for the shared axis (``t_s``, ``f_hz``) and ``quantity[NAME]`` per combination
(``dt_s[X16-1]``, ``S_h_per_hz[X16-1]``). Every file is written atomically (:func:`orbits.base.atomic.atomic_output`).

>>> import pathlib, tempfile
>>> path = pathlib.Path(tempfile.mkdtemp()) / "s.csv"
>>> _ = write_series(path, {"t_s": np.array([0.0, 600.0]), "dt_s[X]": np.array([1e-8, np.nan])})
>>> path.read_text().splitlines()
['t_s,dt_s[X]', '0.0,1e-08', '600.0,nan']
"""

import csv
import json
import math

import numpy as np

from orbits.base.atomic import atomic_output
from orbits.base.validate import check_output

#: Formats of a series file, by extension.
SERIES_EXTENSIONS = (".csv", ".json", ".npz")


def check_series_path(path, inputs=(), extensions=SERIES_EXTENSIONS):
    """The series path (extension one of ``extensions``, directory exists, not an input); None passes through."""
    if path is None:
        return None
    return check_output(path, extensions, "--series", inputs=inputs)


def _json_value(x):
    x = float(x)
    return x if math.isfinite(x) else None


def write_series(path, columns, meta=None, inputs=()):
    """Write ``columns`` ({name: 1-d array}, all of one length) to ``path`` (.csv, .json or .npz); returns it."""
    path = check_series_path(path, inputs=inputs)
    arrays = {name: np.asarray(values, dtype=float).ravel() for name, values in columns.items()}
    sizes = {a.size for a in arrays.values()}
    if len(sizes) != 1:
        raise ValueError(f"series columns of different lengths: {sorted(sizes)}")
    ext = path.suffix.lower()
    with atomic_output(path, inputs=inputs) as tmp:
        if ext == ".npz":
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays, meta=np.array(json.dumps(meta or {})))
        elif ext == ".json":
            doc = dict(meta or {}, columns={k: [_json_value(x) for x in a] for k, a in arrays.items()})
            with open(tmp, "w", encoding="utf-8") as fh:
                json.dump(doc, fh, indent=1)
                fh.write("\n")
        else:
            with open(tmp, "w", newline="", encoding="utf-8") as fh:
                w = csv.writer(fh)
                w.writerow(list(arrays))
                w.writerows(zip(*(a.tolist() for a in arrays.values())))
    return path
