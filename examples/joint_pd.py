"""A controller of your own: joint PD with gravity compensation, in one file.

Selected from a model file (``[model] components = ["joint_pd.py"]`` and
``[controller] type = "joint-pd"``), from the command line::

    exoarm simulate paper2023 --set 'model.components=["examples/joint_pd.py"]' \\
        --set controller.type=joint-pd --set controller.Kp=40 --set controller.Kd=4

or from Python after importing this file. It runs compiled in single runs and, since
it uses only arithmetic, a vector of runs at a time in SIMD lanes in batches.

The law returns a joint torque, so it reaches the motors through their inverse static
model (``drive="inverse-static"``: the voltage that gives that torque, clipped at
±Umax). Without ``drive=``, u_C goes through the paper's saturated voltage map
``U = Umax f(u_C / s)`` (Eq. 13), as the hybrid law's command does.
"""

import exoarm


@exoarm.controller("joint-pd", drive="inverse-static", params=[
    exoarm.Param("Kp", "N m/rad", "joint stiffness toward the intended angle", per="joint",
                 check="nonnegative", tune=(0.0, 200.0)),
    exoarm.Param("Kd", "N m s/rad", "joint damping toward the intended speed", per="joint",
                 check="nonnegative", tune=(0.0, 20.0)),
])
def joint_pd(s, Kp, Kd):
    """u_C = Kp (theta_ds - theta) + Kd (omega_ds - omega) + G(theta), N m."""
    return Kp * s.theta_err + Kd * s.omega_err + s.gravity
