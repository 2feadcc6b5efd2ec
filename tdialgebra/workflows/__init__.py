"""What each ``tqtdi`` command computes, as one library call, by capability: the command line is a thin layer.

The workflows layer (ARCHITECTURE.md) sits above the formats (:mod:`tdialgebra.io`) and below the public API
(:mod:`tdialgebra.api`). Every function takes Python objects or file names and returns numbers, arrays or
JSON-ready dicts; none prints, parses arguments or writes a figure (that is :mod:`tdialgebra.cli`).

==================================  ===============================================================================
``tqtdi dt NAME --orbit F``         :func:`deltat.delta_t_series` (its ``statistics()``: the printed figures)
``tqtdi dt --all --orbit F``        :func:`deltat.delta_t_table`
``tqtdi check --pytdi P``           :func:`deltat.check_pytdi` (``tqtdi check LOOP``: ``closure_report``)
``tqtdi noise``                     :func:`deltat.noise_table`
``tqtdi catalog list``              :func:`catalogs.select_entries`
``tqtdi catalog rank``              :func:`catalogs.rank_catalog` (``--by dt --orbit``: :func:`catalogs.catalog_max_dt`)
``tqtdi simulate --orbit F``        :func:`timedomain.simulation_config`, then :func:`timedomain.simulate_to_file`
``tqtdi tdi NAME --data F``         :func:`timedomain.apply_to_file` (:func:`timedomain.open_measurements`, :class:`timedomain.TdiJob`)
``tqtdi sensitivity NAME``          :func:`sensitivity.sensitivity_table` on :func:`sensitivity.nominal_geometry` or an orbit's
``tqtdi sensitivity --sky``         :func:`sensitivity.sky_sensitivity`
``tqtdi snr SRC --orbit F``         :func:`gw.snr_table` (:func:`gw.snr_entries`, :func:`gw.load_track`)
``tqtdi gw-response SRC``           :func:`gw.gw_response_to_file`
==================================  ===============================================================================

The package imports none of its modules: ``import tdialgebra.workflows.deltat`` loads only what Delta t needs.
"""
