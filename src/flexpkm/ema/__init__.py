"""flexpkm.ema layer (see shared/design.md)."""
