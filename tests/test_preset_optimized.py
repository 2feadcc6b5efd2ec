"""The committed ``optimized`` preset is what the issue asks of it: with the full force model over 5 years it
scores at most Table 1's Eq. 7 objective (evaluated here, the same way) and meets every requirement."""

import pytest

from orbits import constellation as cst
from orbits.integrate import integrate
from orbits.presets import load_elements, preset


@pytest.mark.slow
def test_optimized_preset_beats_table1_and_meets_requirements():
    reports = {name: cst.requirements_report(integrate(preset(name), years=5.0, step=3600.0))
               for name in ("optimized", "table1")}
    print()
    for name, rep in reports.items():
        print(name)
        print(cst.format_report(rep))
    o_opt, o_t1 = (reports[n]["objective_km2"] for n in ("optimized", "table1"))
    assert o_opt <= o_t1
    assert reports["optimized"]["all_passed"]


def test_optimized_preset_loads_by_name_and_is_listed_in_errors():
    assert load_elements("optimized").n_sat == 3
    with pytest.raises(ValueError, match="optimized"):
        load_elements("no-such-preset")
