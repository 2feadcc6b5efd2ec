"""The TianQin instrument simulator: the full measurement chain, chunked, in LISA Instrument 2.3's conventions.

Modules, one per concept (bottom up):

- :mod:`.locking`: the six lasers' locking configurations (N1-12 .. N6-21, six, three) and LISA Instrument's
  frequency plan and laser offsets;
- :mod:`.noises`: every noise as white noise through first-order IIR sections (LISA Instrument's spectral
  shapes), seeded per (seed, noise, block) on a fixed block grid: any chunking, same bits;
- :mod:`.orbit`: pseudo-ranges and their rates from a lisaorbits-format file's arrays (quintic splines);
- :mod:`.filters`: the Kaiser anti-aliasing FIR and the decimation;
- :mod:`.kernels`: the compiled kernels (many streams through one fractional delay with the project's Lagrange
  weights, first-order IIR cascades, the decimating FIR);
- :mod:`.config`: :class:`~.config.InstrumentConfig`, the presets ``tianqin`` and ``lisa``, the noise switches;
- :mod:`.model`: :class:`~.model.InstrumentModel` (beatnote assembly: locking, sidebands, the three
  interferometers, clocks and SCET, pseudo-ranging) computing any chunk of output samples, and the metadata.

The library call and the file are one layer up: :func:`tdialgebra.workflows.instrument.instrument_config`,
:func:`tdialgebra.workflows.instrument.simulate_instrument`, :mod:`tdialgebra.io.instrumentfile`.
Left out (stated in the metadata): angular jitters, TTL, DWS, longitudinal jitters, glitches, MOC
time-correlation noise, electronic delays, TDIR modulations, PRN ambiguity.
"""
