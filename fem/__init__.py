"""Linear elasticity with scikit-fem on a given flight mesh and given loads."""
