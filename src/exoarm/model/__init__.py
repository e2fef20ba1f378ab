"""The model layer: model files, their validation, and the frozen dataclasses they become.

Data and validation only (no compiled code): :mod:`~exoarm.model.load` reads files and
``--set`` overrides, :mod:`~exoarm.model.schema` validates them into
:mod:`~exoarm.model.params`, against the component declarations of
:mod:`~exoarm.model.components`.
"""
