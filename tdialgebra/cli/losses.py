"""The command-line options of a lost link or arm, the same on every command that takes them.

``--without LINK`` (repeatable, or a comma list: ``--without 1 --without "2'"``, ``--without "1,2'"``) and
``--without-arm ARM`` (1..3: both links of the arm) name what is lost; ``tqtdi enumerate``, ``tqtdi catalog
list`` / ``rank`` and ``tqtdi tdi`` take them (issue 26; :mod:`tdialgebra.algebra.available`).
"""

from tdialgebra.algebra.available import available_links


def add_loss_options(parser, what="the links left"):
    """Add ``--without`` and ``--without-arm`` to ``parser``."""
    parser.add_argument("--without", action="append", default=None, metavar="LINK",
                        help=f"a lost link (1, 2, 3, 1', 2', 3'; repeat or comma-separate): {what}")
    parser.add_argument("--without-arm", action="append", default=None, metavar="ARM",
                        help="a lost arm (1, 2 or 3: both its links l and l'; repeatable)")


def available_from(args):
    """The available links the options name, or None when nothing is lost."""
    without, arms = getattr(args, "without", None), getattr(args, "without_arm", None)
    if not without and not arms:
        return None
    return available_links(without=[x for item in (without or ()) for x in item.split(",") if x.strip()],
                           without_arm=[x for item in (arms or ()) for x in item.split(",") if x.strip()])
