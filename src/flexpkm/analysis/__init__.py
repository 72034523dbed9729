"""flexpkm.analysis layer (see shared/design.md)."""
