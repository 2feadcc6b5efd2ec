"""Lazy public names of a package (PEP 562): an explicit table, imported on first use.

A package's ``__init__`` lists its public names in a table ``{name: "module"}`` (or ``"module:attribute"``
when the public name differs from the attribute) and calls :func:`attach`; ``import orbits`` then costs
nothing beyond the table, and ``orbits.integrate`` imports :mod:`orbits.integrate` the first time it is
used (numba, the ephemeris and the geopotential load only then). The ``tqtdi`` front door relies on this
to answer ``--help`` quickly (``tests/test_campaign.py`` measures it).

>>> import types
>>> demo = types.ModuleType("demo")
>>> demo.__getattr__, demo.__dir__, demo.__all__ = attach(demo.__dict__, {"sqrt": "math", "tau": "math:tau"})
>>> demo.sqrt(4.0), round(demo.tau, 3), "sqrt" in dir(demo)
(2.0, 6.283, True)
>>> demo.nope
Traceback (most recent call last):
...
AttributeError: module 'demo' has no attribute 'nope'
"""

import importlib
import warnings


def resolve(target, name):
    """The object a table entry ``"module"`` or ``"module:attribute"`` names for the public ``name``."""
    module, _, attribute = target.partition(":")
    return getattr(importlib.import_module(module), attribute or name)


def attach(namespace, exports, deprecated=None):
    """``(__getattr__, __dir__, __all__)`` for a package whose public names are the keys of ``exports``.

    Parameters
    ----------
    namespace : dict
        The package's ``globals()``: a name, once imported, is stored there, so the next access is a plain
        attribute look-up.
    exports : dict
        ``{public name: "module"}`` or ``{public name: "module:attribute"}``.
    deprecated : dict, optional
        ``{old name: (public name, version)}``: old names still work, with a ``DeprecationWarning`` that
        names the new one; they are not in ``__all__`` nor in ``dir()``.

    Returns
    -------
    tuple
        The module-level ``__getattr__`` and ``__dir__`` functions and the sorted ``__all__`` list.
    """
    package = namespace["__name__"]
    deprecated = dict(deprecated or {})

    def __getattr__(name):
        if name in exports:
            value = resolve(exports[name], name)
            namespace[name] = value
            return value
        if name in deprecated:
            new, version = deprecated[name]
            warnings.warn(f"{package}.{name} is deprecated since {version}; use {package}.{new}",
                          DeprecationWarning, stacklevel=2)
            return __getattr__(new)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__, sorted(exports)
