"""The measurement model: six lasers, three interferometers per bench, sidebands, clocks, ranging, one chunk.

:class:`InstrumentModel` computes output samples [k0, k1) of every measurement from the physics samples of a
window around them (the chunk's halo: the inter-spacecraft delays, times the number of distant locks in a
chain, the clock time shifts, the anti-aliasing filter's length), so a chunk is a pure function of
(configuration, k0, k1) given the noise generator's state (:mod:`.noises`): chunked runs and runs on an
executor give the same bits.

Conventions: LISA Instrument 2.3's (``instru/instru_formulas.py``, ``instru_model.py``; Bayle's thesis 2019,
Ch. 3-4; Bayle & Hartwig 2023, PRD 107, 083019; Hartwig & Bayle 2021, PRD 103, 123027). Every beam is a
frequency offset from the central frequency nu0 plus a fluctuation [Hz]. For bench ij (on S_i, facing S_j;
adjacent bench ik; distant bench ji), with D_ij x = x(t - ppr_ij(t)) (Lagrange, order 31) and the Doppler
factor 1 - d_ppr_ij:

- free laser: offset O_ij (``offset_freqs``), fluctuation the laser noise p_ij;
- laser locked to the adjacent beam: O_ij = O_ik - f_ij (1 + q_i^o), fluctuation
  a_ij - f_ij q_i + nu0 N^ref_ij with a_ij = (ik's fluctuation) + nu0 (b_ij + b_i) (backlink, reciprocal
  backlink); locked to the distant beam: O_ij = O^d_ij - f_ij (1 + q_i^o), fluctuation
  d_ij - f_ij q_i + nu0 N^sci_ij, where the received beam is
  O^d_ij = -d_ppr nu0 + (1 - d_ppr) D_ij O_ji,  d_ij = (1 - d_ppr) D_ij (ji's fluctuation) + (nu0 + D_ij O_ji) H_ij
  (H_ij: the GW link response); f_ij the frequency plan, q_i^o the clock's frequency offset and drifts,
  q_i its noise (fractional frequency);
- upper sideband: offset O + nu_m (1 + q^o), fluctuation (carrier's) + nu_m (q + M_ij) (modulation noise),
  received and backlinked as the carrier;
- beatnotes on the satellite's proper time (TPS): sci = distant - local + nu0 N^sci, ref = adjacent - local +
  nu0 N^ref, tmi = adjacent - (local + (nu0 + O) 2 delta_ij / c) + nu0 N^tmi (delta_ij: test-mass velocity),
  for carrier and sideband, offsets and fluctuations separately;
- clocks: SCET_i - TPS_i = delta_i(tau) = T_i + y_i tau + y'_i tau^2 / 2 + y''_i tau^3 / 3 + int q_i
  (``clock_offsets``, ``clock_freqoffsets``, lin. and quad. drifts, tau elapsed since t0); a beatnote counted
  by S_i's clock reads nu / (1 + q^o_i) and its fluctuation nu_fl / (1 + q^o) - nu_off q_i / (1 + q^o)^2, and
  is sampled at the TPS instants where SCET_i is on the grid (fixed-point inversion of delta_i, tolerance
  1e-10 s);
- pseudo-ranges: iprs_ij = delta_i(t) - (D_ij delta_j - ppr_ij), mprs = iprs + ranging noise + bias, counted by
  S_i's clock like the beatnotes.

Then the anti-aliasing FIR and the decimation (:mod:`.filters`). Left out: angular jitters, TTL, DWS,
longitudinal jitters, glitches, electronic delays, TDIR modulations, PRN ambiguity (their datasets, where LISA
Instrument writes them, are zeros).
"""

import math

import numpy as np

from tdialgebra.evaluation.instrument import locking, noises
from tdialgebra.evaluation.instrument.config import MOSAS, OMS_KINDS, SATS
from tdialgebra.evaluation.instrument.filters import design
from tdialgebra.evaluation.instrument.kernels import fir_decimate, shift_many
from tdialgebra.evaluation.timedomain.lagrange import half_width

