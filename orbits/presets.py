"""Initial elements of the constellation: the paper's presets and elements from a JSON file.

Presets (Zhou et al. 2021, Sec. II A and Table 1), all with Omega = 210.5 deg, omega = 0,
M_k = 60 + 120 (k - 1) deg at t0 = MJD 64104.5 TDB:

- ``table1``: the optimised elements of Table 1 (a [km], i [deg], e) per satellite;
- ``nominal``: a = 1e5 km, i = 94.7 deg, e = 0 for all three;
- ``optimized``: this toolkit's own optimum (``orbits/data/optimized_elements.json``, provenance inside):
  particle swarm on Eq. 7 with the full force model, then a penalised local polish; O = 3.878e8 km^2
  against 4.001e8 km^2 for Table 1, all requirements met (2-yr breathing angle 0.0996 deg, at the limit).

JSON format (written by the optimiser, issue 3; unknown keys are ignored)::

    {"satellites": [{"a_km": 99995.0717, "i_deg": 94.7473, "e": 2.8483e-4}, ...],
     "Omega_deg": 210.5, "omega_deg": 0.0}

``Omega_deg``, ``omega_deg`` and ``M_deg`` are optional, at the top level (all satellites) or per
satellite (overrides the top level); M_deg defaults to 60 + 120 (k - 1).

>>> load_elements("table1").n_sat
3
"""

import json
import math
from pathlib import Path

from orbits.base.errors import InputError
from orbits.elements import ARG_PERIAPSIS_DEG, OMEGA_DEG, KeplerElements, mean_anomaly_deg

# Zhou et al. 2021, Table 1: (a [km], i [deg], e) of S1, S2, S3.
TABLE1 = (
    (99995.0717, 94.7473, 2.8483e-4),
    (100010.8914, 95.7094, 0.0),
    (99992.5623, 94.6469, 2.0876e-4),
)
NOMINAL = ((1.0e5, 94.7, 0.0),) * 3

PRESETS = {"table1": TABLE1, "nominal": NOMINAL}
#: Presets kept as element files in orbits/data (written by the optimiser; each records its provenance).
PRESET_FILES = {"optimized": "optimized_elements.json"}


def _preset_names():
    return ", ".join(sorted([*PRESETS, *PRESET_FILES]))


def _from_rows(rows, Omega_deg=OMEGA_DEG, omega_deg=ARG_PERIAPSIS_DEG, M_deg=None):
    a_km, i_deg, e = zip(*rows)
    return KeplerElements.constellation(
        [1e3 * a for a in a_km], i_deg, e, Omega_deg=Omega_deg, omega_deg=omega_deg, M_deg=M_deg
    )


def preset(name):
    """Elements of the named preset (``table1``, ``nominal`` or ``optimized``)."""
    if name in PRESET_FILES:
        path = Path(__file__).parent / "data" / PRESET_FILES[name]
        return elements_from_dict(json.loads(path.read_text()), source=f"preset {name} ({path.name})")
    if name not in PRESETS:
        raise InputError(f"unknown elements preset {name!r}; allowed: {_preset_names()} or a .json file")
    return _from_rows(PRESETS[name])


def _number(value, what, source):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{source}: {what} = {value!r} is not a finite number")
    return float(value)


def elements_from_dict(data, source="elements"):
    """Elements from the JSON structure described in the module docstring."""
    if not isinstance(data, dict) or not isinstance(data.get("satellites"), list) or not data["satellites"]:
        raise InputError(f"{source}: expected an object with a non-empty list 'satellites' of {{a_km, i_deg, e}}")
    top = {k: _number(data[k], k, source) for k in ("Omega_deg", "omega_deg") if k in data}
    a_km, i_deg, e, Om, om, M = [], [], [], [], [], []
    for k, sat in enumerate(data["satellites"], start=1):
        if not isinstance(sat, dict):
            raise InputError(f"{source}: satellite {k} is {sat!r}, expected an object with a_km, i_deg, e")
        for key in ("a_km", "i_deg", "e"):
            if key not in sat:
                raise InputError(f"{source}: satellite {k} has no {key!r} (needs a_km, i_deg, e)")
        a_km.append(_number(sat["a_km"], f"satellite {k} a_km", source))
        i_deg.append(_number(sat["i_deg"], f"satellite {k} i_deg", source))
        ek = _number(sat["e"], f"satellite {k} e", source)
        if not 0.0 <= ek < 1.0:
            raise InputError(f"{source}: satellite {k} e = {ek!r}; allowed: 0 <= e < 1")
        if a_km[-1] <= 0:
            raise InputError(f"{source}: satellite {k} a_km = {a_km[-1]!r}; allowed: a_km > 0")
        e.append(ek)
        Om.append(_number(sat["Omega_deg"], f"satellite {k} Omega_deg", source) if "Omega_deg" in sat else top.get("Omega_deg", OMEGA_DEG))
        om.append(_number(sat["omega_deg"], f"satellite {k} omega_deg", source) if "omega_deg" in sat else top.get("omega_deg", ARG_PERIAPSIS_DEG))
        if "M_deg" in sat:
            M.append(_number(sat["M_deg"], f"satellite {k} M_deg", source))
        elif isinstance(data.get("M_deg"), list) and len(data["M_deg"]) >= k:
            M.append(_number(data["M_deg"][k - 1], f"M_deg[{k - 1}]", source))
        else:
            M.append(mean_anomaly_deg(k))
    return KeplerElements.constellation([1e3 * a for a in a_km], i_deg, e, Omega_deg=Om, omega_deg=om, M_deg=M)


def load_elements(spec):
    """Elements of the three satellites from a preset name, a JSON file or a KeplerElements.

    Parameters
    ----------
    spec : str, path or KeplerElements
        ``"table1"`` (the paper's Table 1), ``"nominal"`` (circular, 1e5 km, 94.7 deg), ``"optimized"``
        (this project's swarm optimum) or a JSON file in the format of the module docstring.

    Returns
    -------
    KeplerElements
        At the epoch t0 = MJD 64104.5 TDB, geocentric ecliptic J2000 (paper Eqs. 1-2).

    Examples
    --------
    >>> el = load_elements("table1")  # the paper's Table 1: a = 99995.0717, 100010.8914, 99992.5623 km
    >>> el.n_sat, [round(float(a) / 1e3, 4) for a in el.a]
    (3, [99995.0717, 100010.8914, 99992.5623])
    """
    if isinstance(spec, KeplerElements):
        return spec
    spec = str(spec)
    if spec in PRESETS or spec in PRESET_FILES:
        return preset(spec)
    path = Path(spec)
    if path.suffix.lower() != ".json" and not path.exists():
        raise InputError(f"unknown elements preset {spec!r}; allowed: {_preset_names()} or a .json file")
    from orbits.base.validate import MAX_JSON_BYTES, loads_json, read_input

    raw = read_input(path, "elements file", MAX_JSON_BYTES)  # a regular file (not a FIFO, device, folder)
    data = loads_json(raw, f"elements file {spec}")  # UTF-8, bounded nesting, valid JSON
    return elements_from_dict(data, source=f"elements file {spec}")
