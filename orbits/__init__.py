"""orbits: TianQin's three satellites, from Kepler elements to the six links' light travel times.

Zhou et al. 2021 (PRD 103, 103026), Sec. II: force model, RKF7(8) integration, constellation
stability, particle-swarm optimisation, Chebyshev interpolation; plus the light-time equation.

The bottom layer (ARCHITECTURE.md): imports nothing of :mod:`tdialgebra`. It is also the one home of what
every layer shares: the error types (:mod:`orbits.base.errors`), the link table of which satellite sends and
receives on each link (:mod:`orbits.links`) and the progress reporter (:mod:`orbits.base.progress`).

The public names (``__all__``) are imported on first use (:mod:`orbits.base.lazy`), so ``import orbits`` is
instant. Integrate the Table 1 constellation for two days, interpolate it and read an arm's light time:

>>> import orbits
>>> traj = orbits.integrate_orbit("table1", span=2 * orbits.DAY, force_model=orbits.ForceModel(degree=0))
>>> cheb = orbits.ChebyshevOrbit.fit(traj)
>>> lt = orbits.LightTimes(cheb)
>>> print(f"L_1 = {float(lt.L('1', 0.5 * orbits.DAY)):.3f} s")
L_1 = 0.578 s
>>> report = orbits.requirements_report(traj)
>>> report["checks"][0]["name"], report["checks"][0]["passed"]
('(a) armlength variation', True)
"""

from orbits.base.lazy import attach

__version__ = "0.1.0"

#: The public names: ``{name: "module"}`` or ``"module:attribute"`` (see :mod:`orbits.base.lazy`).
EXPORTS = {
    # elements, presets, forces, integration (paper Sec. II A-B)
    "KeplerElements": "orbits.elements",
    "load_elements": "orbits.presets",
    "preset": "orbits.presets",
    "ForceModel": "orbits.forces",
    "load_ephemeris": "orbits.ephemeris",
    "integrate_orbit": "orbits.integrate:integrate",  # not "integrate": that is the module orbits.integrate
    "Trajectory": "orbits.trajectory",
    # stability metrics and requirements (a)-(c), objective Eq. (7) (Sec. II; Fig. 2)
    "requirements_report": "orbits.constellation",
    "format_requirements": "orbits.constellation:format_report",
    "armlengths": "orbits.constellation",
    "armlength_variations": "orbits.constellation",
    "range_rates": "orbits.constellation",
    "breathing_angles": "orbits.constellation",
    "pointing_deviation": "orbits.constellation",
    "objective": "orbits.constellation",
    # optimisation (Sec. II B) and injection-error campaigns
    "pso": "orbits.optimize",
    "PSOSettings": "orbits.optimize",
    "ConstellationObjective": "orbits.optimize",
    "Campaign": "orbits.campaign",
    "parse_sigma": "orbits.campaign",
    "run_campaign": "orbits.campaign",
    # Chebyshev interpolation (Sec. II C) and the light-time equation (Sec. III)
    "ChebyshevOrbit": "orbits.chebyshev",
    "fit_report": "orbits.chebyshev",
    "LightTimes": "orbits.lighttime",
    "LightTimeSolver": "orbits.lighttime",
    "light_time_table": "orbits.lighttime",
    # the shared link table, constants and errors
    "LINKS": "orbits.links",
    "LINK_ENDS": "orbits.links",
    "LISA_INDEX": "orbits.links",
    "C_LIGHT": "orbits.constants",
    "DAY": "orbits.constants",
    "JULIAN_YEAR": "orbits.constants",
    "NOMINAL_ARM": "orbits.constants",
    "InputError": "orbits.base.errors",
}

__getattr__, __dir__, __all__ = attach(globals(), EXPORTS)
