"""The closed loop's physics, written once as pure compiled functions.

Generic over one run and several runs in SIMD lanes (:mod:`exoarm._simd`); the component
types it calls are chosen at compile time (:mod:`~exoarm.physics.dispatch`). Modules,
in the order the right-hand side uses them:

- :mod:`~exoarm.physics.pack`: a model as the flat parameter vector the kernels read.
- :mod:`~exoarm.physics.structure`: joints, rows, cuffs and masses as compile-time constants.
- :mod:`~exoarm.physics.trig`: inlined sin and cos.
- :mod:`~exoarm.physics.kinematics`: D-H transforms and link frames, Eq. (1), (2).
- :mod:`~exoarm.physics.dispatch`: the ports to the selected components.
- :mod:`~exoarm.physics.signals`: what the components receive.
- :mod:`~exoarm.physics.saturation`, :mod:`~exoarm.physics.motor`,
  :mod:`~exoarm.physics.disturbance`: Eq. (5), (13) to (16), the sensor's F_d(t).
- :mod:`~exoarm.physics.cholesky`: M(q) qdd = tau.
- :mod:`~exoarm.physics.loop`: Eq. (3), the closed loop wired once.
"""
