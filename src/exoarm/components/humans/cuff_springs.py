"""The wearer as saturating spring-dampers at the cuffs, Eq. (5) and (6).

The wearer pulls each cuff toward the intended motion of the joint that drives it with
a virtual spring-damper of stiffness K and damping B acting over a lever l, saturated
at Fmax: ``F_H = Fmax f(eta)``, ``eta = (K l (theta_ds - theta) + B l (omega_ds -
omega)) / Fmax``, ``f(x) = x / sqrt(1 + x^2)``. Its torque on the joints, J^T R F_H
(Eq. 7), is the loop's job.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from exoarm.components.registry import Param, wearer
from exoarm.physics.saturation import saturation


def _derive(v: Mapping[str, Any], model: Any) -> dict[str, tuple[float, ...]]:
    """K l / Fmax and B l / Fmax of each cuff, once per model instead of per step."""
    return {"k_eta": tuple(k * lv / f for k, lv, f in zip(v["K"], v["lever"], v["Fmax"],
                                                          strict=True)),
            "b_eta": tuple(b * lv / f for b, lv, f in zip(v["B"], v["lever"], v["Fmax"],
                                                          strict=True))}


@wearer("cuff-springs", params=[
    Param("K", "N/m", "stiffness of the wearer's virtual spring", per="cuff",
          check="nonnegative", symbol="K_i, Eq. 6"),
    Param("B", "N s/m", "damping of the wearer's virtual damper", per="cuff",
          check="nonnegative", symbol="B_i, Eq. 6"),
    Param("Fmax", "N", "saturation force", per="cuff", check="positive",
          symbol="F_max,i, Eq. 5"),
    Param("lever", "m", "lever l_i between the force line and the joint axis", per="cuff",
          check="positive", symbol="l_i, Eq. 6"),
], derived=[
    Param("k_eta", "1/rad", "K l / Fmax", per="cuff"),
    Param("b_eta", "s/rad", "B l / Fmax", per="cuff"),
], derive=_derive)
def cuff_springs(s, K, B, Fmax, lever, k_eta, b_eta):
    """Saturating spring-damper at a cuff, Eq. (5) and (6): F_H = Fmax f(eta), N."""
    return Fmax * saturation(k_eta * s.theta_err + b_eta * s.omega_err)
