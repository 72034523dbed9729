"""flexpkm.beams layer (see shared/design.md)."""
