"""The instrument simulation's configuration: every parameter, the two presets, and the noise switches.

:class:`InstrumentConfig` holds what a run needs (sampling, orbit, locking and frequency plan, clocks, every
noise level) as plain numbers and ``{mosa: value}`` / ``{sat: value}`` dicts, the names and units of LISA
Instrument 2.3's ``Instrument`` arguments, so its metadata (:meth:`InstrumentConfig.metadata`) is the
``metadata_json`` LISA Instrument writes. :func:`preset_parameters` gives the defaults:

``"lisa"`` LISA Instrument 2.3's own defaults (``Instrument.__init__``, ``instru_defaults.py``), so that a LISA
user compares like with like.

``"tianqin"`` TianQin's (each value's source beside it): laser 10 Hz/sqrt(Hz) white (Luo et al. 2016, CQG 33,
035010; the seed paper, Zhou et al. 2021, Sec. V: "raw laser noise of 10 Hz/sqrt(Hz)"), test-mass acceleration
1e-15 m s^-2/sqrt(Hz) and readout (OMS) displacement 1 pm/sqrt(Hz) per link (seed paper Sec. V; Luo et al.
2016; Huang et al. 2020, PRD 102, 063021, whose acceleration budget rises as (1 + 0.1 mHz / f) at low
frequency: here LISA Instrument's knee form with f_knee = 0.1 mHz, no high-frequency break), 1064 nm lasers.
TianQin has no published budget for the clocks, sidebands, ranging, backlink or the other interferometers: those
keep LISA Instrument's values, the readout of the other interferometers scaled from the 1 pm inter-spacecraft
carrier in LISA's proportions (``OMS_RATIOS``). The arms come from the orbit file.

Noises switch by name (:data:`NOISES`, LISA Instrument's ``disable_all_noises(excluding=...)`` names): a run
keeps the noises in ``noises`` and zeroes the others (``clock`` also zeroes the clock offsets and drifts, as
LISA Instrument does). Left out of this model (their levels are written as zero in the metadata): angular
jitters, tilt-to-length coupling, DWS, longitudinal jitters, MOC time-correlation noise, glitches, electronic
delays, TDIR modulations, PRN ambiguity.
"""

import copy
from dataclasses import dataclass, field

from orbits.base.errors import InputError
from tdialgebra.evaluation.instrument import locking

C_SI = 299792458.0  # [m/s]
MOSAS = locking.MOSAS
SATS = ("1", "2", "3")

#: The noise switches (LISA Instrument's names).
NOISES = ("laser", "modulation", "clock", "test-mass", "backlink", "reciprocal_backlink", "oms", "ranging")
#: LISA Instrument's switches for what this model leaves out (accepted, always off).
ABSENT_NOISES = ("angular-jitters", "dws", "moc-time-correlation", "longitudinal-jitters")

#: LISA Instrument 2.3's readout (OMS) allocation [m/sqrt(Hz)], in its order sci carrier, sci usb, tmi carrier,
#: tmi usb, ref carrier, ref usb.
LISA_OMS_ASDS = (6.35e-12, 1.25e-11, 1.42e-12, 3.38e-12, 3.32e-12, 7.90e-12)
OMS_KINDS = ("sci_carrier", "sci_usb", "tmi_carrier", "tmi_usb", "ref_carrier", "ref_usb")
OMS_RATIOS = tuple(a / LISA_OMS_ASDS[0] for a in LISA_OMS_ASDS)


def _mosa(value):
    return {m: float(value) for m in MOSAS}


def _sat(value):
    return {s: float(value) for s in SATS}


