"""Helicoid flight geometry and meshes (Gmsh, morphing, export). Knows nothing of wear or stress."""