KINDS = ("sci", "ref", "tmi")
BANDS = ("carrier", "usb")
#: Lagrange order of the delays and clock-time resampling of the beatnote offsets and of the clock deviations
#: (smooth: Doppler, frequency plan, drifts and the clock noise's phase, ~f^-3; the interpolation error
#: ~(2 pi f / fs)^8 / 8! is below rounding at f ~ 1e-5 Hz and 1e-22 s for the clock phase at 1 Hz), LISA
#: Instrument's 31 for the fluctuations
OFFSET_ORDER = 7
#: measurement samples per telemetry sample (LISA Instrument's default: one a day at 4 Hz)
TELEMETRY_DOWNSAMPLING = 86400 * 4
#: the measurement families a chunk returns ({family: {mosa: samples}})
FAMILIES = tuple(f"{k}_{b}_{p}" for k in KINDS for b in BANDS for p in ("offsets", "fluctuations")) + ("mprs",)


def noise_specs(config):
    """The :class:`.noises.NoiseSpec` of every noise of ``config`` (zero ones included, with no components)."""
    p, fs, dt = config.params, config.physics_fs, config.physics_dt
    fmin = p["noises_f_min_hz"]
    specs = []

    def add(name, comps, integrate=False):
        specs.append(noises.NoiseSpec(name, tuple(comps), integrate, dt))

    laser = config.level("laser_asds")
    for m in MOSAS:
        comps = noises.laser(laser[m], fmin, fs, p["laser_shape"]) if config.lock_kinds[m] == "cavity" else []
        add(f"laser_{m}", comps if laser[m] > 0 else [])
    clock = config.level("clock_asds")
    for s in SATS:
        add(f"clock_{s}", noises.clock(clock[s], p["clock_f_min_hz"], fs) if clock[s] > 0 else [], integrate=True)
    mod = config.level("modulation_asds")
    bl, rbl = config.level("backlink_asds"), config.level("reciprocal_backlink_asds")
    tm, rng = config.level("testmass_asds"), config.level("ranging_asds")
    oms = config.level("oms_asds")
    if p["testmass_shape"] != "original-stationary":
        from orbits.base.errors import InputError

        raise InputError(f"testmass_shape = {p['testmass_shape']!r}; allowed: 'original-stationary'")
    for m in MOSAS:
        add(f"modulation_{m}", noises.modulation(mod[m], fmin, fs) if mod[m] > 0 else [])
        add(f"backlink_{m}", noises.displacement_red_violet(bl[m], fmin, p["backlink_fknees"][m], fs)
            if bl[m] > 0 else [])
        add(f"testmass_{m}", noises.test_mass(tm[m], p["testmass_fknees"][m], p["testmass_fbreak"][m], fmin, fs))
        add(f"ranging_{m}", noises.white(rng[m], fs))
        for kind in OMS_KINDS:
            a = oms[kind][m]
            add(f"oms_{kind}_{m}", noises.displacement_red_violet(a, fmin, p["oms_fknees"][m], fs) if a > 0 else [])
    for s in SATS:
        add(f"reciprocal_backlink_sc_{s}", noises.reciprocal_backlink(rbl[s], fs) if rbl[s] > 0 else [])
    return specs


