"""flexpkm.piezo layer (see shared/design.md)."""
