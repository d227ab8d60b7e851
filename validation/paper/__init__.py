"""flapwing.validation.paper: the paper's figures, and the paper judged against both models.

figures (Figs. 8-18 and Table 1 in the paper's style), check (``flapwing paper-check``: the
diagrams per Theta), check_records (its typed results), check_report and check_figures (its
report), spot_checks (chain diagrams against the unreduced chain) and spot_records (their
typed results), agreement (verdict agreement between diagrams), fliers (Table 1's fliers and
the hawkmoth placed on the diagrams), and the subpackage air (``flapwing air-study``: which of
the paper's instabilities survive air).
"""
