"""The pipeline's stages, one module each (see :mod:`grail.stages.base`)."""
