"""The physics of the paper, each equation a pure compiled function.

Modules, in the order the right-hand side uses them:

- :mod:`~exoarm.physics.kinematics`: D-H transforms and link frames, Eq. (1), (2).
- :mod:`~exoarm.physics.rigid_body`: M, C, G of any D-H chain with point masses.
- :mod:`~exoarm.physics.paper_dynamics`: M, C, G as printed, Eq. (20) to (22).
- :mod:`~exoarm.physics.human`: the wearer's saturating spring-dampers, Eq. (5), (6).
- :mod:`~exoarm.physics.controller`: desired force, measured force, hybrid law, Eq. (8) to (12).
- :mod:`~exoarm.physics.motor`: saturated voltage and DC motor, Eq. (13) to (16).
- :mod:`~exoarm.physics.system`: Eq. (3) assembled over the packed parameter vector.
- :mod:`~exoarm.physics.evaluate`: NumPy-facing wrappers for users and tests.
"""
