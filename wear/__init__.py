"""The paper's wear physics in plain numpy: fill height, kinematics, traction, Archard wear.

No mesh, no FEM: this package imports only numpy (and scipy for root finding).
"""
