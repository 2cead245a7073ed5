"""The physical core: parameters and their packed orders, kinematics, energies, the
Euler–Lagrange derivation, the named models and their printed equations (Section II)."""
