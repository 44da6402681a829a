"""The viewpoint prediction model F, its motion encoder E, the regression baseline, checkpoints."""
