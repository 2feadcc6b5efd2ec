"""Generated TDI combination catalogs (JSON), installed as the package data ``tdialgebra.catalogs``.

Regenerate with ``tqtdi catalog build``; a test checks the committed files equal its output.
"""
