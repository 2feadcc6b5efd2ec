"""The algebra and generation of TDI combinations: symbols, no numbers from an orbit.

Links and loops (photon paths, :mod:`.loops`), the delay-operator algebra and y expressions
(:mod:`.operators`), closure checks (:mod:`.closure`), the first generation (:mod:`.first_generation`),
splicing into the second (:mod:`.splice`), exhaustive enumeration (:mod:`.enumerate`), the loops as the
paper prints them (:mod:`.paper`), the intermediary variables xi and eta that reduce six lasers to three
(:mod:`.intervar`) and the clock-noise reduction by the sidebands (:mod:`.clock`). Uses nothing of
:mod:`orbits` beyond the shared link table (:mod:`orbits.links`) and the error types (:mod:`orbits.base.errors`).
"""
