"""flexpkm.sweep layer (see shared/design.md)."""
