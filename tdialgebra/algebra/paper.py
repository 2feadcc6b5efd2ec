"""The loops printed in Zhou et al. 2021 (PRD 103, 103026), transliterated to ASCII, in one place.

Pure data, no heavy imports: the numeric compiler, the splicer and the first-generation module all read
their paper loops from here.

- First generation (Sec. III A, Fig. 4; the paths "_1" of Sec. IV B): alpha, X, U, P, E.
- Second generation (Sec. IV B, Eqs. 17, 20 and the X, U, P, E displays), verbatim, splice brackets kept.
  One printed loop is not a valid loop: E16-3 is printed with ``->311'`` where the path needs ``<-311'``
  (as printed, step 12 starts at S1 but the path is at S3); :data:`CORRECTIONS` holds the loop it must be.

>>> sorted(paper_loops())[:3]
['E', 'E16-1', 'E16-2']
>>> paper_loops()["E16-3"] == CORRECTIONS["E16-3"] != SECOND_GENERATION_PRINTED["E16-3"]
True
"""

FIRST_GENERATION_PRINTED = {
    "alpha": "->213 <-2'1'3'",
    "X": "->3'322' <-33'2'2",
    "U": "->2'3'1'1 <-3'2'1'1",
    "P": "->3'1'1 <-3' ->2 <-1'12",
    "E": "->1'13 <-2'1'1 ->2' <-3",
}

SECOND_GENERATION_PRINTED = {
    "alpha12-1": "->213[3'1'2' <-312]2'1'3'",
    "alpha12-2": "->21[1'2' <-312 ->3']3 <-2'1'3'",
    "alpha12-3": "->2[2' <-312 ->3'1']13 <-2'1'3'",
    "X16-1": "->3'322'[22'3'3 <-2'233']33'2'2",
    "X16-2": "->3'322'[3'3 <-2'233' ->22'] <-33'2'2",
    "X16-3": "->22'3'3[22' <-33'2'2 ->3'3] <-2'233'",
    "U16-1": "->2'3'1'1 <-3'2'1'[3'2' ->11'2'3' <-11']1",
    "U16-2": "->2'3'1'1 <-3'2' ->[11'2'3' <-11'3'2']1'1",
    "U16-3": "->2'3'1'1[1'2'3' <-11'3'2' ->1] <-3'2'1'1",
    "P16-1": "->3'1'1[1' <-2 ->3' <-11'3' ->21] <-3' ->2 <-1'12",
    "P16-2": "->211'[1 <-3' ->2 <-1'12 ->3'1'] <-2 ->3' <-11'3'",
    "P16-3": "->211' <-2 ->[3'1'1 <-3' ->2 <-1'12] ->3' <-11'3'",
    "E16-1": "->1[1'13 <-2'1'1 ->2' <-3] ->1'2' <-311' ->3 <-2'",
    "E16-2": "->1'[11'2' <-311' ->3 <-2'] ->13 <-2'1'1 ->2' <-3",
    "E16-3": "->11'2' <-[3 ->1'13 <-2'1'1 ->2'] ->311' ->3 <-2'",
}

#: Printed loops that do not close, and the loop each must have been (one arrow flipped).
CORRECTIONS = {
    "E16-3": "->11'2' <-[3 ->1'13 <-2'1'1 ->2'] <-311' ->3 <-2'",
}


def paper_loops(corrected=True):
    """All the paper's named loops, name -> ASCII loop (first generation, then second generation).

    With ``corrected`` (default) the printed loops that do not close are replaced by :data:`CORRECTIONS`.
    """
    loops = dict(FIRST_GENERATION_PRINTED)
    for name, text in SECOND_GENERATION_PRINTED.items():
        loops[name] = CORRECTIONS.get(name, text) if corrected else text
    return loops
