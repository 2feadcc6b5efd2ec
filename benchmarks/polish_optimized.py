"""Reproduce the ``optimized`` preset (orbits/data/optimized_elements.json): second stage after the PSO.

Stage 1 (about 1 h here):
    tqtdi orbit optimize --particles 40 --iterations 100 --seed 1 --years 5 --polish -o stage1.json
gives O = 3.789e8 km^2 (Eq. 7 alone, below Table 1's 4.001e8) but a 2-yr breathing angle of 0.1155 deg (> 0.1).
Stage 2 (this script, about 10 min):
    PYTHONPATH=. python benchmarks/polish_optimized.py stage1.json optimized.json
runs a bounded Nelder-Mead polish (220 evaluations) from the stage-1 point on O x (1 + 10 x requirement excess)
(:class:`orbits.optimize.ConstellationObjective` with penalty=10), and reports the plain Eq. 7 value.
Deterministic: no randomness in stage 2.
"""

import json
import sys
import time

import numpy as np

from orbits.forces import ForceModel
from orbits.optimize import ConstellationObjective, polish, vector_from_elements
from orbits.presets import load_elements

SEARCH_LOWER = np.array([99900.0, 93.2, 0.0] * 3)  # paper Sec. II B search space (a [km], i [deg], e)
SEARCH_UPPER = np.array([100100.0, 96.2, 1e-3] * 3)
STEP_UNIT_BOX = np.array([5e-4, 3e-3, 2e-2] * 3)  # 0.1 km, 0.01 deg, 2e-5: the scale of the valley stage 1 found


def main(stage1, output, evaluations=220, method="Nelder-Mead"):
    x0 = vector_from_elements(load_elements(stage1))
    force_model = ForceModel()
    penalised = ConstellationObjective(years=5.0, force_model=force_model, penalty=10.0)
    start = time.perf_counter()
    res = polish(penalised, x0, SEARCH_LOWER, SEARCH_UPPER, method=method, max_evaluations=evaluations,
                 scale=STEP_UNIT_BOX)
    plain = float(ConstellationObjective(years=5.0, force_model=force_model)(res["x"][None, :])[0])
    x = res["x"]
    doc = {"Omega_deg": 210.5, "omega_deg": 0.0,
           "satellites": [{"a_km": x[3 * k], "i_deg": x[3 * k + 1], "e": x[3 * k + 2], "M_deg": 60.0 + 120.0 * k}
                          for k in range(3)],
           "O_km2": plain, "penalised_objective_km2": res["f"], "stage1": str(stage1)}
    with open(output, "w") as fh:
        json.dump(doc, fh, indent=1)
    print(f"penalised objective {res['f0']:.6e} -> {res['f']:.6e} km^2; Eq. 7 O = {plain:.6e} km^2 "
          f"({res['n_evaluations']} evaluations, {time.perf_counter() - start:.0f} s); wrote {output}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
