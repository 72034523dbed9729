"""flexpkm.fem layer (see shared/design.md)."""
