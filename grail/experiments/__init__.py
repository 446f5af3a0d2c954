"""Experiments built on the pipeline's stages (the colour maze of the paper's Fig. 11)."""
