"""The user docs list what exoarm ships: every built-in component type and parameter."""

from __future__ import annotations

from pathlib import Path

import exoarm  # noqa: F401  (registers the built-in types)
from exoarm.model.components import _REGISTRY

DOCS = Path(__file__).resolve().parents[1] / "docs" / "model-file.md"


def test_model_file_page_lists_every_controller_and_its_parameters():
    text = DOCS.read_text(encoding="utf-8")
    controllers = [s for (kind, _), s in _REGISTRY.items()
                   if kind == "controller" and s.origin.startswith("exoarm.")]
    assert len(controllers) == 6
    for spec in controllers:
        assert f"`{spec.name}`" in text, spec.name
        for p in spec.params:
            row = f"| `{spec.name}` | `{p.name}` |" if spec.name != "hybrid" else f"| `{p.name}` |"
            assert row in text, (spec.name, p.name)
            if spec.name != "hybrid":
                line = next(ln for ln in text.splitlines() if ln.startswith(row))
                assert f"| {p.unit or '—'} |" in line, (spec.name, p.name)
                lo, hi = p.tune
                assert f"{lo:g} to {hi:g}" in line, (spec.name, p.name)


def test_architecture_page_lists_the_import_contracts_layers_in_order():
    import re
    import tomllib

    root = Path(__file__).resolve().parents[1]
    config = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))
    contract = next(c for c in config["tool"]["importlinter"]["contracts"]
                    if c["type"] == "layers")
    wanted = [sorted(m.strip().removeprefix("exoarm.") for m in layer.split("|"))
              for layer in contract["layers"]]
    text = (root / "docs" / "architecture.md").read_text(encoding="utf-8")
    table = text.split("| layer (top to bottom) |", 1)[1].split("\n\n", 1)[0]
    rows = [ln for ln in table.splitlines()[2:] if ln.startswith("|")]
    shown = [sorted(re.findall(r"`([\w.]+)`", ln.split("|")[1])) for ln in rows]
    assert shown == wanted
