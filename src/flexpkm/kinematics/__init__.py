"""flexpkm.kinematics layer (see shared/design.md)."""
