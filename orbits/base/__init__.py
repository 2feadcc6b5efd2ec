"""The shared base: what every layer of the toolkit uses and no physics needs to define.

The bottom of the stack (ARCHITECTURE.md): these modules import nothing of :mod:`orbits`' physics nor of
:mod:`tdialgebra`; the orbit engine imports them like every other layer does.

- :mod:`orbits.base.errors`: the typed errors that the command line turns into one line and exit status 2.
- :mod:`orbits.base.validate`: checks of user input (numbers, ranges, input and output paths, JSON).
- :mod:`orbits.base.atomic`: atomic outputs (a failed command leaves the old file intact; the umask's mode).
- :mod:`orbits.base.progress`: the progress reporter of long work (tqdm on a terminal, quiet otherwise).
- :mod:`orbits.base.lazy`: the lazy name tables (PEP 562) behind ``import tdialgebra`` and ``import orbits``.

The package imports none of them, so ``import orbits.base.errors`` costs only that module.
"""
