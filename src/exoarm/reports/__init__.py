"""Reports built from simulations: the paper reproduction (``exoarm reproduce``)."""
