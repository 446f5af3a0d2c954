# PDDL model optimization (the paper's section 5, Figs. 8 and 10): frequency classes from the
# rule usage, sensitivity by removing each rule and replanning every task with Fast Downward,
# importance = frequency_weight * (uses per task) + sensitivity_weight * sensitivity.
enabled: true
often_share: null       # "often used" (kept, not ablated) from this share of all plan steps; null = an even
                        # split, 1/(number of rules): 33% for 3 rules, so move forward (77%) is often, the turns rarely
never_share: 0.0        # a rule at or below this share of steps is "never used" (0 = no use at all)
ablate: rarely          # rarely: ablate the rarely used rules (as the paper); all: every rule
penalty: 500            # cost of a task that becomes unsolvable or times out (the paper's 500)
frequency_weight: 1.0
sensitivity_weight: 1.0
sensitivity_scale: percent   # percent: 100 * extra cost / baseline cost (Fig. 10B); delta: extra actions per task
