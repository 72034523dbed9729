"""flexpkm.dynamics layer (see shared/design.md)."""
