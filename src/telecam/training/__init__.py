"""telecam.training."""