def preset_parameters(preset):
    """The default parameters of ``preset`` (``"tianqin"`` or ``"lisa"``) as a dict (see the module docstring)."""
    lisa = dict(
        central_freq=2.816e14,  # [Hz] LISA Instrument default (1064.5 nm)
        laser_asds=_mosa(30.0), laser_shape="white+infrared_stationary",  # [Hz/sqrt(Hz)]
        offset_freqs=dict(locking.LISA_OFFSET_FREQS_HZ), fplan=dict(locking.LISA_FPLAN_HZ),
        modulation_asds={"12": 5.2e-14, "23": 5.2e-14, "31": 5.2e-14, "13": 5.2e-13, "32": 5.2e-13, "21": 5.2e-13},
        modulation_freqs={"12": 2.4e9, "23": 2.4e9, "31": 2.4e9, "13": 2.401e9, "32": 2.401e9, "21": 2.401e9},
        clock_asds=_sat(6.32e-14), clock_offsets=_sat(0.0),
        clock_freqoffsets={"1": 5e-8, "2": 6.25e-7, "3": -3.75e-7},
        clock_freqlindrifts={"1": 1.6e-15, "2": 2e-14, "3": -1.2e-14},
        clock_freqquaddrifts={"1": 9e-24, "2": 6.75e-23, "3": -1.125e-22},
        backlink_asds=_mosa(3e-12), backlink_fknees=_mosa(2e-3), reciprocal_backlink_asds=_sat(1.7e-9),
        testmass_asds=_mosa(2.4e-15), testmass_fknees=_mosa(0.4e-3), testmass_fbreak=_mosa(8e-3),
        testmass_frelax=_mosa(0.8e-4), testmass_shape="original-stationary",
        oms_asds={k: _mosa(a) for k, a in zip(OMS_KINDS, LISA_OMS_ASDS)}, oms_fknees=_mosa(2e-3),
        ranging_asds=_mosa(3e-9), ranging_biases=_mosa(0.0),
        noises_f_min_hz=5e-5, clock_f_min_hz=1e-5,
        lock="N1-12", aafilter=("kaiser", 240.0, 1.1, 2.9), physics_upsampling=4, interpolation_order=31,
        clockinv_tolerance=1e-10, clockinv_maxiter=5, delay_clock_max=50.0,
    )
    if preset == "lisa":
        return lisa
    if preset != "tianqin":
        raise InputError(f"preset = {preset!r}; allowed: 'tianqin', 'lisa'")
    tq = copy.deepcopy(lisa)
    tq.update(
        central_freq=C_SI / 1064e-9,  # [Hz] TianQin's 1064 nm Nd:YAG lasers (Luo et al. 2016)
        laser_asds=_mosa(10.0), laser_shape="white",  # Luo et al. 2016; seed paper Sec. V
        testmass_asds=_mosa(1e-15),  # [m s^-2/sqrt(Hz)] seed paper Sec. V; Luo et al. 2016; Huang et al. 2020
        testmass_fknees=_mosa(1e-4),  # [Hz] Huang et al. 2020's low-frequency rise (0.1 mHz)
        testmass_fbreak=_mosa(1e3),  # [Hz] no high-frequency break in TianQin's budget (the term vanishes)
        oms_asds={k: _mosa(1e-12 * r) for k, r in zip(OMS_KINDS, OMS_RATIOS)},  # 1 pm/sqrt(Hz) sci carrier
        oms_fknees=_mosa(0.0),  # flat readout (seed paper Sec. V)
    )
    return tq


@dataclass
class InstrumentConfig:
    """A full instrument simulation: what :func:`tdialgebra.evaluation.instrument.model.InstrumentModel` runs.

    Sampling: ``size`` samples at ``dt`` [s] from ``t0`` [s, the orbit file's time scale], the physics at
    ``physics_upsampling`` times the rate. ``orbit``: an :class:`.orbit.OrbitSplines`; ``gws``: None or a
    callable(t) -> {mosa: link response (fractional frequency)} at the physics times (the receiver's).
    ``params``: :func:`preset_parameters`' keys; ``noises``: the noises on.
    """

    t0: float
    size: int
    dt: float
    seed: int
    orbit: object
    orbit_file: str = None
    orbit_dataset: str = "tcb/ltt"
    preset: str = "tianqin"
    noises: tuple = NOISES
    params: dict = field(default_factory=dict)
    gws: dict = None
    gw_file: str = None
    delay_isc_min: float = None
    delay_isc_max: float = None

    def __post_init__(self):
        p = self.params
        self.lock_kinds = locking.lock_types(p["lock"])
        self.lock_config = locking.lock_config_name(p["lock"])
        self.physics_upsampling = int(p["physics_upsampling"])
        self.physics_dt = self.dt / self.physics_upsampling
        self.physics_fs = 1.0 / self.physics_dt
        self.physics_size = self.size * self.physics_upsampling

    def level(self, key):
        """The parameter ``key`` with the switches applied (a switched-off noise is zero)."""
        value = self.params[key]
        off = {
            "laser_asds": "laser", "modulation_asds": "modulation", "clock_asds": "clock", "clock_offsets": "clock",
            "clock_freqoffsets": "clock", "clock_freqlindrifts": "clock", "clock_freqquaddrifts": "clock",
            "testmass_asds": "test-mass", "backlink_asds": "backlink", "reciprocal_backlink_asds": "reciprocal_backlink",
            "oms_asds": "oms", "ranging_asds": "ranging", "ranging_biases": "ranging",
        }.get(key)
        if off is not None and off not in self.noises:
            if key == "oms_asds":
                return {k: {m: 0.0 for m in v} for k, v in value.items()}
            return {k: 0.0 for k in value}
        return value

    def clock_bound(self):
        """A bound [s] on |SCET - TPS| over the run (offsets, drifts and 1 ms for the clock noise's phase)."""
        T = (self.physics_size + 4096) * self.physics_dt  # [s] elapsed, with room for the halo
        bound = 0.0
        for s in SATS:
            c = [self.level(k)[s] for k in ("clock_offsets", "clock_freqoffsets", "clock_freqlindrifts",
                                              "clock_freqquaddrifts")]
            bound = max(bound, abs(c[0]) + abs(c[1]) * T + abs(c[2]) * T * T / 2 + abs(c[3]) * T ** 3 / 3)
        return bound + (1e-3 if "clock" in self.noises else 0.0)
