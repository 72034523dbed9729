"""flexpkm.systems layer (see shared/design.md)."""
