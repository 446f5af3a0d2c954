"""Symbol generation and grounding: transform, cluster, candidates, VSMA, grounding."""
