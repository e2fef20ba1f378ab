"""Loading model files, their own component files, and ``--set PATH=VALUE`` overrides."""

from __future__ import annotations

import copy
import hashlib
import importlib.util
import sys
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from exoarm.errors import ModelError
from exoarm.model import components
from exoarm.model.params import Model
from exoarm.model.schema import build_model


def shipped_models() -> list[str]:
    """Names of the model files shipped with exoarm (``models/*.toml``)."""
    folder = resources.files("exoarm.model") / "models"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def _read(name_or_path: str | Path) -> tuple[dict[str, Any], str, Path | None]:
    text_path = Path(name_or_path)
    if str(name_or_path) in shipped_models():
        res = resources.files("exoarm.model") / "models" / f"{name_or_path}.toml"
        text, origin, folder = res.read_text(encoding="utf-8"), f"{name_or_path}.toml", None
    elif text_path.is_file():
        origin = str(text_path)
        try:
            text = text_path.read_text(encoding="utf-8-sig")  # a BOM (Notepad) is no error
        except UnicodeDecodeError as exc:
            raise ModelError(f"{origin}: not a text file in UTF-8 (byte {exc.start}: "
                             f"{exc.reason})") from None
        except OSError as exc:
            raise ModelError(f"{origin}: cannot be read ({exc.strerror or exc})") from None
        folder = text_path.resolve().parent
    else:
        raise ModelError(f"model {str(name_or_path)!r}: no such file and no shipped model "
                         f"of that name (shipped: {', '.join(shipped_models())})")
    try:
        return tomllib.loads(text), origin, folder
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"{origin}: not valid TOML: {exc}") from None


_LOADED: dict[str, str] = {}  # resolved path -> module name


def load_plugins(paths: list[str] | tuple[str, ...], origin: str = "model") -> None:
    """Import Python files that define component types (each once per process).

    Parameters
    ----------
    paths : sequence of str
        File paths (``[model] components`` of a model file, already resolved).
    origin : str
        Name used at the start of error messages.
    """
    for i, path in enumerate(paths):
        where = f"{origin}: model.components.{i + 1}"
        file = Path(path)
        if not file.is_file():
            raise ModelError(f"{where}: no such file {path!r}")
        key = str(file.resolve())
        if key in _LOADED:
            continue
        name = f"exoarm_user_{file.stem}_{hashlib.sha1(key.encode()).hexdigest()[:8]}"
        spec = importlib.util.spec_from_file_location(name, key)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
        except Exception as exc:  # a user's file: report it in one line
            del sys.modules[name]
            text = str(exc)
            if isinstance(exc, SyntaxError):  # its line, and its file if another one
                at = f"line {exc.lineno}"
                if exc.filename and Path(exc.filename).resolve() != Path(key):
                    at = f"{Path(exc.filename).name}, {at}"
                text = f"{exc.msg} ({at})"
            raise ModelError(f"{where}: {file.name}: {type(exc).__name__}: {text}"
                             ) from None
        _LOADED[key] = name


def load_model(name_or_path: str | Path = "paper2023",
               overrides: Mapping[str, Any] | None = None) -> Model:
    """Load, override and validate a model file.

    The file's own component files (``[model] components``, paths relative to the
    file) are imported first, so that the types they define can be selected.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped model name (``"paper2023"``, ``"planar2"``) or a TOML file path.
    overrides : mapping, optional
        Field path to value, applied before validation (see :func:`apply_overrides`).

    Returns
    -------
    Model

    Raises
    ------
    ModelError
        The file is missing or not TOML, or a field is unknown or out of range: one
        line naming the field.
    """
    raw, origin, folder = _read(name_or_path)
    base = folder or Path.cwd()
    _resolve_plugins(raw, base, origin)  # the file's own types first: overrides may retype
    raw = apply_overrides(raw, overrides or {})
    _resolve_plugins(raw, base, origin)  # and any an override names
    return build_model(raw, origin=origin)


def _resolve_plugins(raw: dict[str, Any], base: Path, origin: str) -> None:
    """Import the files of ``[model] components`` (relative to base), and write their
    absolute paths back into raw."""
    meta = raw.get("model", {})
    plugins = meta.get("components", []) if isinstance(meta, dict) else []
    if isinstance(plugins, list) and plugins and all(isinstance(p, str) for p in plugins):
        resolved = [str((base / p).resolve()) for p in plugins]
        load_plugins(resolved, origin)
        raw["model"] = {**meta, "components": resolved}


def _retype(raw: dict[str, Any], overrides: Mapping[str, Any]) -> None:
    """Where an override selects another component type, drop the old type's own
    parameters that the new type does not declare (and a method's implied step
    control) from ``raw``, in place, so that ``--set controller.type=...`` needs only the
    new type's parameters."""
    for kind, (section, key, default) in components.KINDS.items():
        path = f"{section}.{key}"
        table = raw.get(section)
        if path not in overrides or not isinstance(table, dict):
            continue
        old = table.get(key, default)
        spec = components.registered(kind, old)
        if old == overrides[path] or spec is None:
            continue
        new = components.registered(kind, overrides[path])
        keep = {p.name for p in new.params} if new is not None else set()
        names = {p.name for p in spec.params} - keep
        for name in names | ({"step_control"} if spec.settings.get("step_control",
                                                                     "adaptive")
                             == table.get("step_control") else set()):
            table.pop(name, None)
        if kind == "human":
            for cuff in raw.get("cuffs", []):
                if isinstance(cuff, dict):
                    for name in names:
                        cuff.pop(name, None)


def apply_overrides(raw: Mapping[str, Any], overrides: Mapping[str, Any], *,
                    fresh: bool = False) -> dict[str, Any]:
    """Return a deep copy of ``raw`` with dotted paths replaced.

    Path parts are table keys, or 1-based indices into lists and arrays of tables
    (``"cuffs.3.axis"``, ``"arm.friction.2"``). A missing key is created, so that
    validation can reject it by name if it is unknown. An override that selects another
    component type (``controller.type``) drops the old type's parameters first.
    ``fresh``: ``raw`` is the caller's own new mapping (as ``Model.to_mapping`` makes),
    changed in place instead of copied.
    """
    out = raw if fresh and isinstance(raw, dict) else copy.deepcopy(dict(raw))
    _retype(out, overrides)
    for path, value in overrides.items():
        parts = path.split(".")
        node: Any = out
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[: depth + 1])
            if isinstance(node, list):
                if not part.isdigit() or not 1 <= int(part) <= len(node):
                    raise ModelError(f"--set {path}: {where}: index must be 1..{len(node)}")
                idx = int(part) - 1
                if last:
                    node[idx] = value
                else:
                    node = node[idx]
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    node = node.setdefault(part, {})
            else:
                raise ModelError(f"--set {path}: {'.'.join(parts[:depth])} is a value, "
                                 "not a table or list")
    return out


def parse_assignment(text: str) -> tuple[str, Any]:
    """Parse one ``PATH=VALUE`` of ``--set``; VALUE is read as a TOML value.

    A VALUE that is not valid TOML (``dynamics.variant=rigid-body``) is taken as a string.
    """
    if "=" not in text:
        raise ModelError(f"--set {text!r}: expected PATH=VALUE")
    path, value = (s.strip() for s in text.split("=", 1))
    if not path:
        raise ModelError(f"--set {text!r}: empty PATH")
    try:
        return path, tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        return path, value