class InstrumentModel:
    """The model of ``config`` (:class:`.config.InstrumentConfig`); :meth:`chunk` computes output samples."""

    def __init__(self, config):
        self.config = config
        c = config
        p = c.params
        self.order = int(p["interpolation_order"])
        self.taps, self.group_delay = design(p["aafilter"], c.physics_fs)
        fs = c.physics_fs
        hw = half_width(self.order) + 1
        lo, hi = c.orbit.ppr_range()
        self.delay_isc = (c.delay_isc_min if c.delay_isc_min is not None else math.floor(lo * 100) / 100,
                          c.delay_isc_max if c.delay_isc_max is not None else math.ceil(hi * 100) / 100)
        if not (self.delay_isc[0] <= lo and hi <= self.delay_isc[1]):
            from orbits.base.errors import InputError

            raise InputError(f"delay_isc_min/max = {self.delay_isc[0]:g}/{self.delay_isc[1]:g} s do not bracket the "
                             f"orbit's pseudo-ranges {lo:.6f} .. {hi:.6f} s")
        dmax = self.delay_isc[1]
        self.isc_back = int(math.ceil(dmax * fs)) + hw
        self.isc_fwd = hw
        self.depth = locking.distant_depth(c.lock_kinds) + 1
        self.clock_halo = int(math.ceil(c.clock_bound() * fs)) + hw
        self.margin_back = self.taps.size - 1 + self.clock_halo + self.depth * self.isc_back + 4
        self.margin_fwd = self.clock_halo + self.depth * self.isc_fwd + 4
        self.specs = noise_specs(c)
        self.clock_on = any(c.level(k)[s] != 0 for k in ("clock_offsets", "clock_freqoffsets",
                                                             "clock_freqlindrifts", "clock_freqquaddrifts")
                            for s in SATS) or any(c.level("clock_asds")[s] > 0 for s in SATS)

    def new_bank(self, chunk=1 << 14, threads=None):
        """A noise generator for this model (first block before the first chunk's halo), keeping enough blocks
        for chunks of ``chunk`` output samples; ``threads``: for the noise generation (default: the cores, up to 4)."""
        span = chunk * self.config.physics_upsampling + self.margin_back + self.margin_fwd
        return noises.NoiseBank(self.specs, self.config.seed, first=-self.margin_back - 2,
                                keep=span // noises.BLOCK + 2, threads=threads)

    def window(self, k0, k1):
        """The physics window [a, b) that output samples [k0, k1) need."""
        U = self.config.physics_upsampling
        return U * k0 - self.margin_back, U * (k1 - 1) + 1 + self.margin_fwd

    def _delay(self, xs, ppr, smooth=False):
        """The series ``xs`` (a list) delayed by ``ppr`` [s]: x(t - ppr(t)), one weight computation for all;
        ``smooth``: offsets and clock deviations (orbit and drift time scales), at :data:`OFFSET_ORDER`."""
        order = min(OFFSET_ORDER, self.order) if smooth else self.order
        rows = shift_many(np.vstack(xs), -ppr * self.config.physics_fs, order)
        return list(rows)

    def noise_window(self, k0, k1, bank):
        """Every noise over the physics window of output samples [k0, k1): ({name: samples or 0.0}, {sat: the
        clock noise's running integral or 0.0}); the part of a chunk that uses the generator (sequential)."""
        a, b = self.window(k0, k1)
        N = {s.name: bank.get(s.name, a, b) if not s.zero else 0.0 for s in self.specs}
        integ = {s: bank.get(f"clock_{s}", a, b, integral=True) if not bank.specs[f"clock_{s}"].zero else 0.0
                 for s in SATS}
        return N, integ

    def chunk(self, k0, k1, bank):
        """{family: {mosa: samples [k0, k1)}} (:data:`FAMILIES`; Hz, and s for ``mprs``)."""
        return self.chunk_from(k0, k1, self.noise_window(k0, k1, bank))

    def chunk_from(self, k0, k1, noise):
        """:meth:`chunk` from :meth:`noise_window`'s result (so the next window's noise can be generated while
        this chunk is computed)."""
        c, p = self.config, self.config.params
        N, integ = noise
        a, b = self.window(k0, k1)
        n = np.arange(a, b)
        et = n * c.physics_dt
        t = c.t0 + et
        nu0 = float(p["central_freq"])
        kinds = c.lock_kinds
        ppr = {m: c.orbit.ppr(m, t) for m in MOSAS}
        dppr = {m: c.orbit.d_ppr(m, t) for m in MOSAS}
        gws = c.gws(t) if c.gws is not None else {}
        gw = {m: gws.get(m, 0.0) for m in MOSAS}
        fo, fl, fq = (c.level(k) for k in ("clock_freqoffsets", "clock_freqlindrifts", "clock_freqquaddrifts"))
        off = c.level("clock_offsets")
        cno = {s: fo[s] + fl[s] * et + fq[s] * et ** 2 for s in SATS}
        cnf = {s: N[f"clock_{s}"] for s in SATS}
        delta = {}
        for s in SATS:
            delta[s] = off[s] + fo[s] * et + fl[s] / 2 * et ** 2 + fq[s] / 3 * et ** 3 + integ[s]
        fplan, offs, modf = p["fplan"], p["offset_freqs"], p["modulation_freqs"]

        def oms(kind, m):
            return N[f"oms_{kind}_{m}"]

        lco, lcf, dco, dcf, acf = {}, {}, {}, {}, {}
        for m in locking.lock_order(kinds):
            s = locking.SAT[m]
            if kinds[m] == "cavity":
                lco[m] = np.full(n.size, float(offs[m]))
                lcf[m] = N[f"laser_{m}"] + np.zeros(n.size)
            elif kinds[m] == "adjacent":
                adj = locking.ADJACENT[m]
                lco[m] = lco[adj] - fplan[m] * (1 + cno[s])
                acf[m] = lcf[adj] + nu0 * (N[f"backlink_{m}"] + N[f"reciprocal_backlink_sc_{s}"])
                lcf[m] = acf[m] - fplan[m] * cnf[s] + nu0 * oms("ref_carrier", m)
            else:
                self._receive(m, ppr, dppr, gw, lco, lcf, dco, dcf, nu0)
                lco[m] = dco[m] - fplan[m] * (1 + cno[s])
                lcf[m] = dcf[m] - fplan[m] * cnf[s] + nu0 * oms("sci_carrier", m)
        for m in MOSAS:
            s = locking.SAT[m]
            if m not in acf:
                acf[m] = lcf[locking.ADJACENT[m]] + nu0 * (N[f"backlink_{m}"] + N[f"reciprocal_backlink_sc_{s}"])
        # sidebands (LISA Instrument's local/distant/adjacent usb)
        luo = {m: lco[m] + modf[m] * (1 + cno[locking.SAT[m]]) for m in MOSAS}
        luf = {m: lcf[m] + modf[m] * (cnf[locking.SAT[m]] + N[f"modulation_{m}"]) for m in MOSAS}
        duo, duf, auf, ddelta = {}, {}, {}, {}
        for m in MOSAS:
            s, far = locking.SAT[m], locking.DISTANT[m]
            far_delta = delta[locking.SAT[far]] + np.zeros(n.size)
            if m in dco:  # received during the locking
                dly, ddelta[m] = self._delay([luo[far], far_delta], ppr[m], smooth=True)
                (dlf,) = self._delay([luf[far]], ppr[m])
            else:  # every beam crossing link m in one call per order (the weights computed once)
                dlco, dly, ddelta[m] = self._delay([lco[far], luo[far], far_delta], ppr[m], smooth=True)
                dlcf, dlf = self._delay([lcf[far], luf[far]], ppr[m])
                dco[m] = -dppr[m] * nu0 + (1 - dppr[m]) * dlco
                dcf[m] = (1 - dppr[m]) * dlcf + (nu0 + dlco) * gw[m]
            duo[m] = -dppr[m] * nu0 + (1 - dppr[m]) * dly
            duf[m] = (1 - dppr[m]) * dlf + (nu0 + dly) * gw[m]
            auf[m] = luf[locking.ADJACENT[m]] + nu0 * (N[f"backlink_{m}"] + N[f"reciprocal_backlink_sc_{s}"])
        tps = {}
        two_c = 2.0 / noises.C_SI
        for m in MOSAS:
            adj = locking.ADJACENT[m]
            tmv = N[f"testmass_{m}"]
            tps[("sci_carrier_offsets", m)] = dco[m] - lco[m]
            tps[("sci_carrier_fluctuations", m)] = dcf[m] - lcf[m] + nu0 * oms("sci_carrier", m)
            tps[("sci_usb_offsets", m)] = duo[m] - luo[m]
            tps[("sci_usb_fluctuations", m)] = duf[m] - luf[m] + nu0 * oms("sci_usb", m)
            tps[("ref_carrier_offsets", m)] = lco[adj] - lco[m]
            tps[("ref_carrier_fluctuations", m)] = acf[m] - lcf[m] + nu0 * oms("ref_carrier", m)
            tps[("ref_usb_offsets", m)] = luo[adj] - luo[m]
            tps[("ref_usb_fluctuations", m)] = auf[m] - luf[m] + nu0 * oms("ref_usb", m)
            tps[("tmi_carrier_offsets", m)] = lco[adj] - lco[m]
            tps[("tmi_carrier_fluctuations", m)] = (acf[m] - (lcf[m] + (nu0 + lco[m]) * tmv * two_c)
                                                   + nu0 * oms("tmi_carrier", m))
            tps[("tmi_usb_offsets", m)] = luo[adj] - luo[m]
            tps[("tmi_usb_fluctuations", m)] = (auf[m] - (luf[m] + (nu0 + luo[m]) * tmv * two_c)
                                               + nu0 * oms("tmi_usb", m))
            iprs = delta[locking.SAT[m]] - (ddelta[m] - ppr[m])
            tps[("mprs", m)] = iprs + N[f"ranging_{m}"] + c.level("ranging_biases")[m]
        return self._to_output(tps, cno, cnf, delta, a, k0, k1)

    def _receive(self, m, ppr, dppr, gw, lco, lcf, dco, dcf, nu0):
        far = locking.DISTANT[m]
        (dly,) = self._delay([lco[far]], ppr[m], smooth=True)
        (dlf,) = self._delay([lcf[far]], ppr[m])
        dco[m] = -dppr[m] * nu0 + (1 - dppr[m]) * dly
        dcf[m] = (1 - dppr[m]) * dlf + (nu0 + dly) * gw[m]

    def _tps_wrt_scet(self, delta):
        """-(TPS - SCET) at the SCET grid: the fixed point shift = delta(t - shift) (LISA Instrument's
        ``shift_inversion``), by Lagrange interpolation of delta. Always ``clockinv_maxiter`` iterations (each
        contracts the error by |d delta / dt| < 1e-6), never a data-dependent stop, so a sample's value does not
        depend on the chunk it is in; the last step is checked against ``clockinv_tolerance``."""
        p = self.config.params
        fs = self.config.physics_fs
        shift = np.array(delta, dtype=float)
        err = np.inf
        for _ in range(int(p["clockinv_maxiter"])):
            new = shift_many(np.asarray(delta, dtype=float)[None, :], -shift * fs, self.order)[0]  # = timeshift
            ok = np.isfinite(new)
            err = float(np.max(np.abs(new[ok] - shift[ok]))) if ok.any() else 0.0
            shift = new
        if err > p["clockinv_tolerance"]:
            raise RuntimeError(f"the clock-time inversion did not converge ({err:.2e} s after "
                               f"{p['clockinv_maxiter']} iterations; tolerance {p['clockinv_tolerance']:g} s)")
        return shift

    def _to_output(self, tps, cno, cnf, delta, a, k0, k1):
        c = self.config
        U = c.physics_upsampling
        first = U * k0 - a
        nout = k1 - k0
        out = {f: {} for f in FAMILIES}
        for s in SATS:
            keys = [key for key in tps if locking.SAT[key[1]] == s]
            smooth = np.array([fam.endswith("_offsets") for fam, _ in keys])
            rows = []
            for family, m in keys:
                x = tps[(family, m)]
                if self.clock_on and family != "mprs":  # counted by S_s's clock
                    if family.endswith("_offsets"):
                        x = x / (1 + cno[s])
                    else:
                        o = tps[(family.replace("fluctuations", "offsets"), m)]
                        x = x / (1 + cno[s]) - o * cnf[s] / (1 + cno[s]) ** 2
                rows.append(np.broadcast_to(x, tps[("mprs", m)].shape))
            rows = np.vstack(rows)
            shift = -self._tps_wrt_scet(delta[s]) * c.physics_fs if self.clock_on else None
            noisy = rows[~smooth]
            if self.clock_on:  # sampled where S_s's clock time is on the grid
                noisy = shift_many(noisy, shift, self.order)
            filtered = np.empty((len(keys), nout))
            filtered[~smooth] = fir_decimate(noisy, self.taps, U, first, nout)
            filtered[smooth] = self._smooth_output(rows[smooth], shift, first, nout)
            if not np.all(np.isfinite(filtered)):
                raise RuntimeError(f"samples [{k0}, {k1}) reach outside the chunk window (halo too small); "
                                   "please report this configuration")
            for (family, m), y in zip(keys, filtered):
                out[family][m] = y
        return out

    def _smooth_output(self, rows, shift, first, nout):
        """The filtered and decimated offsets. They vary on the orbit's and the drifts' time scales (days), where
        a linear-phase FIR with a flat passband is a pure delay by its group delay: for an odd number of taps N
        and a Kaiser design of >= 120 dB (passband ripple 10^(-att/20)), the output is the input (N - 1) / 2
        physics samples earlier, to |H(f) - 1| (1e-12 at 240 dB) plus the second moment of h times the offsets'
        curvature (below 1e-16 relative); measured against LISA Instrument's filtered offsets: the same <= 3e-13
        as before the shortcut. (Resampled to the clock time at :data:`OFFSET_ORDER` first.) Other filters:
        resampled and filtered as the fluctuations."""
        U = self.config.physics_upsampling
        aaf = self.config.params["aafilter"]
        shortcut = (self.taps.size % 2 == 1 and isinstance(aaf, (tuple, list)) and len(aaf) == 4
                    and aaf[0] == "kaiser" and float(aaf[1]) >= 120.0)
        order = min(OFFSET_ORDER, self.order)
        if not shortcut:
            if shift is not None:
                rows = shift_many(rows, shift, order)
            return fir_decimate(rows, self.taps, U, first, nout)
        idx = first - (self.taps.size - 1) // 2 + U * np.arange(nout)
        if shift is not None:  # every sample (a sample's arithmetic depends only on its shift: chunk-independent)
            rows = shift_many(rows, shift, order)
        return np.ascontiguousarray(rows[:, idx])

def _zeros_mosa():
    return {m: 0.0 for m in MOSAS}


def _zeros_sat():
    return {s: 0.0 for s in SATS}


def metadata(model, extra=None):
    """The run's ``metadata_json`` dict, with LISA Instrument 2.3's keys (``SimMetaData``) and values: what this
    model leaves out is written as zero (its levels) or None (its files)."""
    c, p = model.config, model.config.params
    fs = 1.0 / c.dt
    tele_down = TELEMETRY_DOWNSAMPLING
    md = {
        "aafilter_coeffs": [float(x) for x in model.taps], "aafilter_group_delay": float(model.group_delay),
        "backlink_asds": c.level("backlink_asds"), "backlink_fknees": p["backlink_fknees"],
        "central_freq": float(p["central_freq"]),
        "clock_asds": c.level("clock_asds"), "clock_f_min_hz": p["clock_f_min_hz"],
        "clock_freqlindrifts": c.level("clock_freqlindrifts"), "clock_freqoffsets": c.level("clock_freqoffsets"),
        "clock_freqquaddrifts": c.level("clock_freqquaddrifts"), "clock_offsets": c.level("clock_offsets"),
        "clockinv_maxiter": int(p["clockinv_maxiter"]), "clockinv_tolerance": float(p["clockinv_tolerance"]),
        "delay_clock_max": float(p["delay_clock_max"]),
        "delay_isc_max": float(model.delay_isc[1]), "delay_isc_min": float(model.delay_isc[0]),
        "dt": c.dt, "duration": c.dt * c.size, "dws_asds": _zeros_mosa(),
        "electro_delays_refs": _zeros_mosa(), "electro_delays_scis": _zeros_mosa(), "electro_delays_tmis": _zeros_mosa(),
        "fplan": {m: float(p["fplan"][m]) for m in MOSAS}, "fplan_file": None, "fs": fs,
        "glitch_file": None, "gw_file": c.gw_file, "gw_group": None, "initial_telemetry_size": 0,
        "interpolation_order": model.order, "laser_asds": c.level("laser_asds"), "laser_shape": p["laser_shape"],
        "lock": {m: None for m in MOSAS}, "lock_config": c.lock_config,
        "moc_time_correlation_asds": _zeros_sat(), "modulation_asds": c.level("modulation_asds"),
        "modulation_freqs": p["modulation_freqs"],
        "mosa_angles": {"12": 30, "13": -30, "21": -30, "23": 30, "31": 30, "32": -30},
        "mosa_jitter_eta_asds": _zeros_mosa(), "mosa_jitter_eta_fknees": {m: 8e-4 for m in MOSAS},
        "mosa_jitter_phi_asds": _zeros_mosa(), "mosa_jitter_phi_fknees": {m: 8e-4 for m in MOSAS},
        "mosa_jitter_x_asds": _zeros_mosa(), "noises_f_min_hz": p["noises_f_min_hz"],
        "offset_freqs": p["offset_freqs"], "oms_fknees": p["oms_fknees"],
        "orbit_dataset": c.orbit_dataset, "orbit_file": c.orbit_file, "orbit_resample_dt": None,
        "orbit_t0": c.orbit.t0, "physics_dt": c.physics_dt, "physics_fs": c.physics_fs,
        "physics_size": c.physics_size, "physics_upsampling": c.physics_upsampling, "prn_ambiguity": None,
        "ranging_asds": c.level("ranging_asds"), "ranging_biases": c.level("ranging_biases"),
        "reciprocal_backlink_asds": c.level("reciprocal_backlink_asds"),
        "sc_jitter_eta_asds": _zeros_sat(), "sc_jitter_eta_fknees": {s: 8e-4 for s in SATS},
        "sc_jitter_phi_asds": _zeros_sat(), "sc_jitter_phi_fknees": {s: 8e-4 for s in SATS},
        "sc_jitter_theta_asds": _zeros_sat(), "sc_jitter_theta_fknees": {s: 8e-4 for s in SATS},
        "seed": int(c.seed), "size": int(c.size), "t0": float(c.t0), "tdir_modulations": "None",
        "telemetry_downsampling": tele_down, "telemetry_dt": c.dt * tele_down, "telemetry_fs": fs / tele_down,
        "telemetry_size": 1 + math.ceil(c.size / tele_down), "telemetry_t0": float(c.t0),
        "testmass_asds": c.level("testmass_asds"), "testmass_fbreak": p["testmass_fbreak"],
        "testmass_fknees": p["testmass_fknees"], "testmass_frelax": p["testmass_frelax"],
        "testmass_shape": p["testmass_shape"],
        "ttl_coeffs_distant_etas": _zeros_mosa(), "ttl_coeffs_distant_phis": _zeros_mosa(),
        "ttl_coeffs_local_etas": _zeros_mosa(), "ttl_coeffs_local_phis": _zeros_mosa(), "ttl_file": None,
    }
    for kind in ("sci", "tmi", "ref"):
        for band in ("carrier", "usb"):
            md[f"oms_{kind}_{band}_asds"] = c.level("oms_asds")[f"{kind}_{band}"]
    md.update(extra or {})
    return md


def telemetry(model):
    """``moc_time_correlations``: SCET - TCB at the telemetry samples (one a day at 4 Hz), the clock's deterministic part
    (offsets and drifts; the MOC time-correlation noise is not modelled), LISA Instrument's
    ``scet_wrt_tcb_withinitial`` without its noise terms."""
    c = model.config
    md_size = 1 + math.ceil(c.size / TELEMETRY_DOWNSAMPLING)
    et = np.arange(md_size) * (c.dt * TELEMETRY_DOWNSAMPLING)
    out = {}
    off, fo, fl, fq = (c.level(k) for k in ("clock_offsets", "clock_freqoffsets", "clock_freqlindrifts",
                                             "clock_freqquaddrifts"))
    for s in SATS:
        tau = c.orbit.tps_wrt_tcb(s, np.clip(c.t0 + et, *c.orbit.span)) if c.orbit_dataset == "tps/ppr" else 0.0 * et
        tp = et + tau
        out[s] = tau + off[s] + fo[s] * tp + fl[s] / 2 * tp ** 2 + fq[s] / 3 * tp ** 3
    return out
