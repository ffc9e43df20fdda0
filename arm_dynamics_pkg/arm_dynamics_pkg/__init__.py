"""Exact Pinocchio dynamics of a URDF arm on a moving deck; the simulator node."""
