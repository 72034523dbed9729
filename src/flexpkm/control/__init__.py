"""flexpkm.control layer (see shared/design.md)."""
