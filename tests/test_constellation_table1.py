"""The paper's Table 1 orbit with the full force model meets the three stability requirements over 5 years
(Zhou et al. 2021, Sec. II B: "the optimized orbits satisfy the aforementioned requirements ... with some
margins"). Needs the orbit integrator (issue 2)."""

import numpy as np
import pytest

from orbits import constellation as cst
from orbits import optimize as opt
from orbits.constants import DAY
from orbits.integrate import integrate
from orbits.presets import preset


@pytest.fixture(scope="module")
def table1_5yr():
    return integrate(preset("table1"), years=5.0, step=3600.0)


@pytest.mark.slow
def test_table1_meets_all_requirements_over_5_years(table1_5yr):
    traj = table1_5yr
    rep = cst.requirements_report(traj)
    print()
    print(cst.format_report(rep))
    for key, val in rep["info"].items():
        print(key, val)
    assert rep["span_day"] == pytest.approx(5 * 365.25, abs=0.05)
    assert rep["step_s"] == 3600.0
    failed = [c["name"] for c in rep["checks"] if not (c["passed"] and c["covered"])]
    assert not failed, failed
    assert rep["all_passed"]


@pytest.mark.slow
def test_batched_objective_matches_single_trajectory(table1_5yr):
    """The optimiser's batched path (integrate_states, 2 constellations = 6 satellites at once) gives the
    same O as the single-constellation integrate() path, over the first 30 days."""
    x = opt.vector_from_elements(preset("table1"))
    objective = opt.ConstellationObjective(years=30 * DAY / (365.25 * DAY))
    batch = objective(np.stack([x, opt.vector_from_elements(preset("nominal"))]))
    n = int(round(30 * DAY / 3600.0)) + 1
    traj = table1_5yr
    from orbits.trajectory import Trajectory

    first = Trajectory(traj.t[:n], traj.position[:, :, :n], traj.velocity[:, :, :n])
    assert batch[0] == pytest.approx(cst.objective(first), rel=1e-9)
