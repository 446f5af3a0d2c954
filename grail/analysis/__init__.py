"""PDDL model optimization (the paper's section 5, Figs. 8 and 10), on any domain.

One module per step: :mod:`rules` (a domain's rules, ablated domains), :mod:`frequency`
(often / rarely / never used), :mod:`sensitivity` (remove a rule, replan every task),
:mod:`ranking` (importance = frequency + sensitivity), :mod:`prune` (what an objective removes,
and what that buys in Fast Downward), :mod:`stage` (all of them, with files and metrics).
Nothing here knows the maze: it works on rule names and plan strings only.
"""
